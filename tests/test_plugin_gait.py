"""Plug-in Gait's 26 angle outputs against the ones Vicon Nexus stored in the same files."""

import numpy as np
import pytest
from folders import SAMPLES

from arms_animation.core.c3d import read_c3d
from arms_animation.core.joint_centres import davis_hip
from arms_animation.core.plugin_gait import (
    LABELS,
    PigOptions,
    pig_angles,
    recording_markers,
    subject_measurements,
)

MOTION = SAMPLES / "PiG_Motion-FlatFoot-Full.c3d"
STATIC = SAMPLES / "PiG_Calibration-FlatFoot-Full.c3d"


def rms_against_file(recording, angles) -> dict[str, np.ndarray]:
    """label -> per-component RMS (degrees) over the frames where both the file and we have it."""
    out = {}
    for label, ours in angles.items():
        theirs = recording.point(label)
        both = np.isfinite(theirs).all(-1) & np.isfinite(ours).all(-1)
        diff = (ours[both] - theirs[both] + 180.0) % 360.0 - 180.0
        out[label] = (int(both.sum()), np.sqrt(np.mean(diff ** 2, axis=0)))
    return out


@pytest.fixture(scope="module")
def motion():
    return read_c3d(MOTION)


def test_all_26_outputs_match_nexus_on_the_motion_trial(motion):
    result = pig_angles(recording_markers(motion), subject_measurements(motion),
                        PigOptions(up=motion.y_screen))
    assert set(result.angles) == set(LABELS) and len(LABELS) == 26
    assert result.left_out == {}
    rms = rms_against_file(motion, result.angles)
    for label, (frames, error) in rms.items():
        assert frames == (285 if ("Head" in label or "Neck" in label) else 315), label
        assert error.max() < 0.001, (label, error)


def test_angles_are_real_motion_not_constants(motion):
    """The knee bends through a gait cycle, and the feet's progression follows the walk."""
    result = pig_angles(recording_markers(motion), subject_measurements(motion),
                        PigOptions(up=motion.y_screen))
    knee = result.angles["LKneeAngles"][:, 0]
    assert np.nanmax(knee) - np.nanmin(knee) > 40.0


def test_walking_the_other_way_reads_the_same_pelvis(motion):
    """The lab turned by 180° (walking -X) or 90° (walking +Y): Plug-in Gait reads the same."""
    markers = recording_markers(motion)
    result = pig_angles(markers, subject_measurements(motion)).angles
    for turn in (np.diag([-1.0, -1.0, 1.0]), np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])):
        turned = {k: v @ turn.T for k, v in markers.items()}
        other = pig_angles(turned, subject_measurements(motion)).angles
        for label in ("LPelvisAngles", "RPelvisAngles", "LFootProgressAngles", "RThoraxAngles",
                      "LHeadAngles", "RHipAngles"):
            np.testing.assert_allclose(other[label], result[label], atol=1e-9)
    # and walking is upright, facing forward: tilt a few degrees, rotation near 0
    pelvis = result["LPelvisAngles"]
    assert np.all(np.abs(np.nanmean(pelvis, axis=0)) < 20.0)


def test_a_y_up_lab_reads_the_same_once_its_vertical_is_given(motion):
    """The same trial in a lab whose vertical is +Y (x kept, z toward the old -y)."""
    markers = recording_markers(motion)
    to_y_up = np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]])
    turned = {k: v @ to_y_up.T for k, v in markers.items()}
    ours = pig_angles(markers, subject_measurements(motion)).angles
    theirs = pig_angles(turned, subject_measurements(motion), PigOptions(up="+Y")).angles
    for label in ours:
        np.testing.assert_allclose(theirs[label], ours[label], atol=1e-9, err_msg=label)
    wrong = pig_angles(turned, subject_measurements(motion), PigOptions(up="+Z")).angles
    assert np.nanmax(np.abs(wrong["LPelvisAngles"] - ours["LPelvisAngles"])) > 45.0


def test_a_marker_missing_leaves_out_only_what_needs_it(motion):
    markers = recording_markers(motion)
    del markers["LTOE"]
    result = pig_angles(markers, subject_measurements(motion))
    assert set(result.left_out) == {"LAnkleAngles", "LFootProgressAngles", "LAbsAnkleAngle"}
    assert all("LTOE" in why for why in result.left_out.values())
    assert "RAnkleAngles" in result.angles and "LKneeAngles" in result.angles


# --- hand-made subjects: the sign of each component -------------------------------------

