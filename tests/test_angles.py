"""Joint angles of the tree, Plug-in Gait's outputs: the paper's animations, signs, round
trips, the PiG trial against Nexus (docs/model.md, joint angles)."""


import numpy as np
import pytest
from folders import SAMPLES
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from arms_animation.core import angles, pipeline, skeleton
from arms_animation.core import quaternion as quat
from arms_animation.core.errors import ArmsAnimationError
from arms_animation.core.plugin_gait.outputs import LABELS as PIG_LABELS
from arms_animation.core.plugin_gait.tree import key_output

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
    """Frame 125 is on Plug-in Gait's shoulder lock (flexion 90): the turn about the arm reads
    as rotation, abduction 0."""
    for label in ("LShoulderAngles", "RShoulderAngles"):
        assert np.allclose(lifting[label][0], [0, 0, 0], atol=0.01), label
        assert np.allclose(lifting[label][124], [90, 0, 90], atol=0.01), label
    assert np.allclose(lifting["LShoulderAngles"], lifting["RShoulderAngles"])  # mirror images


# Where Plug-in Gait itself reads other than 0 for the tree's neutral pose (arms forward, the
# hands thumb up, the feet flat): the shoulder's 90 of flexion, the wrist's 90 of rotation
# (0 is the palm forward of the anatomical position), the foot's long axis in the
# progression frame (-90 is a flat foot).
NEUTRAL_NONZERO = {"ShoulderAngles": [90, 0, 0], "WristAngles": [0, 0, 90],
                   "FootProgressAngles": [-90, 0, 0]}


def test_every_label_in_order_and_the_neutral_pose_reads_zero_but_where_pig_does_not(bending):
    assert tuple(bending) == angles.ANGLE_LABELS == PIG_LABELS and len(PIG_LABELS) == 26
    neutral = angles.clinical_angles(quat.identity((1, len(skeleton.NODES))))
    for label in PIG_LABELS:
        expected = NEUTRAL_NONZERO.get(label[1:], [0, 0, 0])
        assert same_angles(neutral[label][0], expected, atol=1e-9), label
        assert bending[label].shape == (125, 3)
        if "Elbow" not in label:  # bending moves the elbows only
            assert same_angles(bending[label], expected, atol=1e-9), label


def test_the_anatomical_position_reads_zero_at_the_shoulders():
    articulations = quat.identity((1, len(skeleton.NODES)))
    for node in ("left_shoulder", "right_shoulder"):
        articulations[0, skeleton.INDEX[node]] = aa(X, -90)  # arms hanging
    result = angles.clinical_angles(articulations)
    assert np.allclose(result["LShoulderAngles"], 0, atol=1e-9)
    assert np.allclose(result["RShoulderAngles"], 0, atol=1e-9)


@pytest.mark.parametrize("node, q, expected", [
    ("right_shoulder", quat.multiply(aa(Y, -90), aa(X, -90)), [0, 90, 0]),  # arm out sideways
    ("left_shoulder", quat.multiply(aa(Y, 90), aa(X, -90)), [0, 90, 0]),
    ("right_shoulder", quat.multiply(aa(Z, 30), aa(X, -90)), [0, 0, 30]),  # internal rotation
    ("left_shoulder", quat.multiply(aa(Z, -30), aa(X, -90)), [0, 0, 30]),
    ("right_hip", aa(X, 40), [40, 0, 0]),  # thigh forward: flexion
    ("left_hip", aa(X, 40), [40, 0, 0]),
    ("left_hip", aa(Y, -20), [0, 20, 0]),  # left thigh toward the midline (+X): adduction
    ("right_hip", aa(Y, 20), [0, 20, 0]),  # right thigh toward the midline (-X): adduction
    ("right_hip", aa(Z, 20), [0, 0, 20]),  # the front of the thigh turned in: internal
    ("left_hip", aa(Z, -20), [0, 0, 20]),
    ("right_knee", aa(X, -60), [60, 0, 0]),  # shank backward: flexion
    ("left_knee", aa(X, -60), [60, 0, 0]),
    ("right_elbow", aa(X, 90), [90, 0, 0]),  # forearm up from the forward arm
    ("left_elbow", aa(X, 90), [90, 0, 0]),
    ("right_ankle", aa(X, 15), [15, 0, 0]),  # toes up: dorsiflexion
    ("left_ankle", aa(X, -20), [-20, 0, 0]),  # plantarflexion
    ("back", aa(X, -10), [10, 0, 0]),  # the pelvis tipped forward: anterior tilt
    ("neck", aa(X, -30), [30, 0, 0]),  # the thorax bent forward on the pelvis
    ("neck", aa(Y, 10), [0, 10, 0]),  # leaning to the right
    ("head", aa(X, -20), [20, 0, 0]),  # the head bent forward on the thorax
])
def test_signs_per_joint_and_side(node, q, expected):
    assert np.allclose(angles.anatomical(node, q), expected, atol=1e-9)


