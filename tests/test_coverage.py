"""How many of the 15 joints a recording measured, and the warning of a fit that measured few."""

import numpy as np
from folders import SAMPLES

from arms_animation.core.c3d import read_c3d
from arms_animation.core.coverage import coverage
from arms_animation.core.marker_sets import joint_centres


def test_plug_in_gait_forced_on_a_motion_analysis_file_measures_three_joints_and_says_so():
    centres = joint_centres(read_c3d(SAMPLES / "Gait.c3d"), "plug-in-gait")
    found = coverage(centres.positions)
    assert found.measured == ("BACK", "LHJC", "RHJC")
    assert found.headline().startswith("3 of the 15 joints measured")
    assert "only 3 of the 15 joints were measured" in found.warning()
    assert "the other 12 are the tree's guess" in found.warning()


def test_the_right_set_on_the_same_file_measures_fourteen_without_a_warning():
    found = coverage(joint_centres(read_c3d(SAMPLES / "Gait.c3d")).positions)
    assert found.count == 14 and found.warning() is None
    assert found.headline() == "14 of the 15 joints measured (not guessed), all 14 in 194 of " \
        "487 frames"


def test_frames_are_counted_per_joint_and_for_all_together():
    centres = np.zeros((10, 15, 3))
    centres[:, 8:] = np.nan  # head and arms never
    centres[:4, 3] = np.nan  # the left ankle missing in four frames
    found = coverage(centres)
    assert found.count == 8 and found.warning() is None  # 8 of 15 is not fewer than half
    assert found.frames["LAJC"] == 6 and found.whole_frames == 6
    centres[:, 7] = np.nan
    assert "only 7 of the 15" in coverage(centres).warning()
    assert coverage(np.full((5, 15, 3), np.nan)).headline() == "none of the 15 joints measured"
