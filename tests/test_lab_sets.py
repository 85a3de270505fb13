"""Marker sets of other labs: BTS/Davis, OptiTrack/Motive's clusters, ISB/CAST-style labels."""

import numpy as np
import pytest
from folders import SAMPLES
from motive_recording import write_motive
from synthetic_markers import generated, on_segment, write_labelled

from arms_animation.core.c3d import read_c3d
from arms_animation.core.errors import ArmsAnimationError
from arms_animation.core.marker_sets import joint_centres
from arms_animation.core.skeleton import INDEX, LABELS


def _error_mm(centres, truth):
    """Per joint, the median distance (mm) from the truth; NaN for a joint never measured."""
    distance = np.linalg.norm(centres.positions - truth, axis=2).T
    return {label: float(np.median(e[np.isfinite(e)])) * 1000 if np.isfinite(e).any()
            else float("nan") for label, e in zip(LABELS, distance, strict=True)}


# --- BTS / Davis --------------------------------------------------------------------------

def test_bts_labels_are_recognised_with_their_rules():
    centres = joint_centres(read_c3d(SAMPLES / "BTS.c3d"))
    assert centres.marker_set == "bts"
    assert centres.rules["left_hip"].startswith("Harrington 2007 hip regression (l asis")
    assert centres.rules["right_knee"] == "single marker r knee 1 (approximate)"
    assert centres.rules["left_shoulder"].startswith(
        "Rab 2002: 17 % of the acromion distance below l should, along sacrum to c7")
    assert {"left_knee", "left_shoulder", "neck"} <= centres.approximate
    # no malleolus, head or arm markers in the set: said, not invented
    assert any("LAJC RAJC HEAD LEJC LWJC REJC RWJC" in w for w in centres.warnings)


def test_bts_forced_by_name_gives_the_same_centres():
    recording = read_c3d(SAMPLES / "BTS.c3d")
    auto, named = joint_centres(recording), joint_centres(recording, "bts")
    assert named.marker_set == "bts"
    np.testing.assert_array_equal(auto.positions, named.positions)


# --- OptiTrack / Motive -------------------------------------------------------------------

@pytest.fixture(scope="module")
def motive(tmp_path_factory):
    return write_motive(tmp_path_factory.mktemp("motive"))


def test_motive_clusters_give_functional_hips_and_shoulders(motive):
    path, truth, _ = motive
    centres = joint_centres(read_c3d(path))
    assert centres.marker_set == "motive"
    error = _error_mm(centres, truth)
    for label in ("LHJC", "RHJC", "LSJC", "RSJC"):
        rule = centres.rules[{"L": "left", "R": "right"}[label[0]]
                             + ("_hip" if label[1] == "H" else "_shoulder")]
        assert rule.startswith("functional, sphere fit over the trial")
        assert error[label] < 5.0
    assert error["LWJC"] < 3 and error["BACK"] < 3  # the wrist pair straddles the wrist
    # the placement rules: approximate, as far off as the docs say (knee 50, ankle and elbow
    # 40 mm: where the markers sit) and no farther
    for label, expected in (("LKJC", 50), ("RAJC", 40), ("LEJC", 40), ("HEAD", 70)):
        assert error[label] < expected + 5
    assert {"left_knee", "right_ankle", "left_elbow", "head"} <= centres.approximate


def test_a_motive_prefix_is_any_word_before_the_underscore(tmp_path):
    path, _, _ = write_motive(tmp_path, prefix="Actor_01")
    assert joint_centres(read_c3d(path)).marker_set == "motive"


def test_motive_with_regression_asked_keeps_the_placement_rules(motive):
    path, _, _ = motive
    centres = joint_centres(read_c3d(path), hips="regression")
    assert centres.rules["left_hip"].startswith("Harrington 2007")
    assert "left_hip" in centres.approximate
    assert not centres.rules["left_shoulder"].startswith("functional")


# --- functional hips on other sets --------------------------------------------------------

def test_functional_hips_on_the_btkdata_trial_measure_the_moving_side_only():
    recording = read_c3d(SAMPLES / "FunctionalLHip.c3d")
    centres = joint_centres(recording, hips="functional")
    assert centres.rules["left_hip"].startswith(
        "functional, SCoRE (Ehrig 2006) over the trial: LASI RASI LPSI RPSI and LTHI LKNE LF01")
    residual = float(centres.rules["left_hip"].rsplit("residual ", 1)[1].split(" mm")[0])
    assert residual < 10
    # the right leg stood still: it keeps the regression, with the threshold in the warning
    assert not centres.rules["right_hip"].startswith("functional")
    assert any(w.startswith("RHJC: the trial moves too little") and "at least 20" in w
               for w in centres.warnings)


