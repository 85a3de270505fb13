"""``fit`` on other labs' recordings: the sets found, functional hips, the fit that says how
much it measured, ``--markers list``, and the one-line refusals."""

import json

import numpy as np
import pytest
from folders import SAMPLES, snapshot
from motive_recording import write_motive

from arms_animation.cli import main
from arms_animation.core.c3d import read_c3d
from arms_animation.core.skeleton import INDEX, LABELS


def _fit(capsys, tmp_path, recording, *extra):
    out, report = tmp_path / "fitted.c3d", tmp_path / "report.json"
    code = main(["fit", str(recording), "--output", str(out), "--report", str(report), *extra])
    printed = capsys.readouterr()
    assert code == 0, printed.err
    return read_c3d(out), json.loads(report.read_text()), printed


def test_plug_in_gait_forced_on_a_motion_analysis_file_says_it_fitted_little(tmp_path, capsys):
    _, report, printed = _fit(capsys, tmp_path, SAMPLES / "Gait.c3d", "--markers",
                              "plug-in-gait")
    first = printed.out.splitlines()[0]
    assert "3 of the 15 joints measured (not guessed)" in first
    assert "warning: only 3 of the 15 joints were measured (BACK LHJC RHJC)" in printed.err
    assert report["measured"]["measured"] == ["BACK", "LHJC", "RHJC"]
    assert report["summary"].startswith("3 of the 15 joints measured")
    # the small RMSE is not printed as if the fit were whole
    rmse_line = next(line for line in printed.out.splitlines() if line.startswith("RMSE"))
    assert "3 of the 15 joints" in rmse_line


def test_the_right_set_on_the_same_file_says_so_without_a_warning(tmp_path, capsys):
    _, report, printed = _fit(capsys, tmp_path, SAMPLES / "Gait.c3d")
    assert "14 of the 15 joints measured" in printed.out.splitlines()[0]
    assert "only" not in printed.err


def test_bts_fits_automatically_upright_with_every_joint_its_markers_allow(tmp_path, capsys):
    fitted, report, _ = _fit(capsys, tmp_path, SAMPLES / "BTS.c3d")
    assert report["markers"] == "bts" and fitted.y_screen == "+Y"
    assert report["measured"]["measured"] == ["BACK", "LHJC", "LKJC", "RHJC", "RKJC", "NECK",
                                              "LSJC", "RSJC"]
    centres = _centres(SAMPLES / "BTS.c3d")
    points = fitted.points
    trunk = np.isfinite(centres[:, [INDEX["back"], INDEX["left_hip"], INDEX["right_hip"]]]
                        ).all(axis=(1, 2))
    for label in report["measured"]["measured"]:
        i = LABELS.index(label)
        wanted = np.isfinite(centres[:, i]).all(axis=1) & trunk
        fitted_there = np.isfinite(points[wanted, i]).all(axis=1)
        assert fitted_there.mean() >= 0.9, label
    up = points[:, INDEX["neck"]] - points[:, INDEX["back"]]
    up = up[np.isfinite(up).all(axis=1)]
    assert np.all(up[:, 1] / np.linalg.norm(up, axis=1) > 0.8)  # the trunk along +Y
    assert report["rmse_mm"] < 10  # 4.5 mm (docs/marker-sets.md)


def _centres(path):
    from arms_animation.core.marker_sets import joint_centres

    return joint_centres(read_c3d(path)).positions


def test_a_motive_recording_fits_automatically_with_twelve_joints_or_more(tmp_path, capsys):
    path, truth, _ = write_motive(tmp_path)
    fitted, report, _ = _fit(capsys, tmp_path, path)
    assert report["markers"] == "motive"
    in_view = np.isfinite(read_c3d(path).points).all(axis=2).any(axis=1)
    fitted_share = np.isfinite(fitted.points[in_view]).all(axis=2).mean(axis=0)
    assert np.count_nonzero(fitted_share >= 0.9) >= 12
    assert report["rmse_mm"] < 25
    hips = [INDEX["left_hip"], INDEX["right_hip"]]
    error = np.linalg.norm(fitted.points[:, hips] - truth[:, hips], axis=2)
    assert np.nanmedian(error) < 0.01  # the functional hips, not a regression's guess


def test_functional_hips_on_the_functional_trial(tmp_path, capsys):
    _, report, _ = _fit(capsys, tmp_path, SAMPLES / "FunctionalLHip.c3d", "--hips",
                        "functional")
    rule = report["rules"]["LHJC"]
    assert rule.startswith("functional, SCoRE (Ehrig 2006) over the trial")
    assert float(rule.rsplit("residual ", 1)[1].split()[0]) < 10
    assert any(w.startswith("RHJC: the trial moves too little") for w in report["warnings"])
    assert report["options"]["hips"] == "functional"


def test_a_functional_trial_gives_the_hips_of_another_recording(tmp_path, capsys):
    trial = SAMPLES / "FunctionalLHip.c3d"
    _, report, _ = _fit(capsys, tmp_path, trial, "--hips", "functional",
                        "--functional-trial", str(trial))
    assert "over a functional trial" in report["rules"]["LHJC"]


def test_markers_list_needs_no_recording(capsys):
    assert main(["fit", "--markers", "list"]) == 0
    printed = capsys.readouterr().out
    for name in ("auto", "plug-in-gait", "midpoints", "bts", "motive"):
        assert any(line.startswith(name + " ") for line in printed.splitlines()), name
    assert "requires: BTS/Davis markers" in printed


def test_a_file_of_no_known_set_is_one_line_pointing_to_the_docs(tmp_path, capsys):
    out = tmp_path / "fitted.c3d"
    assert main(["fit", str(SAMPLES / "Eb015pi.c3d"), "--output", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "docs/marker-sets.md" in err and len(err) < 300
    assert not out.exists()


@pytest.mark.parametrize("text, words", [
    ('hips = "functional"\n[nodes]\nleft_hip = { rule = "harrington_hip", markers = '
     '["LASI", "RASI", "SACR"] }\n', 'hips = "functional" contradicts nodes.left_hip'),
    ('set = "pig-outputs"\nhips = "functional"\n', "contradicts hips"),
    ('set = "no-such-set"\n', "is not a known marker set"),
    ('hips = "sometimes"\n', "hips = 'sometimes' must be one of"),
])
def test_a_mapping_that_contradicts_itself_is_one_line_and_writes_nothing(
        tmp_path, capsys, text, words):
    mapping = tmp_path / "map.toml"
    mapping.write_text(text)
    before = snapshot(tmp_path)
    out = tmp_path / "fitted.c3d"
    code = main(["fit", str(SAMPLES / "FunctionalLHip.c3d"), "--markers", str(mapping),
                 "--output", str(out)])
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.startswith("error: ") and "\n" not in err and words in err
    assert snapshot(tmp_path) == before


def test_a_functional_trial_without_functional_hips_is_refused(tmp_path, capsys):
    out = tmp_path / "fitted.c3d"
    code = main(["fit", str(SAMPLES / "Gait.c3d"), "--functional-trial",
                 str(SAMPLES / "FunctionalLHip.c3d"), "--output", str(out)])
    assert code == 2 and "--hips" in capsys.readouterr().err
    assert not out.exists()
