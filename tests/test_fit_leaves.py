"""The tree's leaves turn with Plug-in Gait's feet, hands and head where the markers give them."""

from __future__ import annotations

import numpy as np
import pytest
from folders import SAMPLES

from arms_animation.core import quaternion as quat
from arms_animation.core.c3d import read_c3d
from arms_animation.core.fit import fit
from arms_animation.core.model import evaluate, positions
from arms_animation.core.plugin_gait.measurements import subject_measurements
from arms_animation.core.plugin_gait.model import pig_segments, recording_markers
from arms_animation.core.skeleton import INDEX

LEAVES = {"left_ankle": ("left", "foot"), "right_ankle": ("right", "foot"),
          "left_wrist": ("left", "hand"), "right_wrist": ("right", "hand"),
          "head": (None, "head")}


@pytest.fixture(scope="module")
def walk():
    recording = read_c3d(str(SAMPLES / "PiG_Motion-FlatFoot-Full.c3d"))
    return recording, fit(recording)


def _degrees(q: np.ndarray) -> np.ndarray:
    return np.degrees(2 * np.arccos(np.clip(np.abs(q[..., 0]), 0.0, 1.0)))


def test_each_leaf_turns_with_its_plug_in_gait_segment(walk):
    """The leaf's global rotation seen in the segment frame's axes is one rotation in every
    frame (within 0.5 degrees of its mean), built from the markers here independently."""
    recording, result = walk
    animation = result.animation
    segments = pig_segments(recording_markers(recording), subject_measurements(recording))
    _, turns = evaluate(animation.articulations, animation.offsets)
    for leaf, (side, name) in LEAVES.items():
        segment = segments.head if side is None else getattr(segments.side(side), name)
        frame = segment.frame
        known = np.isfinite(frame).all(axis=(1, 2))
        assert known.sum() >= 280, leaf  # the head has 285 frames, the others all 315
        seen = quat.multiply(quat.conjugate(quat.from_matrix(frame[known])),
                             turns[known, INDEX[leaf]])
        seen = quat.same_hemisphere(seen)
        mean = quat.normalize(seen.mean(axis=0))
        spread = _degrees(quat.multiply(quat.conjugate(mean), seen))
        assert spread.max() < 0.5, (leaf, spread.max())
        # and it does move: the leaf's own articulation changes by degrees over the walk
        local = animation.articulations[known, INDEX[leaf]]
        assert _degrees(quat.multiply(quat.conjugate(local[:1]), local)).max() > 5.0, leaf


def test_the_leaves_move_no_joint_centre(walk):
    _, result = walk
    animation = result.animation
    again = positions(animation.articulations, animation.offsets, animation.root)
    valid = animation.valid
    assert np.abs(again - animation.positions)[valid].max() < 1e-12


def test_the_report_names_each_leaf_and_what_turns_it(walk):
    _, result = walk
    leaves = result.report.leaves
    assert {label: fit.source for label, fit in leaves.items()} == {
        "LAJC": "Plug-in Gait left foot", "RAJC": "Plug-in Gait right foot",
        "LWJC": "Plug-in Gait left hand", "RWJC": "Plug-in Gait right hand",
        "HEAD": "Plug-in Gait head"}
    assert leaves["HEAD"].frames == 285 and leaves["LAJC"].frames == 315
    assert result.report.to_dict()["leaves"]["LAJC"]["source"] == "Plug-in Gait left foot"


def test_without_those_markers_the_leaves_stay_at_rest_and_the_report_says_why():
    result = fit(SAMPLES / "Gait.c3d")
    leaves = result.animation.articulations[:, [INDEX[leaf] for leaf in LEAVES]]
    assert np.array_equal(leaves, np.broadcast_to(quat.identity(), leaves.shape))
    report = result.report.leaves
    assert sorted(report) == ["HEAD", "LAJC", "LWJC", "RAJC", "RWJC"]
    assert all(fit.source is None and fit.frames == 0 for fit in report.values())
    assert report["HEAD"].why == "no marker LFHD, RFHD, LBHD, RBHD"
    assert all(fit.why for fit in report.values())
