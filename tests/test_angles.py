"""Clinical joint angles: the paper's animations, round trips, conventions
(docs/model.md, joint angles)."""


import numpy as np
import pytest
from folders import SAMPLES
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from arms_animation.core import angles, pipeline, skeleton
from arms_animation.core import quaternion as quat
from arms_animation.core.errors import ArmsAnimationError

X, Y, Z = np.eye(3)
BALL = ["left_shoulder", "right_shoulder", "left_hip", "right_hip", "neck", "head", "back",
        "left_wrist", "right_wrist", "left_ankle", "right_ankle"]
HINGES = ["left_elbow", "right_elbow", "left_knee", "right_knee"]
degrees = st.floats(-170, 170)


def aa(axis, deg):
    return quat.from_axis_angle(axis, np.radians(deg))


def same_angles(a, b, atol=1e-6):
    """Equal as angles: -180 and 180 are one."""
    return np.allclose((np.subtract(a, b) + 180) % 360 - 180, 0, atol=atol)


def same_rotation(p, q):
    return np.allclose(p, q, atol=1e-7) or np.allclose(p, -q, atol=1e-7)


@pytest.fixture(scope="module")
def bending():
    return angles.clinical_angles(pipeline.build("bending").articulations)


@pytest.fixture(scope="module")
def lifting():
    return angles.clinical_angles(pipeline.build("lifting").articulations)


def test_bending_elbows_read_135_and_0_at_the_papers_frames(bending):
    left, right = bending["LElbowAngles"], bending["RElbowAngles"]
    assert np.allclose(left[[0, 62, 124], 0], [0, 135, 0], atol=0.01)
    assert np.allclose(right[[0, 62, 124], 0], [135, 0, 135], atol=0.01)
    assert np.allclose(left[:, 1:], 0) and np.allclose(right[:, 1:], 0)  # hinges: x only


def test_lifting_shoulders_start_at_zero_and_end_flexed_and_internally_rotated(lifting):
    for label in ("LShoulderAngles", "RShoulderAngles"):
        assert np.allclose(lifting[label][0], [0, 0, 0], atol=0.01), label
        assert np.allclose(lifting[label][124], [90, 0, 90], atol=0.01), label
    assert np.allclose(lifting["LShoulderAngles"], lifting["RShoulderAngles"])  # mirror images


def test_every_label_in_order_and_nothing_else_moves(bending):
    assert tuple(bending) == angles.ANGLE_LABELS and len(angles.ANGLE_LABELS) == 12
    for label in angles.ANGLE_LABELS:
        assert bending[label].shape == (125, 3)
        if "Elbow" not in label and "Shoulder" not in label:
            assert np.allclose(bending[label], 0, atol=1e-9), label
    # the neutral pose's arms point forward: 90 degrees of shoulder flexion
    assert np.allclose(bending["LShoulderAngles"], [90, 0, 0])


@pytest.mark.parametrize("node, q, expected", [
    ("right_shoulder", quat.multiply(aa(Y, -90), aa(X, -90)), [0, 90, 0]),  # arm out sideways
    ("left_shoulder", quat.multiply(aa(Y, 90), aa(X, -90)), [0, 90, 0]),
    ("right_shoulder", quat.multiply(aa(Z, 30), aa(X, -90)), [0, 0, 30]),  # internal rotation
    ("left_shoulder", quat.multiply(aa(Z, -30), aa(X, -90)), [0, 0, 30]),
    ("right_hip", aa(X, 40), [40, 0, 0]),  # leg forward
    ("right_hip", aa(Y, -20), [0, 20, 0]),  # leg out to the right
    ("left_hip", aa(Y, 20), [0, 20, 0]),  # leg out to the left
    ("right_knee", aa(X, -60), [60, 0, 0]),  # shank backward
    ("neck", aa(X, -30), [30, 0, 0]),  # bending forward
    ("neck", aa(Y, 10), [0, 10, 0]),  # leaning to the right
    ("right_wrist", aa(X, 20), [20, 0, 0]),  # hand up, toward the palm
    ("right_wrist", aa(Z, -10), [0, 10, 0]),  # toward the thumb (radial) side
    ("right_ankle", aa(X, 15), [15, 0, 0]),  # dorsiflexion
])
def test_signs_per_joint_and_side(node, q, expected):
    assert np.allclose(angles.anatomical(node, q), expected, atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(BALL), degrees, st.floats(-85, 85), degrees)
