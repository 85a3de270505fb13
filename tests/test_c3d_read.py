"""read_c3d on real recordings: what BTK reads, with the coordinates two other readers read."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from arms_animation.core.c3d import read_c3d

SAMPLES = Path(__file__).resolve().parents[1].parent / "shared" / "samples"
needs_samples = pytest.mark.skipif(not SAMPLES.is_dir(), reason=f"{SAMPLES} is absent")

# What BTK reads from each sample (samples/README.md): points, frames, first frame, rate.
BTK = {
    "Gait.c3d": (33, 487, 1, 100),
    "PiG_Motion-FlatFoot-Full.c3d": (193, 315, 148, 100),
    "PiG_Calibration-FlatFoot-Full.c3d": (137, 94, 30, 100),
    "Eb015pi.c3d": (26, 450, 1, 50),
    "Eb015pr.c3d": (26, 450, 1, 50),
    "dynamic.C3D": (34, 296, 1, 100),
    "quirks/TYPE-2.C3D": (13, 199, 1, 60),
    "quirks/parameterOverflow.c3d": (142, 101, 1, 100),
    "quirks/ADemo1_rewrite_c3d_pc_float.c3d": (24, 512, 1, 200),
    "quirks/Eb015sr.c3d": (26, 450, 1, 50),
    "quirks/golfswing.c3d": (29, 514, 1, 107.5268784),
    "quirks/FP1.C3D": (8, 480, 1, 60),
}
# The c3d package refuses these two (a parameter defined twice; an analog count check).
BY_C3D = sorted(set(BTK) - {"PiG_Calibration-FlatFoot-Full.c3d", "quirks/FP1.C3D"})
# ezc3d misreads dynamic.C3D (no ANALOG:RATE), rejects MIPS and golfswing's OFFSET.
BY_EZC3D = sorted(set(BTK) - {"dynamic.C3D", "quirks/Eb015sr.c3d", "quirks/golfswing.c3d"})


def _in_file_units(rec) -> np.ndarray:
    """Our points back in the file's units (markers are in metres)."""
    out = rec.points.copy()
    markers = np.array([t == "marker" for t in rec.types])
    out[:, markers] /= {"mm": 0.001, "cm": 0.01, "m": 1.0}[rec.point_units]
    return out


def _agree(ours: np.ndarray, theirs: np.ndarray, invalid: np.ndarray) -> None:
    assert ours.shape == theirs.shape
    assert np.array_equal(np.isnan(ours).any(axis=2), invalid)
    diff = np.abs(ours - theirs)[~invalid]
    assert diff.size == 0 or diff.max() < 1e-3  # mm (or the file's units)


@needs_samples
@pytest.mark.parametrize("name", sorted(BTK))
def test_reads_what_btk_reads(name):
    rec = read_c3d(SAMPLES / name)
    points, frames, first, rate = BTK[name]
    assert (len(rec.labels), rec.frames, rec.first_frame) == (points, frames, first)
    assert rec.rate == pytest.approx(rate, rel=1e-6)
    assert rec.points.shape == (frames, points, 3) and rec.residuals.shape == (frames, points)
    assert len(set(rec.labels)) == points
    assert all("\n" not in w for w in rec.warnings)


@needs_samples
@pytest.mark.parametrize("name", BY_C3D)
def test_coordinates_match_the_c3d_package(name):
    import c3d

    with open(SAMPLES / name, "rb") as handle, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        frames = np.array([p for _, p, _ in c3d.Reader(handle).read_frames()])
    _agree(_in_file_units(read_c3d(SAMPLES / name)), frames[:, :, :3], frames[:, :, 3] < 0)


@needs_samples
@pytest.mark.parametrize("name", BY_EZC3D)
def test_coordinates_and_analogs_match_ezc3d(name):
    import ezc3d

    c = ezc3d.c3d(str(SAMPLES / name))
    rec = read_c3d(SAMPLES / name)
    invalid = c["data"]["meta_points"]["residuals"][0].T < 0
    _agree(_in_file_units(rec), c["data"]["points"][:3].transpose(2, 1, 0), invalid)
    analog = c["data"]["analogs"][0].T
    assert rec.analog.shape == analog.shape
    assert np.allclose(rec.analog, analog, atol=1e-6)


@needs_samples
def test_gait_is_in_metres_with_labels_descriptions_and_analogs():
    rec = read_c3d(SAMPLES / "Gait.c3d")
    assert {"RSHO", "RELB", "RWRI", "LSHO", "C7"} <= set(rec.labels)
    assert rec.descriptions[rec.labels.index("RSHO")] == "R.Shoulder"
    assert rec.point_units == "mm" and set(rec.types) == {"marker"}
    z = rec.point("RSHO")[:, 2]
    assert 1.0 < np.nanmedian(z) < 2.0  # a shoulder is 1-2 m above the floor
    assert rec.analog.shape == (4870, 28) and rec.analog_rate == pytest.approx(1000)
    assert len(rec.analog_labels) == 28 and rec.y_screen == "+Z"
    # Gait.c3d names four knee/ankle markers twice: the second use gets a suffix.
    assert "RKNE_2" in rec.labels and any("made unique" in w for w in rec.warnings)


@needs_samples
def test_plug_in_gait_outputs_have_their_own_types_and_units():
    rec = read_c3d(SAMPLES / "PiG_Motion-FlatFoot-Full.c3d")
    k = rec.labels.index("LHipAngles")
    assert rec.types[k] == "angle" and rec.units[k] == "deg"
    assert np.nanmax(np.abs(rec.points[:, k])) < 180  # degrees, not metres
    assert {"force", "moment", "power"} <= set(rec.types)
    assert rec.types[rec.labels.index("LASI")] == "marker"
    assert rec.parameter("point", "used")[0] == 193


@needs_samples
def test_a_parameter_defined_twice_keeps_its_first_definition():
    rec = read_c3d(SAMPLES / "PiG_Calibration-FlatFoot-Full.c3d")
    assert rec.parameter("PROCESSING", "Bodymass")[0] > 0  # the second definition is 0
    assert any("defined twice" in w for w in rec.warnings)


@needs_samples
def test_dynamic_sample_is_not_misaligned_and_is_y_up():
    """dynamic.C3D lacks ANALOG:RATE (ezc3d misplaces its frames) and POINT:UNITS."""
    rec = read_c3d(SAMPLES / "dynamic.C3D")
    asis = rec.point("r asis")
    assert np.isfinite(asis).all(axis=1).sum() == 280  # as the c3d package reads it
    assert 0.870 < np.nanmin(asis[:, 1]) < np.nanmax(asis[:, 1]) < 0.940
    assert rec.y_screen == "+Z"  # it has no POINT:Y_SCREEN: SPEC's default, read as it is
    assert any("POINT:UNITS" in w for w in rec.warnings)


@needs_samples
def test_big_endian_and_integer_copies_of_one_trial_agree():
    ints = read_c3d(SAMPLES / "Eb015pi.c3d")
    for other in ("Eb015pr.c3d", "quirks/Eb015sr.c3d"):
        rec = read_c3d(SAMPLES / other)
        assert rec.labels == ints.labels
        both = np.isfinite(rec.points) & np.isfinite(ints.points)
        assert np.array_equal(np.isnan(rec.points), np.isnan(ints.points))
        assert np.abs(rec.points[both] - ints.points[both]).max() < 1e-4  # 0.1 mm of rounding
