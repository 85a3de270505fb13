"""``arms-animation fit``: the fitted file every reader opens alike, the table, the report."""

import json
import warnings

import c3d
import ezc3d
import numpy as np
import pytest
from folders import SAMPLES

from arms_animation.cli import main
from arms_animation.core.c3d import read_c3d
from arms_animation.core.skeleton import LABELS


def test_the_fitted_file_reads_alike_in_every_reader(trial, tmp_path, capsys):
    out, report = tmp_path / "fitted.c3d", tmp_path / "report.json"
    assert main(["fit", str(trial), "--output", str(out), "--report", str(report)]) == 0
    recording = read_c3d(trial)
    ours = read_c3d(out)
    assert ours.labels[:len(LABELS)] == LABELS and ours.rate == recording.rate
    assert ours.first_frame == recording.first_frame and ours.frames == recording.frames
    assert (ours.x_screen, ours.y_screen) == (recording.x_screen, recording.y_screen)
    e = ezc3d.c3d(str(out))
    by_ezc3d = e["data"]["points"][:3].transpose(2, 1, 0) / 1000.0
    with open(out, "rb") as handle, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reader = c3d.Reader(handle)
        first = reader.first_frame
        by_c3d = np.array([p for _, p, _ in reader.read_frames()])[:, :, :3] / 1000.0
    assert first == recording.first_frame
    joints = ours.points[:, :len(LABELS)]  # the recording's markers follow (test_fit_keeps)
    assert np.allclose(by_ezc3d[:, :len(LABELS)], joints, atol=1e-6)
    assert np.allclose(by_c3d[:, :len(LABELS)], joints, atol=1e-6)
    data = json.loads(report.read_text())
    for key in ("markers", "frames", "fitted_frames", "rmse_mm", "joints", "segments",
                "out_of_range", "warnings", "options"):
        assert key in data
    assert data["markers"] == "pig-outputs" and data["joints"]["LKJC"]["rmse_mm"] < 12
    assert data["segments"]["LHJC-LKJC"]["spread_mm"] > 0
    printed = capsys.readouterr().out
    assert "315 of 315 frames fitted" in printed and "LKJC" in printed
    assert f"RMSE {data['rmse_mm']:.2f} mm" in printed


def test_joints_left_out_have_residual_minus_one(tmp_path, capsys):
    path = SAMPLES / "Gait.c3d"
    out = tmp_path / "gait.c3d"
    assert main(["fit", str(path), "--output", str(out), "--refine", "--fill-gaps", "5",
                 "--lowpass", "6", "--angles", "--report", str(tmp_path / "r.json")]) == 0
    residuals = ezc3d.c3d(str(out))["data"]["meta_points"]["residuals"][0].T[:, :len(LABELS)]
    data = json.loads((tmp_path / "r.json").read_text())
    assert residuals.shape[0] == read_c3d(path).frames
    measured = (residuals >= 0).any(axis=0)  # Gait.c3d has no head markers: HEAD never is
    assert measured.tolist() == [label != "HEAD" for label in LABELS]
    left_out = (residuals[:, measured] < 0).any(axis=1).sum()
    assert left_out == data["frames"] - data["fitted_frames"] > 0
    assert data["options"] == {"markers": "auto", "static": None, "marker_diameter": None,
                               "refine": True, "fill_gaps": 5, "lowpass": 6.0, "clamp": False,
                               "angles": True, "subject": None, "measurements": None,
                               "calibration": False, "foot_flat": False, "hips": None,
                               "functional_trial": None}


@pytest.mark.parametrize("extra, words", [
    (["--lowpass", "70"], "cut-off"),
    (["--fill-gaps", "-2"], "gap fill"),
    (["--markers", "no-such-set"], "no-such-set"),
    (["--subject", "no-such-subject.vsk"], "no-such-subject.vsk"),  # named, so checked
    (["--static", "no-such-static.c3d"], "no-such-static.c3d"),
])
def test_bad_options_are_one_line_and_write_nothing(trial, tmp_path, capsys, extra, words):
    out = tmp_path / "fitted.c3d"
    assert main(["fit", str(trial), "--output", str(out), *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and words in err and "\n" not in err
    assert not out.exists()


def test_a_missing_output_is_refused(trial, capsys):
    assert main(["fit", str(trial)]) == 2
    assert "output" in capsys.readouterr().err


@pytest.mark.parametrize("pattern", [False, True])
def test_a_directory_without_output_dir_is_pointed_to_a_batch(tmp_path, capsys, pattern):
    folder = tmp_path / "sessions"
    folder.mkdir()
    (folder / "walk.c3d").write_bytes((SAMPLES / "PiG_Motion-FlatFoot-Full.c3d").read_bytes())
    given = str(folder / "*.c3d") if pattern else str(folder)
    assert main(["fit", given]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {given}: ") and "--output-dir" in err and "\n" not in err
    assert sorted(p.name for p in folder.iterdir()) == ["walk.c3d"]


def test_fit_help_names_every_marker_set_and_a_vertical_only_mapping_fits(tmp_path, trial,
                                                                         capsys):
    from arms_animation.cli import parser
    from arms_animation.core.marker_sets import MARKER_SETS

    fit_parser = parser()._subparsers._group_actions[0].choices["fit"]
    (markers,) = [a for a in fit_parser._actions if a.dest == "markers"]
    shown = fit_parser._get_formatter()._expand_help(markers)  # the help as printed, unwrapped
    assert all(name in shown for name in MARKER_SETS)
    mapping, out = tmp_path / "lab.toml", tmp_path / "fitted.c3d"
    mapping.write_text('up = "+Z"\n')
    assert main(["fit", str(trial), "--markers", str(mapping), "--output", str(out)]) == 0
    assert "marker set pig-outputs" in capsys.readouterr().out
    assert read_c3d(out).y_screen == "+Z"