def test_cardan_round_trip_away_from_the_lock(node, flexion, abduction, rotation):
    values = [flexion, abduction, rotation]
    q = angles.articulation(node, values)
    assert np.isclose(quat.norm(q), 1.0)
    assert np.allclose(angles.anatomical(node, q), values, atol=1e-6)


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(BALL), st.lists(st.floats(-1, 1), min_size=4, max_size=4).map(np.array))
def test_any_articulation_comes_back_from_its_angles(node, raw):
    assume(np.linalg.norm(raw) > 0.1)
    q = quat.normalize(raw)
    values = angles.anatomical(node, q)
    assume(abs(values[1]) < 89.9)  # at the lock flexion and rotation are one turn
    assert same_rotation(angles.articulation(node, values), q)


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(HINGES), st.floats(-179, 179))
def test_hinge_round_trip(node, flexion):
    q = angles.articulation(node, [flexion, 0, 0])
    assert np.allclose(angles.anatomical(node, q), [flexion, 0, 0], atol=1e-6)


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(["left_shoulder", "right_shoulder"]), degrees, st.floats(1, 179), degrees)
def test_globe_round_trip(node, plane, elevation, rotation):
    q = angles.from_globe(node, [plane, elevation, rotation])
    assert np.allclose(angles.globe(node, q), [plane, elevation, rotation], atol=1e-6)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(-1, 1), min_size=4, max_size=4).map(np.array))
def test_left_and_right_read_mirrored_poses_alike(raw):
    assume(np.linalg.norm(raw) > 0.1)
    q = quat.normalize(raw)
    mirrored = q * np.array([1, 1, -1, -1])
    for right in ("right_shoulder", "right_hip", "right_wrist", "right_knee"):
        left = right.replace("right", "left")
        assert same_angles(angles.anatomical(right, q), angles.anatomical(left, mirrored))


@pytest.mark.parametrize("globe, words", [
    ([0, 90, 0], "out to the side"), ([90, 90, 0], "forward"), ([0, 180, 0], "overhead"),
])
def test_globe_angles_point_the_arm_where_isb_says(globe, words):
    for node, outside in (("right_shoulder", X), ("left_shoulder", -X)):
        arm = quat.rotate(angles.from_globe(node, globe), Y)  # the upper arm's direction
        expected = {"out to the side": outside, "forward": Y, "overhead": Z}[words]
        assert np.allclose(arm, expected, atol=1e-9), (node, words)


@pytest.mark.parametrize("elevation", [0, 180])
@pytest.mark.parametrize("rotation", [-120, -30, 0, 45, 170])
def test_globe_at_its_poles_reads_plane_0_and_the_whole_turn(elevation, rotation):
    for node in ("left_shoulder", "right_shoulder"):
        q = angles.from_globe(node, [0, elevation, rotation])
        assert same_angles(angles.globe(node, q), [0, elevation, rotation]), node


def test_overhead_reaches_past_the_cardan_lock():
    for node in ("left_shoulder", "right_shoulder"):
        q = angles.from_globe(node, [0, 180, 0])  # arm straight up, raised sideways
        assert np.allclose(quat.rotate(q, Y), Z, atol=1e-9)
        assert same_angles(angles.anatomical(node, q), [180, 0, 180])  # Cardan: flexion 180 ...
        assert same_angles(angles.globe(node, q), [0, 180, 0])  # globe: what was meant


def test_the_pelvis_is_read_against_the_labs_own_vertical():
    articulations = quat.identity((2, len(skeleton.NODES)))
    y_up = articulations.copy()
    y_up[:, 0] = aa(X, -90)  # a body upright in a Y-up lab: its Z is the lab's +Y
    tilted = y_up.copy()
    tilted[1, 0] = quat.multiply(aa(X, -90), aa(X, -10))  # and tilted forward by 10 degrees
    assert np.allclose(angles.clinical_angles(y_up, up="+Y")["RPelvisAngles"], 0, atol=1e-9)
    pelvis = angles.clinical_angles(tilted, up="Y")
    assert np.allclose(pelvis["RPelvisAngles"][1], [10, 0, 0], atol=1e-9)
    assert np.allclose(pelvis["LPelvisAngles"][1], [10, 0, 0], atol=1e-9)
    assert np.allclose(angles.clinical_angles(articulations)["RPelvisAngles"], 0)
    with pytest.raises(ArmsAnimationError, match="vertical"):
        angles.clinical_angles(articulations, up="+W")