def test_a_functional_trial_carries_its_hip_centre_to_another_recording():
    trial = read_c3d(SAMPLES / "FunctionalLHip.c3d")
    itself = joint_centres(trial, hips="functional")
    carried = joint_centres(trial, hips="functional", functional_trial=trial)
    assert "over a functional trial" in carried.rules["left_hip"]
    left = INDEX["left_hip"]
    gap = np.linalg.norm(carried.positions[:, left] - itself.positions[:, left], axis=1)
    assert np.nanmax(gap) < 0.001


def test_an_unknown_hip_choice_is_one_line():
    with pytest.raises(ArmsAnimationError, match="hip centres 'sphere': give one of"):
        joint_centres(read_c3d(SAMPLES / "BTS.c3d"), hips="sphere")


# --- ISB / CAST-style labels --------------------------------------------------------------

ISB = """
name = "reach"
fps = 50
frames = 60
[joints.right_shoulder]
keys = [ { frame = 1, plane = 90, elevation = 20 }, { frame = 60, plane = 60, elevation = 80 } ]
[joints.right_elbow]
keys = [ { frame = 1, flexion = 10 }, { frame = 60, flexion = 80 } ]
"""


def _isb_recording(tmp_path, arm_sided: bool):
    places, turns, animation = generated(tmp_path, ISB)
    o = animation.offsets
    side = "R_" if arm_sided else ""
    table = {
        "ASISl": ("back", (-0.12, 0.08, -0.05)), "ASISr": ("back", (0.12, 0.08, -0.05)),
        "PSISl": ("back", (-0.05, -0.08, -0.03)), "PSISr": ("back", (0.05, -0.08, -0.03)),
        "STER": ("neck", (0.0, 0.08, -0.02)), "XIPH": ("neck", (0.0, 0.10, -0.18)),
        "C7": ("neck", (0.0, -0.08, 0.02)), "T10": ("neck", (0.0, -0.10, -0.22)),
        "T1": ("neck", (0.0, -0.08, 0.0)),
        f"{side}ACRO_tip": ("neck", tuple(o[12] + (0.0, 0.0, 0.04))),
        "L_ACRO_tip": ("neck", tuple(-o[12] + (0.0, 0.0, 0.04))),
        f"{side}EPICl": ("right_shoulder", tuple(o[13] + (0.035, 0.0, 0.0))),
        f"{side}EPICm": ("right_shoulder", tuple(o[13] - (0.035, 0.0, 0.0))),
        f"{side}STYLr": ("right_elbow", tuple(o[14] + (0.03, 0.0, 0.0))),
        f"{side}STYLu": ("right_elbow", tuple(o[14] - (0.03, 0.0, 0.0))),
    }
    labels = [f"Subject:{name}" for name in table]
    points = np.stack([on_segment(places, turns, node, [local])[:, 0]
                       for node, local in table.values()], axis=1)
    path = tmp_path / "isb.c3d"
    write_labelled(path, points, animation.fps, labels)
    return path, places


@pytest.mark.parametrize("arm_sided", [True, False])
def test_isb_labels_take_the_midpoint_rules(tmp_path, arm_sided):
    path, truth = _isb_recording(tmp_path, arm_sided)
    centres = joint_centres(read_c3d(path))
    assert centres.rules["right_elbow"].startswith("midpoint of Subject:")
    assert "EPICl" in centres.rules["right_elbow"] and "STYLr" in centres.rules["right_wrist"]
    assert centres.rules["left_hip"].startswith("Harrington 2007 hip regression (Subject:ASISl")
    assert centres.rules["right_shoulder"].startswith("Rab 2002")
    error = _error_mm(centres, truth)
    assert error["REJC"] < 1 and error["RWJC"] < 1
    said = any("no side in the labels: read as the right arm" in w for w in centres.warnings)
    assert said is not arm_sided


# --- the refusal of a file no set fits ----------------------------------------------------

def test_a_file_of_no_known_set_is_refused_in_one_short_line_pointing_to_the_docs():
    with pytest.raises(ArmsAnimationError) as refused:
        joint_centres(read_c3d(SAMPLES / "Eb015pi.c3d"))
    line = str(refused.value)
    assert "\n" not in line and len(line) - len(str(SAMPLES)) < 230
    assert "the closest is plug-in-gait" in line and "docs/marker-sets.md" in line
    assert "RFT1 RFT2" in line
    assert refused.value.option == "markers"


def test_a_named_set_the_file_lacks_says_what_it_lacks():
    with pytest.raises(ArmsAnimationError) as refused:
        joint_centres(read_c3d(SAMPLES / "BTS.c3d"), "plug-in-gait")
    line = str(refused.value)
    assert ("the closest is plug-in-gait (Plug-in Gait markers), which lacks LASI RASI LTHI"
            " LKNE and" in line)
    assert "and 17 more" in line and len(line) - len(str(SAMPLES)) < 230
