"""The paper's two animations, frame by frame, against docs/model.md
(timing and the paper's two animations)."""

import numpy as np
import pytest

from arms_animation.core import anthropometry, pipeline, skeleton
from arms_animation.core import quaternion as quat

FRAMES = np.arange(1, 126)
X, Y, Z = np.eye(3)


def at(animation, node):
    return animation.positions[:, skeleton.INDEX[node]]


def unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


@pytest.fixture(scope="module", params=["bending", "lifting"])
def animation(request):
    return pipeline.build(request.param)


def test_timing_is_25_fps_for_125_frames(animation):
    assert animation.fps == 25 and animation.frames == 125
    assert animation.stature == anthropometry.DEFAULT_STATURE


def test_legs_head_and_back_do_not_move(animation):
    for node in ("back", "left_hip", "left_knee", "left_ankle", "right_hip", "right_knee",
                 "right_ankle", "neck", "head", "left_shoulder", "right_shoulder"):
        assert np.allclose(at(animation, node), at(animation, node)[0], atol=1e-12), node


def test_bending_elbow_angles_follow_the_papers_timing():
    bending = pipeline.build("bending")
    p = 1 - np.abs(1 - 2 * (FRAMES - 1) / 124)  # docs/model.md, timing
    for side, expected in (("left", 135 * p), ("right", 135 * (1 - p))):
        upper = at(bending, f"{side}_elbow") - at(bending, f"{side}_shoulder")
        fore = at(bending, f"{side}_wrist") - at(bending, f"{side}_elbow")
        angle = np.degrees(np.arccos(np.clip(np.sum(unit(upper) * unit(fore), 1), -1, 1)))
        assert np.allclose(angle, expected, atol=1e-6), side
        # the forearm bends in the sagittal plane, up toward the face
        assert np.allclose(fore[:, 0], 0, atol=1e-12)
        assert np.all(fore[:, 2] >= -1e-12)
        # the paper's text, without the formula: fully bent at one end, straight at the other
        ends = {"left": [0, 135, 0], "right": [135, 0, 135]}[side]
        assert np.allclose(angle[[0, 62, 124]], ends, atol=1e-6), side


def test_bending_full_flexion_points_toward_the_face():
    bending = pipeline.build("bending")
    fore = at(bending, "left_wrist") - at(bending, "left_elbow")
    assert np.allclose(unit(fore[62]), [0, -np.sqrt(0.5), np.sqrt(0.5)], atol=1e-12)
    fore = at(bending, "right_wrist") - at(bending, "right_elbow")
    assert np.allclose(unit(fore[0]), [0, -np.sqrt(0.5), np.sqrt(0.5)], atol=1e-12)
    assert np.allclose(unit(fore[62]), Y, atol=1e-12)


def _power_slerp(q0, q1, t):
    """SLERP written independently as q0 (q0^-1 q1)^t via axis-angle."""
    delta = quat.multiply(quat.conjugate(q0), q1)
    if delta[0] < 0:
        delta = -delta
    axis, angle = quat.to_axis_angle(delta)
    return quat.multiply(q0, quat.from_axis_angle(axis, angle * t))


def test_lifting_upper_arm_directions_are_the_papers_slerp():
    lifting = pipeline.build("lifting")
    p = (FRAMES - 1) / 124
    start = quat.from_axis_angle(X, np.radians(-90))
    for side, end_angle in (("left", 90), ("right", -90)):
        end = quat.from_axis_angle(Y, np.radians(end_angle))
        expected = np.array([quat.rotate(_power_slerp(start, end, t), Y) for t in p])
        upper = unit(at(lifting, f"{side}_elbow") - at(lifting, f"{side}_shoulder"))
        assert np.allclose(upper, expected, atol=1e-9), side


def test_lifting_arms_stay_straight_and_rise_from_hanging_to_forward():
    lifting = pipeline.build("lifting")
    for side in ("left", "right"):
        upper = unit(at(lifting, f"{side}_elbow") - at(lifting, f"{side}_shoulder"))
        fore = unit(at(lifting, f"{side}_wrist") - at(lifting, f"{side}_elbow"))
        assert np.allclose(upper, fore, atol=1e-12)
        assert np.allclose(upper[0], -Z, atol=1e-12)
        assert np.allclose(upper[-1], Y, atol=1e-12)
        assert np.all(np.diff(upper[:, 2]) > 0)  # rises monotonically


def test_lifting_arcs_outward_as_mirror_images():
    lifting = pipeline.build("lifting")
    left, right = at(lifting, "left_wrist"), at(lifting, "right_wrist")
    assert np.allclose(left * [-1, 1, 1], right, atol=1e-12)
    shoulder = at(lifting, "right_shoulder")[0, 0]
    assert np.all(right[1:-1, 0] > shoulder)  # outward, never across the body
    assert np.isclose(right[0, 0], shoulder) and np.isclose(right[-1, 0], shoulder)


def test_the_built_in_motions_lie_within_the_anatomical_range(animation):
    assert animation.warnings == ()
