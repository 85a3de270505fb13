"""The refinement in blocks of frames: the same numbers as all at once, memory that stays put."""

import time
import tracemalloc

import numpy as np
from folders import SAMPLES

from arms_animation.core import refine
from arms_animation.core.c3d import read_c3d
from arms_animation.core.fit import closed_form, fit
from arms_animation.core.fit_options import FitOptions
from arms_animation.core.marker_sets import joint_centres
from arms_animation.core.subject import from_centres

TRIAL = SAMPLES / "PiG_Motion-FlatFoot-Full.c3d"


def test_a_blocked_refinement_equals_the_whole_one_on_the_plug_in_gait_trial(monkeypatch):
    recording = read_c3d(TRIAL)
    monkeypatch.setattr(refine, "BLOCK", 10**9)  # every frame in one block
    whole = fit(recording, FitOptions(refine=True)).animation
    monkeypatch.setattr(refine, "BLOCK", 37)  # blocks that do not divide the 315 frames
    blocked = fit(recording, FitOptions(refine=True)).animation
    assert whole.frames == 315
    np.testing.assert_allclose(blocked.articulations, whole.articulations, rtol=0, atol=1e-12)
    np.testing.assert_allclose(blocked.root, whole.root, rtol=0, atol=1e-12)
    np.testing.assert_allclose(blocked.positions, whole.positions, rtol=0, atol=1e-12)


def closed_form_of(frames):
    """The trial's closed form tiled to ``frames``: what the refinement starts from."""
    measured = np.asarray(joint_centres(read_c3d(TRIAL)).positions, dtype=float)
    offsets = from_centres(measured).offsets
    art, root = closed_form(measured, offsets)
    repeats = -(-frames // len(measured))
    tile = [np.tile(a, (repeats,) + (1,) * (a.ndim - 1))[:frames] for a in (art, root, measured)]
    return (*tile, offsets)


# 100,000 frames: the articulations and root it returns (50 MB) and one block's working
# arrays (about 48 KB a frame for 1,024 frames: 50 MB), with a margin: 120 MB (86 MB measured).
# All frames at once they would be 4.8 GB.
BOUND_MB = 120


def test_a_refinement_of_100000_frames_stays_under_its_memory_bound():
    art, root, measured, offsets = closed_form_of(100_000)
    root[::50] = np.nan  # some frames the closed form could not fit: left out of the blocks
    tracemalloc.start()
    try:
        start = time.perf_counter()
        out_art, out_root = refine.refine(art, root, measured, offsets, iterations=1)
        seconds = time.perf_counter() - start
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak / 1e6 < BOUND_MB, f"peak {peak / 1e6:.0f} MB in {seconds:.1f} s"
    assert np.isnan(out_root[::50]).all() and np.isfinite(out_root[1::50]).all()
    moved = np.linalg.norm(out_root - root, axis=1)
    assert np.nanmax(moved) > 0  # it did refine
