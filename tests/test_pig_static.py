"""A static calibration trial: its own angles as Nexus wrote them, and the offsets it yields."""

import dataclasses

import numpy as np
import pytest
from folders import SAMPLES
from test_plugin_gait import rms_against_file

from arms_animation.core.c3d import read_c3d
from arms_animation.core.errors import ArmsAnimationError
from arms_animation.core.plugin_gait import (
    PigOptions,
    pig_angles,
    pig_segments,
    recording_markers,
    subject_measurements,
)
from arms_animation.core.plugin_gait.static import (
    check_same_subject,
    looks_static,
    segment_lengths,
    static_offsets,
)

MOTION = SAMPLES / "PiG_Motion-FlatFoot-Full.c3d"
STATIC = SAMPLES / "PiG_Calibration-FlatFoot-Full.c3d"
STORED = ("LStaticPlantFlex", "LStaticRotOff", "RStaticPlantFlex", "RStaticRotOff", "HeadOffset")


@pytest.fixture(scope="module")
def motion():
    return read_c3d(MOTION)


@pytest.fixture(scope="module")
def static():
    return read_c3d(STATIC)


def offsets_of(static, foot_flat=True):
    return static_offsets(static.path, recording_markers(static), subject_measurements(static),
                          up=static.y_screen, foot_flat=foot_flat)


def test_the_static_trial_fitted_as_a_calibration_reproduces_its_own_26_outputs(static):
    result = pig_angles(recording_markers(static), subject_measurements(static),
                        PigOptions(up=static.y_screen, static_trial=True, foot_flat=True))
    assert len(result.angles) == 26
    for label, (frames, error) in rms_against_file(static, result.angles).items():
        assert frames == 94 and error.max() < 0.001, (label, error)


def test_its_offsets_are_the_ones_nexus_stored_for_the_motion_trial(static, motion):
    values = offsets_of(static).values()
    for name in STORED:
        stored = float(motion.parameter("PROCESSING", name)[0])
        assert values[name] == pytest.approx(stored, abs=1e-5), name


def test_the_foot_flat_option_changes_the_foot_offsets_not_the_head(static):
    flat, sloped = offsets_of(static, True), offsets_of(static, False)
    assert abs(flat.right_plant_flex - sloped.right_plant_flex) > 0.01
    assert flat.head_offset == sloped.head_offset


def test_the_motion_trial_with_offsets_from_its_static_trial_matches_nexus(static, motion):
    m = subject_measurements(motion, static=offsets_of(static))
    assert m.left.static_plant_flex.source == f"static trial {static.path}"
    assert m.left.leg_length.source == "PROCESSING"  # a static trial gives only its offsets
    result = pig_angles(recording_markers(motion), m, PigOptions(up=motion.y_screen))
    assert len(result.angles) == 26
    for label, (_, error) in rms_against_file(motion, result.angles).items():
        assert error.max() < 0.001, (label, error)


def test_without_the_offsets_the_ankle_and_head_read_off(motion):
    bare = {k: v for k, v in motion.parameters["PROCESSING"].items()
            if "STATIC" not in k and k != "HEADOFFSET"}
    unstated = dataclasses.replace(motion, parameters={**motion.parameters, "PROCESSING": bare})
    result = pig_angles(recording_markers(motion), subject_measurements(unstated))
    rms = rms_against_file(motion, result.angles)
    assert rms["RAnkleAngles"][1][0] > 5.0 and rms["LHeadAngles"][1][0] > 10.0


def test_a_standing_trial_looks_static_and_a_walk_does_not(static, motion):
    assert looks_static(recording_markers(static), static.y_screen)
    assert not looks_static(recording_markers(motion), motion.y_screen)


def test_another_subjects_static_trial_is_refused_naming_both_files_and_the_segment(static, motion):
    options = PigOptions(up=motion.y_screen)
    ours = segment_lengths(pig_segments(recording_markers(motion), subject_measurements(motion),
                                        options))
    theirs = segment_lengths(pig_segments(recording_markers(static), subject_measurements(static),
                                          options))
    assert set(ours) == set(theirs) and len(ours) == 8
    check_same_subject(static.path, theirs, motion.path, ours)  # the same subject: accepted
    taller = {k: v * 1.2 if "shank" in k else v for k, v in theirs.items()}
    with pytest.raises(ArmsAnimationError, match="left shank") as caught:
        check_same_subject("other.c3d", taller, motion.path, ours)
    assert "other.c3d" in str(caught.value) and str(motion.path) in str(caught.value)


def test_a_trial_with_neither_feet_nor_head_gives_no_offsets(static):
    markers = {k: v for k, v in recording_markers(static).items()
               if not k.endswith(("TOE", "HEE", "FHD", "BHD"))}
    with pytest.raises(ArmsAnimationError, match="static trial needs"):
        static_offsets(static.path, markers, subject_measurements(static))


# --- one trial with its options: what the command line runs ------------------------------

def test_a_motion_trial_with_its_static_trial_gives_nexus_angles_and_the_offsets(static, motion):
    from arms_animation.core.plugin_gait.trial import TrialOptions, trial_angles

    result = trial_angles(motion, TrialOptions(static=static, foot_flat=True))
    assert result.offsets.path == static.path and result.warnings == ()
    assert result.measurements.head_offset.source == f"static trial {static.path}"
    for label, (_, error) in rms_against_file(motion, result.angles).items():
        assert error.max() < 0.001, (label, error)


def test_a_calibration_gives_its_own_angles_and_the_offsets_nexus_stored(static, motion):
    from arms_animation.core.plugin_gait.trial import TrialOptions, trial_angles

    result = trial_angles(static, TrialOptions(calibration=True, foot_flat=True))
    assert len(result.angles) == 26
    for label, (_, error) in rms_against_file(static, result.angles).items():
        assert error.max() < 0.001, (label, error)
    for name, value in result.offsets.values().items():
        assert value == pytest.approx(float(motion.parameter("PROCESSING", name)[0]), abs=1e-5)


@pytest.mark.parametrize("which, options, said", [
    ("motion", {"foot_flat": True}, "foot-flat option applies where static offsets"),
    ("motion", {"calibration": True}, "travels .* m; a calibration is fitted on a standing"),
])
def test_options_that_do_not_fit_the_trial_are_refused(static, motion, which, options, said):
    from arms_animation.core.plugin_gait.trial import TrialOptions, trial_angles

    with pytest.raises(ArmsAnimationError, match=said):
        trial_angles({"motion": motion, "static": static}[which], TrialOptions(**options))


def test_a_standing_trial_fitted_as_a_walk_is_hinted(static):
    from arms_animation.core.plugin_gait.trial import TrialOptions, trial_angles

    result = trial_angles(static, TrialOptions())
    assert any("looks like a standing trial" in w for w in result.warnings)
    assert result.offsets is None


def test_another_subjects_static_trial_is_refused(static, motion):
    from arms_animation.core.plugin_gait.trial import TrialOptions, trial_angles

    shrunk = {k: v for k, v in static.parameters["PROCESSING"].items()}
    shrunk["LLEGLENGTH"] = shrunk["RLEGLENGTH"] = np.array([500.0])  # another, smaller subject
    other = dataclasses.replace(static, parameters={**static.parameters, "PROCESSING": shrunk},
                                points=static.points * 0.7)
    with pytest.raises(ArmsAnimationError, match="is not a static trial of the subject of"):
        trial_angles(motion, TrialOptions(static=other))