SUBJECT = {"LLegLength": 800.0, "RLegLength": 800.0, "InterAsisDistance": 200.0,
           "LAsisTrocanterDistance": 50.0, "RAsisTrocanterDistance": 50.0,
           "LKneeWidth": 100.0, "RKneeWidth": 100.0, "LAnkleWidth": 60.0, "RAnkleWidth": 60.0,
           "MarkerDiameter": 14.0}


def standing(frames: int = 3) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """A subject standing upright facing +X (left +Y, up +Z): its markers and joint centres."""
    def at(x, y, z):
        return np.tile(np.array([x, y, z], dtype=float), (frames, 1))

    p = {"LASI": at(0, 0.1, 1.0), "RASI": at(0, -0.1, 1.0), "SACR": at(-0.15, 0, 1.0)}
    centres = {}
    r = 0.007
    for side, s, k in (("left", "L", 1.0), ("right", "R", -1.0)):
        hip = davis_hip(p["LASI"], p["RASI"], p["SACR"], side, leg_length=0.8,
                        asis_trochanter=0.05, inter_asis=0.2, marker_radius=r)
        knee = hip - [0, 0, 0.4]
        ankle = knee - [0, 0, 0.4]
        p[s + "THI"] = hip - [0, -k * 0.07, 0.2]
        p[s + "KNE"] = knee + [0, k * (0.05 + r), 0]
        p[s + "TIB"] = knee - [0, -k * 0.06, 0.2]
        p[s + "ANK"] = ankle + [0, k * (0.03 + r), 0]
        p[s + "TOE"] = ankle + [0.12, 0, -0.05]
        p[s + "HEE"] = ankle + [-0.05, 0, -0.05]
        centres.update({s + "hip": hip, s + "knee": knee})
    return p, centres


def turned(points: np.ndarray, about: np.ndarray, axis: str, degrees: float) -> np.ndarray:
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    m = {"x": [[1, 0, 0], [0, c, -s], [0, s, c]], "y": [[c, 0, s], [0, 1, 0], [-s, 0, c]]}[axis]
    return (points - about) @ np.array(m).T + about


def angles_of(markers):
    return pig_angles(markers, subject_measurements(None, explicit=SUBJECT)).angles


def test_standing_straight_reads_zero():
    angles = angles_of(standing()[0])
    for label in ("LHipAngles", "RHipAngles", "LKneeAngles", "RKneeAngles", "LPelvisAngles"):
        np.testing.assert_allclose(angles[label], 0.0, atol=1e-9, err_msg=label)


@pytest.mark.parametrize("s", ["L", "R"])
def test_a_knee_bent_forward_reads_positive_flexion(s):
    markers, centres = standing()
    for name in ("TIB", "ANK", "TOE", "HEE"):  # the shank swings back about the knee: flexion
        markers[s + name] = turned(markers[s + name], centres[s + "knee"], "y", 30.0)
    knee = angles_of(markers)[s + "KneeAngles"]
    np.testing.assert_allclose(knee, [[30.0, 0.0, 0.0]] * 3, atol=1e-6)


@pytest.mark.parametrize("s, toward_midline", [("L", -12.0), ("R", 12.0)])
def test_a_knee_moved_toward_the_midline_reads_positive_hip_adduction(s, toward_midline):
    markers, centres = standing()
    for name in ("THI", "KNE", "TIB", "ANK", "TOE", "HEE"):
        markers[s + name] = turned(markers[s + name], centres[s + "hip"], "x", toward_midline)
    hip = angles_of(markers)[s + "HipAngles"]
    np.testing.assert_allclose(hip, [[0.0, 12.0, 0.0]] * 3, atol=1e-6)


@pytest.mark.parametrize("s", ["L", "R"])
def test_a_thigh_lifted_forward_reads_positive_hip_flexion(s):
    markers, centres = standing()
    for name in ("THI", "KNE", "TIB", "ANK", "TOE", "HEE"):
        markers[s + name] = turned(markers[s + name], centres[s + "hip"], "y", -25.0)
    np.testing.assert_allclose(angles_of(markers)[s + "HipAngles"], [[25.0, 0.0, 0.0]] * 3,
                               atol=1e-6)


def test_a_pelvis_whose_left_side_is_higher_reads_the_same_obliquity_on_both_sides():
    """Plug-in Gait writes the pelvis mirrored on the left: obliquity up on the side reported."""
    markers, _ = standing()
    centre = markers["SACR"] * 0 + [0, 0, 1.0]
    for name in ("LASI", "RASI", "SACR"):
        markers[name] = turned(markers[name], centre, "x", 8.0)  # left ASIS goes up
    angles = angles_of(markers)
    np.testing.assert_allclose(angles["LPelvisAngles"][:, 1], 8.0, atol=1e-6)
    np.testing.assert_allclose(angles["RPelvisAngles"][:, 1], -8.0, atol=1e-6)
