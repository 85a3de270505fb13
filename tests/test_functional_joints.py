"""The functional stage: which joints the clusters allow, over the trial or a calibration trial."""

import numpy as np
from synthetic_markers import generated, on_segment
from test_functional import PELVIS, THIGH

from arms_animation.core.functional_joints import measure
from arms_animation.core.skeleton import INDEX

WALK_IN_PLACE = """
name = "steps"
fps = 50
frames = 100
[joints.left_hip]
keys = [ { frame = 1, flexion = 0 }, { frame = 50, flexion = 25 }, { frame = 100, flexion = 0 } ]
"""


def finder(places, turns, side_thigh=THIGH):
    labels = {}
    for name, point in zip(("LASI", "RASI", "LPSI", "RPSI"), PELVIS, strict=True):
        labels[name] = on_segment(places, turns, "back", [point])[:, 0]
    for i, point in enumerate(side_thigh[:2]):
        labels[("LTHI", "LKNE")[i]] = on_segment(places, turns, "left_hip", [point])[:, 0]
        mirrored = (-point[0], point[1], point[2])
        labels[("RTHI", "RKNE")[i]] = on_segment(places, turns, "right_hip", [mirrored])[:, 0]

    def find(role):
        return (labels[role], role) if role in labels else None
    return find


def test_a_two_marker_thigh_gives_the_hip_by_the_sphere_fit_and_a_still_side_falls_back(tmp_path):
    places, turns, _ = generated(tmp_path)
    measured, warnings = measure(finder(places, turns))
    assert [m.node for m in measured] == ["left_hip"]
    left = measured[0]
    assert "sphere fit over the trial: LASI RASI LPSI RPSI and LTHI LKNE" in left.rule
    assert np.linalg.norm(left.centre - places[:, INDEX["left_hip"]], axis=1).max() < 0.002
    assert any(w.startswith("RHJC: the trial moves too little") for w in warnings)


def test_a_calibration_trial_carries_the_centre_to_a_trial_that_moves_little(tmp_path):
    places, turns, _ = generated(tmp_path)
    calibration = finder(places, turns)
    motion_places, motion_turns, _ = generated(tmp_path, WALK_IN_PLACE)
    alone, _ = measure(finder(motion_places, motion_turns))
    assert not alone  # 25 deg of flexion alone does not fix a centre
    measured, _ = measure(finder(motion_places, motion_turns), trial=calibration)
    left = next(m for m in measured if m.node == "left_hip")
    assert "over a functional trial" in left.rule
    truth = motion_places[:, INDEX["left_hip"]]
    assert np.linalg.norm(left.centre - truth, axis=1).max() < 0.002
