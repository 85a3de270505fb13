"""Anatomical ranges: what is refused, what is allowed, what clamping does
(docs/model.md, anatomical limits)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from arms_animation.core import angles, limits
from arms_animation.core import quaternion as quat

X, Y, Z = np.eye(3)
JOINTS = [n for n in ("neck", "head", "left_shoulder", "right_shoulder", "left_elbow",
                      "right_wrist", "left_hip", "right_knee", "left_ankle")]


def aa(axis, degrees):
    return quat.from_axis_angle(axis, np.radians(degrees))


def mirror(q):
    """The same pose on the other side of the body (reflection in the X = 0 plane)."""
    return q * np.array([1, 1, -1, -1])


@pytest.mark.parametrize("node, q", [
    ("left_elbow", aa(X, 0)), ("left_elbow", aa(X, 145)), ("right_elbow", aa(X, 135)),
    ("right_shoulder", aa(X, -90)), ("right_shoulder", aa(Y, -90)), ("left_shoulder", aa(Y, 90)),
    ("right_shoulder", aa(X, 90)),  # arm straight up
    ("right_hip", aa(X, 90)), ("right_knee", aa(X, -90)), ("neck", aa(X, -30)),
    ("back", aa(Y, 180)),  # the root turns the whole body: no limit
])
def test_natural_poses_are_within_range(node, q):
    assert limits.violations(node, q) == {}


@pytest.mark.parametrize("node, q, words", [
    ("left_elbow", aa(X, 180), "flexion 180.0 deg exceeds 145"),
    ("left_elbow", aa(X, 146), "flexion 146.0 deg exceeds 145"),
    ("right_elbow", aa(X, -10), "does not bend backward"),
    ("right_elbow", aa(Z, 40), "sideways bend"),
    ("right_shoulder", aa(X, 180), "extension"),  # arm straight back
    ("left_shoulder", aa(Y, -90), "lateral rotation 90.0 deg exceeds 80"),
    ("right_knee", aa(X, 20), "does not bend backward"),
    ("right_hip", aa(X, 150), "flexion"),
    ("neck", aa(X, -100), "flexion 100.0 deg exceeds 80"),  # bending forward
    ("neck", aa(X, 40), "extension 40.0 deg exceeds 25"),  # leaning back
])
def test_unnatural_poses_are_refused_with_the_reason(node, q, words):
    assert words in limits.violations(node, q)[0]


def test_lifting_ends_with_ninety_degrees_of_medial_rotation_on_both_sides():
    for node, q in (("right_shoulder", aa(Y, -90)), ("left_shoulder", aa(Y, 90))):
        _, twist = angles.swing_twist(node, q)
        assert np.isclose(twist, 90)
        assert limits.violations(node, quat.multiply(q, aa(Y, 15 * np.sign(q[2])))) != {}


@settings(max_examples=200, deadline=None)
@given(arrays(float, 4, elements=st.floats(-1, 1)).filter(lambda q: np.linalg.norm(q) > 0.1),
       st.sampled_from(["left_shoulder", "right_elbow", "left_hip", "right_knee", "neck"]))
def test_left_and_right_agree_on_mirrored_poses(q, node):
    q = quat.normalize(q)
    other = node.replace("left", "right") if "left" in node else node.replace("right", "left")
    assert bool(limits.violations(node, q)) == bool(limits.violations(other, mirror(q)))


@settings(max_examples=300, deadline=None)
@given(arrays(float, 4, elements=st.floats(-1, 1)).filter(lambda q: np.linalg.norm(q) > 0.1),
       st.sampled_from(JOINTS))
def test_clamping_always_lands_within_range_and_keeps_legal_poses(q, node):
    q = quat.normalize(q)
    clamped = limits.clamp(node, q)
    assert np.isclose(quat.norm(clamped), 1.0)
    assert limits.violations(node, clamped) == {}
    if not limits.violations(node, q):
        assert np.allclose(clamped, q)


def test_clamping_an_elbow_keeps_its_plane():
    clamped = limits.clamp("left_elbow", aa(X, 170))
    assert np.allclose(quat.rotate(clamped, Y), quat.rotate(aa(X, 145), Y))