@pytest.mark.parametrize("node", BALL)
def test_a_key_of_60_40_20_reads_back_60_40_20(node):
    q = angles.articulation(node, [60, 40, 20])
    assert np.isclose(quat.norm(q), 1.0)
    assert np.allclose(angles.anatomical(node, q), [60, 40, 20], atol=1e-9), node
    articulations = quat.identity((1, len(skeleton.NODES)))
    articulations[0, skeleton.INDEX[node]] = q
    midline = {"back": "RPelvisAngles", "neck": "RSpineAngles", "head": "RNeckAngles"}
    label = midline[node] if node in midline else \
        f"{node[0].upper()}{node.split('_')[1].capitalize()}Angles"
    # the same numbers in the file's angle point of that name
    assert np.allclose(angles.clinical_angles(articulations)[label], [[60, 40, 20]], atol=1e-9)


def _middle(node: str) -> int:
    """The written component that is the Cardan sequence's middle angle (it stays in +-90)."""
    output, side = key_output(node)
    return next(k for k, c in enumerate(output.signs(side)) if c.index == 1)


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(BALL), degrees, st.floats(-85, 85), degrees)
def test_cardan_round_trip_away_from_the_lock(node, first, middle, last):
    values = [first, last]
    values.insert(_middle(node), middle)
    q = angles.articulation(node, values)
    assert np.isclose(quat.norm(q), 1.0)
    assert np.allclose(angles.anatomical(node, q), values, atol=1e-6)


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(BALL), st.lists(st.floats(-1, 1), min_size=4, max_size=4).map(np.array))
def test_any_articulation_comes_back_from_its_angles(node, raw):
    assume(np.linalg.norm(raw) > 0.1)
    q = quat.normalize(raw)
    values = angles.anatomical(node, q)
    assume(abs(values[_middle(node)]) < 89.9)  # at the lock two components are one turn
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


def test_past_plug_in_gaits_shoulder_lock_the_globe_reads_what_was_meant():
    """Plug-in Gait's shoulder (X-Y-Z) has flexion in the middle: it locks at 90 and reads an
    arm raised forward to 150 as 30 of flexion with abduction 180; overhead by the side it
    reads as abduction 180. The globe angles read both as raised."""
    for node in ("left_shoulder", "right_shoulder"):
        q = angles.from_globe(node, [0, 180, 0])  # arm straight up, raised sideways
        assert np.allclose(quat.rotate(q, Y), Z, atol=1e-9)
        assert same_angles(angles.anatomical(node, q), [0, 180, 0])
        assert same_angles(angles.globe(node, q), [0, 180, 0])
        q = angles.from_globe(node, [90, 150, 0])  # raised forward past the horizontal
        assert same_angles(angles.anatomical(node, q), [30, 180, -90])
        assert same_angles(angles.globe(node, q), [90, 150, 0])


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
    articulations[0, skeleton.INDEX["neck"]] = angles.articulation("neck", [0, 10, 20])
    articulations[0, skeleton.INDEX["back"]] = angles.articulation("back", [5, 10, 20])
    result = angles.clinical_angles(articulations)
    assert np.allclose(result["RSpineAngles"], [[0, 10, 20]], atol=1e-9)
    assert np.allclose(result["LSpineAngles"], [[0, -10, -20]], atol=1e-9)
    assert np.allclose(result["RPelvisAngles"], [[5, 10, 20]], atol=1e-9)
    assert np.allclose(result["LPelvisAngles"], [[5, -10, -20]], atol=1e-9)


