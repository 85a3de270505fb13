"""The fit (docs/fitting.md): synthetic joint centres with known offsets and root, then samples."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from folders import SAMPLES

from arms_animation.core import anthropometry, model, pipeline, skeleton
from arms_animation.core import quaternion as quat
from arms_animation.core.angles import clinical_angles
from arms_animation.core.c3d import read_c3d, write_c3d
from arms_animation.core.errors import ArmsAnimationError
from arms_animation.core.fit import fit, fit_centres
from arms_animation.core.fit_options import FitOptions
from arms_animation.core.fit_report import Segment
from arms_animation.core.marker_sets import JointCentres

AT = skeleton.INDEX


def centres(points, forward=None):
    """Measured joint centres as ``joint_centres`` hands them over (the "joint-centres" set)."""
    return JointCentres(positions=points, rules={}, approximate=frozenset(),
                        marker_set="joint-centres", forward=forward, warnings=())


def subject_motion(frames=400, seed=1, neck_turn=0.3):
    """A subject of unusual proportions walking about: every limb bent, twisted, moving."""
    rng = np.random.default_rng(seed)
    art = quat.normalize(rng.normal(size=(frames, 15, 4)))
    art[:, AT["neck"]] = quat.from_axis_angle(rng.normal(size=(frames, 3)),
                                             rng.uniform(0, neck_turn, frames))
    # every hinge bent past the fit's SURE (12 degrees), where a limb's own plane sets its twist
    # exactly; a nearly straight one takes it from its neighbours (tests/test_fit_flips.py)
    for side in ("left", "right"):
        art[:, AT[f"{side}_knee"]] = quat.from_axis_angle([1, 0, 0], -rng.uniform(0.25, 2, frames))
        art[:, AT[f"{side}_elbow"]] = quat.from_axis_angle([1, 0, 0], rng.uniform(0.25, 2, frames))
    offsets = anthropometry.offsets(1.6) + rng.uniform(-0.03, 0.03, (15, 3))
    offsets[AT["back"]] = 0.0
    offsets[AT["neck"], :2] = offsets[AT["head"], :2] = 0.0
    for side in ("left", "right"):
        offsets[AT[f"{side}_knee"]] = offsets[AT[f"{side}_ankle"]] = (0, 0, -0.41)
        offsets[AT[f"{side}_elbow"]] = (0, 0.29, 0)
        offsets[AT[f"{side}_wrist"]] = (0, 0.25, 0)
    root = np.cumsum(rng.normal(scale=0.01, size=(frames, 3)), axis=0) + (0.5, 2.0, 1.0)
    return model.positions(art, offsets, root), offsets


@pytest.mark.parametrize("name", ["bending", "lifting"])
def test_a_generated_motion_is_given_back_within_a_hundredth_of_a_millimetre(name):
    animation = pipeline.build(name, stature=1.62)
    turn = quat.from_axis_angle([0.3, 0.2, 1.0], 0.7)  # standing anywhere in the lab
    articulations = animation.articulations.copy()
    articulations[:, AT["back"]] = quat.multiply(turn, articulations[:, AT["back"]])
    root = np.linspace((0.2, 1.0, 0.9), (1.2, 3.0, 1.0), animation.frames)
    measured = model.positions(articulations, animation.offsets, root)
    result = fit_centres(centres(measured), 25.0)
    assert np.max(np.abs(result.animation.positions - measured)) < 1e-5
    assert np.allclose(result.animation.root, root, atol=1e-8)
    assert result.report.fitted_frames == animation.frames and result.report.rmse_mm < 0.01


def test_any_subject_any_motion_is_given_back_with_its_segment_lengths():
    measured, offsets = subject_motion()
    result = fit_centres(centres(measured), 100.0)
    assert np.max(np.abs(result.animation.positions - measured)) < 1e-5
    lengths = np.linalg.norm(result.animation.offsets, axis=1)
    assert np.allclose(lengths, np.linalg.norm(offsets, axis=1), atol=1e-9)
    segments = result.report.segments
    assert segments["LHJC-LKJC"] == Segment(length_mm=410.0, spread_mm=0.0)
    assert result.animation.valid.all()


def test_the_fit_is_an_ordinary_animation_with_hinges_as_pure_x():
    measured, _ = subject_motion(frames=50)
    animation = fit_centres(centres(measured), 100.0, first_frame=7,
                            screen=("+Y", "+Z")).animation
    assert animation.first_frame == 7 and animation.screen == ("+Y", "+Z")
    assert animation.fps == 100.0 and animation.articulations.shape == (50, 15, 4)
    for hinge in ("left_knee", "right_knee", "left_elbow", "right_elbow"):
        assert np.allclose(animation.articulations[:, AT[hinge], 2:], 0.0, atol=1e-12)
    for leaf in ("head", "left_ankle", "right_wrist"):
        assert np.allclose(animation.articulations[:, AT[leaf]], (1, 0, 0, 0))
    again = model.positions(animation.articulations, animation.offsets, animation.root)
    assert np.allclose(again, animation.positions)


def test_a_knee_bent_backward_reads_as_negative_flexion_not_a_half_turn_of_the_hip():
    frames = 60
    art = quat.identity((frames, 15))
    bend = np.radians(np.concatenate((np.linspace(40, -6, 30), np.linspace(-6, 40, 30))))
    art[:, AT["left_knee"]] = quat.from_axis_angle([1, 0, 0], -bend)  # flexion is -X
    measured = model.positions(art, anthropometry.offsets(), np.zeros((frames, 3)))
    animation = fit_centres(centres(measured), 100.0).animation
    hip = animation.articulations[:, AT["left_hip"]]
    assert np.allclose(np.abs(hip[:, 0]), 1.0, atol=1e-9)  # no twist of the hip at all
    knee = animation.articulations[:, AT["left_knee"]]
    flexion = -2 * np.arctan2(knee[:, 1], knee[:, 0])
    assert np.allclose(flexion, bend, atol=1e-9)


def test_a_missing_centre_leaves_its_dependants_out_and_the_rest_fitted():
    measured, _ = subject_motion(frames=100)
    gappy = measured.copy()
    gappy[10:20, AT["left_knee"]] = np.nan
    result = fit_centres(centres(gappy), 100.0)
    valid = result.animation.valid
    assert not valid[10:20, [AT["left_knee"], AT["left_ankle"]]].any()
    assert np.isnan(result.animation.positions[10:20, AT["left_ankle"]]).all()
    others = [i for i in range(15) if i not in (AT["left_knee"], AT["left_ankle"])]
    assert valid[:, others].all()
    assert np.allclose(result.animation.positions[10:20, others], measured[10:20, others])
    assert result.report.fitted_frames == 90
    assert result.report.left_out == {"LKJC": 10, "LAJC": 10}


def test_short_gaps_are_filled_when_asked_and_reported():
    measured, _ = subject_motion(frames=100)
    gappy = measured.copy()
    gappy[10:14, AT["right_elbow"]] = np.nan
    result = fit_centres(centres(gappy), 100.0, options=FitOptions(fill_gaps=5))
    assert result.animation.valid.all() and result.report.fitted_frames == 100
    assert result.report.filled_samples == 4 * 3
    assert result.report.options.fill_gaps == 5


def test_the_arms_survive_a_missing_head():
    measured, _ = subject_motion(frames=200)
    gappy = measured.copy()
    gappy[50:80, AT["head"]] = np.nan
    result = fit_centres(centres(gappy), 100.0)
    arms = [AT[f"{s}_{j}"] for s in ("left", "right") for j in ("shoulder", "elbow", "wrist")]
    assert result.animation.valid[:, arms].all()
    error = np.linalg.norm(result.animation.positions - measured, axis=2)[50:80, arms]
    assert error.max() < 0.003  # metres


def test_out_of_range_motion_is_reported_not_refused_and_clamped_when_asked():
    measured, _ = subject_motion(frames=100)  # random hips: far beyond the textbook ranges
    result = fit_centres(centres(measured), 100.0, first_frame=11)
    report = result.report.out_of_range
    assert "left_hip" in report and report["left_hip"].frames > 0
    assert report["left_hip"].first_frame >= 11 and "deg" in report["left_hip"].first
    clamped = fit_centres(centres(measured), 100.0, options=FitOptions(clamp=True))
    assert clamped.report.options.clamp is True
    assert clamped.report.rmse_mm > result.report.rmse_mm


def test_the_report_as_json_has_null_for_what_nothing_measured():
    measured, _ = subject_motion(frames=50)
    report = fit_centres(centres(measured), 100.0, options=FitOptions(angles=True)).report
    unmeasured = dataclasses.replace(report, rmse_mm=float("nan"))
    data = json.loads(unmeasured.to_json())
    assert data["rmse_mm"] is None and data["rmse_all_mm"] == report.rmse_all_mm
    assert data["options"]["angles"] is True and data["joints"]["LKJC"]["frames"] == 50
    assert data["segments"]["LHJC-LKJC"] == {"length_mm": 410.0, "spread_mm": 0.0}


def test_bad_options_are_refused_naming_the_option():
    measured, _ = subject_motion(frames=20)
    for options, option in (({"fill_gaps": -1}, "fill_gaps"), ({"lowpass": -6.0}, "lowpass"),
                            ({"lowpass": 60.0}, "lowpass"), ({"fill_gaps": 2.5}, "fill_gaps"),
                            ({"marker_diameter": 14.0}, "marker_diameter"),
                            ({"refine": "yes"}, "refine")):
        with pytest.raises(ArmsAnimationError) as error:
            fit_centres(centres(measured), 100.0, options=FitOptions(**options))
        assert error.value.option == option


def test_a_lowpass_is_applied_and_recorded():
    measured, _ = subject_motion(frames=300)
    noisy = measured + np.random.default_rng(4).normal(scale=0.003, size=measured.shape)
    plain = fit_centres(centres(noisy), 100.0)
    smooth = fit_centres(centres(noisy), 100.0, options=FitOptions(lowpass=6.0))
    assert smooth.report.options.lowpass == 6.0
    jitter = lambda p: np.abs(np.diff(p, 2, axis=0)).mean()  # noqa: E731
    assert jitter(smooth.animation.positions) < 0.2 * jitter(plain.animation.positions)


def test_refining_lowers_the_error_on_noisy_centres():
    measured, _ = subject_motion(frames=300)
    noisy = measured + np.random.default_rng(4).normal(scale=0.005, size=measured.shape)
    closed = fit_centres(centres(noisy), 100.0).report
    refined = fit_centres(centres(noisy), 100.0, options=FitOptions(refine=True)).report
    assert refined.rmse_all_mm < 0.9 * closed.rmse_all_mm
    assert refined.options.refine is True


def test_a_file_of_our_own_labels_fits_back_to_its_positions(tmp_path):
    animation = pipeline.build("lifting", stature=1.81)
    path = tmp_path / "ours.c3d"
    write_c3d(path, animation.positions, animation.fps)
    result = fit(read_c3d(path), FitOptions(markers="joint-centres"))
    assert result.report.markers == "joint-centres"
    assert np.max(np.abs(result.animation.positions - animation.positions)) < 1e-5


def sample(name):
    path = SAMPLES / name
    return read_c3d(path)


@pytest.mark.parametrize("refine, target", [(False, 6.0), (True, 4.0)])
def test_the_plug_in_gait_trial_meets_the_accuracy_targets(refine, target):
    report = fit(sample("PiG_Motion-FlatFoot-Full.c3d"), FitOptions(refine=refine)).report
    assert report.markers == "pig-outputs"  # the file's own joint centres
    assert report.fitted_frames == report.frames == 315
    assert report.rmse_mm <= target
    assert max(joint.rmse_mm for joint in report.joints.values()) <= 12.0
    assert 0.3 < report.segments["LHJC-LKJC"].length_mm / 1000 < 0.5


@pytest.mark.parametrize("name", ["PiG_Motion-FlatFoot-Full.c3d",
                                  "PiG_Calibration-FlatFoot-Full.c3d", "Gait.c3d"])
def test_the_samples_fit_with_default_options(name):
    recording = sample(name)
    result = fit(recording)
    animation = result.animation
    assert animation.frames == recording.frames and animation.fps == recording.rate
    assert animation.first_frame == recording.first_frame
    assert result.report.fitted_frames > 0.3 * recording.frames
    assert result.report.rmse_mm < 12.0
    kept = animation.valid
    assert np.isfinite(animation.positions[kept]).all()
    assert np.isnan(animation.positions[~kept]).all()


def test_a_joint_the_recording_never_measured_is_left_out_of_the_fitted_file():
    recording = sample("Gait.c3d")  # no head markers at all
    result = fit(recording)
    head = skeleton.INDEX["head"]
    assert not result.animation.valid[:, head].any()
    assert result.animation.valid[:, skeleton.INDEX["left_knee"]].any()
    assert any(w.startswith("HEAD: never measured") for w in result.report.warnings)


def test_a_static_trial_gives_the_offsets():
    motion, static = sample("PiG_Motion-FlatFoot-Full.c3d"), sample(
        "PiG_Calibration-FlatFoot-Full.c3d")
    result = fit(motion, FitOptions(static=static))
    own = fit(static)
    assert np.allclose(result.animation.offsets, own.animation.offsets)
    assert result.report.options.static_path() == static.path
    assert result.report.rmse_mm < 10.0  # 8.8 mm: the static's lengths, not the trial's own


def test_the_y_up_sample_fits_through_its_mapping_file():
    mapping = Path(__file__).resolve().parents[1] / "docs" / "examples" / "dynamic-mapping.toml"
    result = fit(sample("dynamic.C3D"), FitOptions(markers=str(mapping)))
    report = result.report
    assert report.fitted_frames > 100 and report.rmse_mm < 8.0
    # the file has no POINT:Y_SCREEN; the mapping's up = "+Y" is the lab's vertical
    assert result.animation.screen == ("+X", "+Y")
    assert any("up = +Y" in w for w in report.warnings)
    pelvis = clinical_angles(result.animation.articulations, up=result.animation.screen[1])
    tilt = np.nanmedian(pelvis["LPelvisAngles"][:, 0])
    assert abs(tilt) < 10.0  # upright, not the 90 deg a Z-up reading gives


def test_the_refinement_reaches_scipys_least_squares_optimum():
    from scipy.optimize import least_squares

    measured, _ = subject_motion(frames=6, seed=3)
    noisy = measured + np.random.default_rng(8).normal(scale=0.01, size=measured.shape)
    closed = fit_centres(centres(noisy), 100.0).animation
    refined = fit_centres(centres(noisy), 100.0, options=FitOptions(refine=True)).animation
    balls = [AT[n] for n in ("back", "neck", "left_hip", "right_hip", "left_shoulder",
                             "right_shoulder")]
    hinges = [AT[n] for n in ("left_knee", "right_knee", "left_elbow", "right_elbow")]

    def residuals(x, f):
        art = closed.articulations[f : f + 1].copy()
        for k, j in enumerate(balls):
            turn = x[3 + 3 * k : 6 + 3 * k]
            angle = np.linalg.norm(turn)
            art[0, j] = quat.multiply(art[0, j], quat.from_axis_angle(
                turn if angle else (1, 0, 0), angle))
        for k, j in enumerate(hinges):
            flexion = 2 * np.arctan2(art[0, j, 1], art[0, j, 0]) + x[21 + k]
            art[0, j] = quat.from_axis_angle((1, 0, 0), flexion)
        root = closed.root[f : f + 1] + x[:3]
        return (model.positions(art, closed.offsets, root) - noisy[f : f + 1]).ravel()

    for f in range(len(noisy)):
        best = least_squares(residuals, np.zeros(25), args=(f,), xtol=1e-12, ftol=1e-12)
        ours = np.sum((refined.positions[f] - noisy[f]) ** 2)
        start = np.sum((closed.positions[f] - noisy[f]) ** 2)
        assert ours <= 2 * best.cost * (1 + 1e-6) + 1e-12  # cost is half the sum of squares
        assert start > 2 * best.cost * 1.01  # the closed form alone is not the optimum


def test_the_thorax_markers_keep_the_arms_where_the_head_drops_out():
    """A neck turned well away from the back: the thorax's forward stands in for the head."""
    frames = 200
    rng = np.random.default_rng(6)
    art = quat.identity((frames, 15))
    art[:, AT["back"]] = quat.from_axis_angle((0, 0, 1), np.linspace(0, 3, frames))
    art[:, AT["neck"]] = quat.from_axis_angle((1, 0.3, 0), np.linspace(-0.6, 0.6, frames))
    for side in ("left", "right"):
        art[:, AT[f"{side}_shoulder"]] = quat.from_axis_angle(rng.normal(size=3), 1.0)
        art[:, AT[f"{side}_elbow"]] = quat.from_axis_angle((1, 0, 0), 1.2)
    offsets = anthropometry.offsets()
    measured, turns = model.evaluate(art, offsets, np.zeros((frames, 3)))
    forward = quat.rotate(turns[:, AT["neck"]], (0, 1, 0))  # the thorax's forward
    gappy = measured.copy()
    gappy[80:140, AT["head"]] = np.nan
    arms = [AT[f"{s}_{j}"] for s in ("left", "right") for j in ("shoulder", "elbow", "wrist")]
    error, turn = {}, {}
    for name, given in (("thorax", forward), ("back", None)):
        animation = fit_centres(centres(gappy, given), 100.0).animation
        error[name] = np.linalg.norm(animation.positions - measured, axis=2)[80:140, arms].max()
        neck = animation.articulations[80:140, AT["neck"]]
        turn[name] = np.max(quat.to_axis_angle(quat.multiply(
            quat.conjugate(art[80:140, AT["neck"]]), neck))[1])
    assert error["thorax"] < 1e-6 and error["back"] < 1e-4  # metres: the arms are kept
    assert turn["thorax"] < 1e-6 < 0.1 < turn["back"]  # radians: the neck's own turn is known


def test_a_recording_without_a_trunk_is_refused_in_one_line():
    measured, _ = subject_motion(frames=30)
    trunkless = measured.copy()
    trunkless[:, [AT["back"], AT["left_hip"], AT["right_hip"]]] = np.nan
    with pytest.raises(ArmsAnimationError, match="BACK, LHJC, RHJC, NECK") as error:
        fit_centres(centres(trunkless), 100.0, name="walk.c3d")
    assert str(error.value).startswith("walk.c3d: ") and "NECK, HEAD" in str(error.value)