def test_left_spine_and_pelvis_are_the_right_ones_mirrored():
    articulations = quat.identity((1, len(skeleton.NODES)))
    articulations[0, skeleton.INDEX["neck"]] = quat.multiply(aa(Y, 10), aa(Z, 20))
    result = angles.clinical_angles(articulations)
    assert np.allclose(result["LSpineAngles"], result["RSpineAngles"] * [1, -1, -1])
    assert np.allclose(result["RSpineAngles"], [[0, 10, 20]], atol=1e-9)


def test_swing_twist_reads_lifting_as_ninety_degrees_of_medial_rotation():
    for node, q in (("right_shoulder", aa(Y, -90)), ("left_shoulder", aa(Y, 90))):
        direction, twist = angles.swing_twist(node, q)
        assert np.allclose(direction, Y) and np.isclose(twist, 90)
        elevation, plane = angles.elevation_plane(node, direction)
        assert np.isclose(elevation, 90) and np.isclose(plane, 90)  # forward




def test_fitted_elbow_and_knee_flexion_agree_with_plug_in_gaits_own():
    from arms_animation.core.c3d import read_c3d
    from arms_animation.core.fit import fit

    recording = read_c3d(SAMPLES / "PiG_Motion-FlatFoot-Full.c3d")
    ours = angles.clinical_angles(fit(recording).animation.articulations, up=recording.y_screen)
    for label in ("LElbowAngles", "RElbowAngles", "LKneeAngles", "RKneeAngles"):
        theirs, mine = recording.point(label)[:, 0], ours[label][:, 0]
        both = np.isfinite(theirs) & np.isfinite(mine)
        assert both.sum() > 0.9 * len(theirs), label
        rms = np.sqrt(np.mean((mine[both] - theirs[both]) ** 2))
        assert rms < 2.0, (label, rms)


@settings(max_examples=100, deadline=None)
@given(st.sampled_from(["+X", "-X", "+Y", "-Y", "+Z", "-Z"]),
       st.lists(st.floats(-1, 1), min_size=4, max_size=4).map(np.array))
def test_the_pelvis_reads_alike_in_a_lab_of_any_vertical(up, raw):
    """The same body, stood in a lab whose vertical is ``up``, has the same pelvis angles."""
    assume(np.linalg.norm(raw) > 0.1)
    body = quat.identity((1, len(skeleton.NODES)))
    body[0, 0] = quat.normalize(raw)
    sign, axis = (-1.0 if up[0] == "-" else 1.0), "XYZ".index(up[1])
    stood = body.copy()
    stood[0, 0] = quat.multiply(quat.arc(Z, sign * np.eye(3)[axis]), body[0, 0])
    here = angles.clinical_angles(stood, up=up)["RPelvisAngles"]
    there = angles.clinical_angles(body)["RPelvisAngles"]
    assume(abs(there[0, 1]) < 89)  # away from the lock both read one way
    assert same_angles(here, there)


@pytest.mark.parametrize("node", [n for n in BALL if n != "back"])
def test_cardan_components_move_the_segment_the_way_the_limits_name_them(node):
    """Flexion swings the segment to the front, abduction to the outside, rotation twists it
    internally: the same words as the anatomical ranges use."""
    direction, twist = angles.swing_twist(node, angles.articulation(node, [30, 0, 0]))
    assert np.isclose(angles.elevation_plane(node, direction)[1], 90) and np.isclose(twist, 0)
    direction, twist = angles.swing_twist(node, angles.articulation(node, [0, 30, 0]))
    assert np.isclose(angles.elevation_plane(node, direction)[1], 0) and np.isclose(twist, 0)
    _, twist = angles.swing_twist(node, angles.articulation(node, [0, 0, 30]))
    if skeleton.side(node):
        assert np.isclose(twist, 30)
    else:  # the spine's axial rotation is to the left; its range is symmetric
        assert np.isclose(abs(twist), 30)
    for values in ([30, 0, 0], [0, 30, 0], [0, 0, 30]):
        elevation = angles.elevation_plane(node, angles.swing_twist(
            node, angles.articulation(node, values))[0])[0]
        assert np.isclose(elevation, 30 if values[2] == 0 else 0, atol=1e-6)


@pytest.mark.parametrize("node", HINGES)
def test_hinge_flexion_is_the_limits_flexion(node):
    direction, _ = angles.swing_twist(node, angles.articulation(node, [60, 0, 0]))
    flexion, deviation = angles.hinge_bend(node, direction)
    assert np.isclose(flexion, 60) and np.isclose(deviation, 0)