def test_swing_twist_reads_lifting_as_ninety_degrees_of_medial_rotation():
    for node, q in (("right_shoulder", aa(Y, -90)), ("left_shoulder", aa(Y, 90))):
        direction, twist = angles.swing_twist(node, q)
        assert np.allclose(direction, Y) and np.isclose(twist, 90)
        elevation, plane = angles.elevation_plane(node, direction)
        assert np.isclose(elevation, 90) and np.isclose(plane, 90)  # forward




# The tree's outputs on the Plug-in Gait trial against the file's own (Nexus's), RMS per
# component (deg): bounds a little above what was measured (docs/plug-in-gait.md has the
# figures and why they differ) and below what a flipped sign or a 90-degree offset gives
# wherever the component moves enough to tell (flexion of hip, knee, ankle, elbow ...).
TRIAL_BOUNDS = {
    "Pelvis": (12.5, 2.3, 1.5), "Hip": (12.5, 2.5, 22), "Knee": (2, 7, 10),
    "Ankle": (1.5, 2.5, 14), "FootProgress": (0.5, 0.5, 0.5), "Shoulder": (7, 3.5, 6),
    "Elbow": (1.5, 0.1, 0.1), "Wrist": (1.5, 0.5, 1), "Spine": (7.5, 3.5, 3.5),
    "Thorax": (6.5, 2.5, 3.5), "Neck": (6.5, 2, 4), "Head": (0.5, 0.5, 0.5),
    "AbsAnkleAngle": (1, 0.1, 0.1),
}


@pytest.fixture(scope="module")
def trial():
    from arms_animation.core.c3d import read_c3d
    from arms_animation.core.fit import fit

    recording = read_c3d(SAMPLES / "PiG_Motion-FlatFoot-Full.c3d")
    animation = fit(recording).animation
    return recording, angles.clinical_angles(animation.articulations, up=animation.screen[1],
                                             positions=animation.positions)


def test_the_trees_angles_on_the_plug_in_gait_trial_are_nexuss_within_bounds(trial):
    recording, ours = trial
    for label in PIG_LABELS:
        name = label[1:].removesuffix("Angles") if "Abs" not in label else label[1:]
        theirs, mine = recording.degrees(label), ours[label]
        difference = (mine - theirs + 180) % 360 - 180
        both = np.isfinite(difference).all(axis=1)
        assert both.sum() > 0.9 * len(theirs), label
        rms = np.sqrt(np.mean(difference[both] ** 2, axis=0))
        assert (rms < TRIAL_BOUNDS[name]).all(), (label, rms.round(2))
        for k in range(3):  # where a flipped sign would show, the bound catches it
            flipped = np.sqrt(np.mean(((-mine[both, k] - theirs[both, k] + 180) % 360 - 180) ** 2))
            if flipped > 3 * TRIAL_BOUNDS[name][k]:
                assert rms[k] < flipped / 3, (label, k)


def test_walking_minus_x_reads_the_same_pelvis_as_walking_plus_x_or_plus_y():
    from arms_animation.core.anthropometry import offsets
    from arms_animation.core.model import positions

    frames = 20
    key = angles.articulation("back", [8, 3, 5])  # against the model's own forward, +Y
    hip = angles.articulation("right_hip", [25, -4, 6])
    read = []
    for facing, turn in ((-X, 90), (X, -90), (Y, 0)):
        articulations = quat.identity((frames, len(skeleton.NODES)))
        articulations[:, 0] = quat.multiply(aa(Z, turn), key)
        articulations[:, skeleton.INDEX["right_hip"]] = hip
        root = np.linspace(0, 3, frames)[:, None] * facing + [0, 0, 1.0]  # 3 m along facing
        walk = positions(articulations, offsets(1.75), root)
        read.append(angles.clinical_angles(articulations, positions=walk))
    for label in ("LPelvisAngles", "RPelvisAngles", "RHipAngles", "LFootProgressAngles"):
        assert np.allclose(read[0][label], read[1][label], atol=1e-9), label
        assert np.allclose(read[0][label], read[2][label], atol=1e-9), label
    assert np.allclose(read[0]["RPelvisAngles"], [8, 3, 5], atol=1e-9)
    assert np.allclose(read[0]["LPelvisAngles"], [8, -3, -5], atol=1e-9)
    assert np.allclose(read[0]["RHipAngles"], [25, -4, 6], atol=1e-9)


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
    # the progression frame is the lab axis nearest the pelvis's facing: away from a tie
    forward = quat.rotate(body[0, 0], Y)
    facing = np.degrees(np.arctan2(forward[1], forward[0])) % 90
    assume(np.hypot(forward[0], forward[1]) > 0.3 and abs(facing - 45) > 2)
    assert same_angles(here, there)


# Plug-in Gait's y moves a segment to the outside (plane 0) or, at the hip, toward the midline
# (adduction positive, plane 180). The wrist's 0 is the palm forward: the tree's neutral hand,
# from which the limits measure, is its rotation 90.
Y_PLANE = {"shoulder": 0, "hip": 180, "neck": 0, "head": 0, "wrist": 0, "ankle": 0}


@pytest.mark.parametrize("node", [n for n in BALL if n != "back"])
def test_plug_in_gaits_components_move_the_segment_as_the_limits_name_them(node):
    """x swings the segment to the front, y sideways (which side: above), z twists it
    internally: what the anatomical ranges measure."""
    joint = node.removeprefix("left_").removeprefix("right_")
    base = np.array([0, 0, 90.0]) if joint == "wrist" else np.zeros(3)
    direction, twist = angles.swing_twist(node, angles.articulation(node, base + [30, 0, 0]))
    assert np.isclose(angles.elevation_plane(node, direction)[1], 90) and np.isclose(twist, 0)
    direction, twist = angles.swing_twist(node, angles.articulation(node, base + [0, 30, 0]))
    assert same_angles(angles.elevation_plane(node, direction)[1], Y_PLANE[joint])
    assert np.isclose(twist, 0, atol=1e-6)
    _, twist = angles.swing_twist(node, angles.articulation(node, base + [0, 0, 30]))
    assert np.isclose(twist, 30)
    for values in ([30, 0, 0], [0, 30, 0], [0, 0, 30]):
        elevation = angles.elevation_plane(node, angles.swing_twist(
            node, angles.articulation(node, base + values))[0])[0]
        assert np.isclose(elevation, 30 if values[2] == 0 else 0, atol=1e-6)


@pytest.mark.parametrize("node", HINGES)
def test_hinge_flexion_is_the_limits_flexion(node):
    direction, _ = angles.swing_twist(node, angles.articulation(node, [60, 0, 0]))
    flexion, deviation = angles.hinge_bend(node, direction)
    assert np.isclose(flexion, 60) and np.isclose(deviation, 0)


def test_tree_angles_are_the_outputs_of_the_segment_frames_built_in_full():
    """The tree's angles read each output off one articulation; built the long way (every
    segment's frame in the lab, R(turn) times its fixed axes, then parentᵀ · child through
    the markers' own function) they are the same, for any pose."""
    from arms_animation.core.model import evaluate
    from arms_animation.core.plugin_gait.outputs import (
        ABS_ANKLE,
        OUTPUTS,
        SIDES,
        abs_ankle_angle,
        output_angles,
    )
    from arms_animation.core.plugin_gait.tree import AXES, segment_node

    rng = np.random.default_rng(11)
    q = rng.normal(size=(200, len(skeleton.NODES), 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    g = quat.to_matrix(aa(Z, 30.0))  # a progression frame walking off the lab's axes
    fast = angles.clinical_angles(q, progression=g)
    _, turns = evaluate(q, np.zeros((len(skeleton.NODES), 3)))

    def frame(segment, side):
        if segment == "progression":
            return np.broadcast_to(g, (len(q), 3, 3))
        node = segment_node(segment, side)
        return quat.to_matrix(turns[:, skeleton.INDEX[node]]) @ AXES[node]

    for output in OUTPUTS:
        for side, letter in SIDES:
            slow = output_angles(output, side, frame(output.parent, side),
                                 frame(output.child, side))
            assert same_angles(fast[output.label(letter)], slow, atol=1e-9), output.label(letter)
    for side, letter in SIDES:
        slow = abs_ankle_angle(frame("tibia", side), frame("foot", side))
        assert np.allclose(fast[f"{letter}{ABS_ANKLE}"], slow, atol=1e-9)
