"""``fit --angles``: Plug-in Gait's 26 outputs in the fitted file, as Nexus wrote them."""

import json

import ezc3d
import numpy as np
import pytest
from folders import SAMPLES
from test_pig_measurements import vsk_text

from arms_animation.cli import main
from arms_animation.core.c3d import read_c3d

MOTION = SAMPLES / "PiG_Motion-FlatFoot-Full.c3d"
STATIC = SAMPLES / "PiG_Calibration-FlatFoot-Full.c3d"
OFFSETS = ("LStaticPlantFlex", "LStaticRotOff", "RStaticPlantFlex", "RStaticRotOff", "HeadOffset")


def status(args) -> int:
    """The exit status, whether the command returns it or argparse exits with it."""
    try:
        return main([str(a) for a in args])
    except SystemExit as exit_:
        return exit_.code


def angles_in(path):
    """label -> (frames, 3) degrees and label -> DESCRIPTION, as ezc3d reads the file."""
    c = ezc3d.c3d(str(path))
    point = c["parameters"]["POINT"]
    labels = point["LABELS"]["value"]
    descriptions = point["DESCRIPTIONS"]["value"]
    data = c["data"]["points"][:3].transpose(2, 1, 0)
    residual = c["data"]["meta_points"]["residuals"][0].T
    values = {}
    for name in point["ANGLES"]["value"]:
        k = labels.index(name)
        values[name] = np.where((residual[:, k] >= 0)[:, None], data[:, k], np.nan)
    return values, {name: descriptions[labels.index(name)] for name in values}, c


def worst_against(original, values) -> float:
    source = read_c3d(original)
    worst = 0.0
    for label, ours in values.items():
        theirs = source.point(label)
        both = np.isfinite(theirs).all(-1) & np.isfinite(ours).all(-1)
        worst = max(worst, float(np.sqrt(np.mean((ours[both] - theirs[both]) ** 2, 0)).max()))
    return worst


def test_fit_angles_writes_all_26_plug_in_gait_outputs(tmp_path, capsys):
    out = tmp_path / "m.c3d"
    assert main(["fit", str(MOTION), "-o", str(out), "--angles"]) == 0
    values, descriptions, _ = angles_in(out)
    assert len(values) == 26 and set(descriptions.values()) == {"Plug-in Gait, from markers"}
    assert worst_against(MOTION, values) < 0.001
    assert "26 Plug-in Gait outputs from markers" in capsys.readouterr().out


def test_with_its_static_trial_the_same(tmp_path, capsys):
    out, report = tmp_path / "m.c3d", tmp_path / "m.json"
    assert main(["fit", str(MOTION), "-o", str(out), "--angles", "--static", str(STATIC),
                 "--foot-flat", "--report", str(report)]) == 0
    values, _, _ = angles_in(out)
    assert len(values) == 26 and worst_against(MOTION, values) < 0.001
    used = json.loads(report.read_text())["plugin_gait"]["measurements"]
    assert used["LStaticPlantFlex"]["source"] == f"static trial {STATIC}"
    assert used["LLegLength"] == {"value": 800.0, "unit": "mm", "source": "PROCESSING"}


def test_a_calibration_prints_and_stores_the_offsets_nexus_stored(tmp_path, capsys):
    out, report = tmp_path / "s.c3d", tmp_path / "s.json"
    assert main(["fit", str(STATIC), "-o", str(out), "--calibration", "--foot-flat", "--angles",
                 "--report", str(report)]) == 0
    values, _, c = angles_in(out)
    assert len(values) == 26 and worst_against(STATIC, values) < 0.001
    motion = read_c3d(MOTION)
    printed = capsys.readouterr().out
    stored = c["parameters"]["PROCESSING"]
    reported = json.loads(report.read_text())["plugin_gait"]["static_offsets"]
    for name in OFFSETS:
        expected = float(motion.parameter("PROCESSING", name)[0])
        assert float(stored[name]["value"][0]) == pytest.approx(expected, abs=1e-5), name
        assert reported[name] == pytest.approx(expected, abs=1e-5)
        assert f"{name} {expected:.6f}" in printed


def test_a_subject_file_is_a_source_and_the_report_says_so(tmp_path):
    vsk, out, report = tmp_path / "s.vsk", tmp_path / "m.c3d", tmp_path / "m.json"
    vsk.write_text(vsk_text(read_c3d(MOTION)))
    assert main(["fit", str(MOTION), "-o", str(out), "--angles", "--subject", str(vsk),
                 "--measurements", "RKneeWidth=105", "--report", str(report)]) == 0
    used = json.loads(report.read_text())["plugin_gait"]["measurements"]
    assert used["LKneeWidth"]["source"] == f"subject file {vsk}"
    assert used["RKneeWidth"]["source"] == "explicit values"
    assert worst_against(MOTION, angles_in(out)[0]) < 0.001


def test_markers_that_allow_no_output_leave_all_26_to_the_tree_with_one_warning(tmp_path,
                                                                                capsys):
    out = tmp_path / "g.c3d"
    assert main(["fit", str(SAMPLES / "Gait.c3d"), "-o", str(out), "--angles"]) == 0
    err = capsys.readouterr().err
    [from_tree] = [line for line in err.splitlines() if "from the fitted tree" in line]
    assert "LAnkleAngles" in from_tree and "LHeadAngles" in from_tree
    assert not [line for line in err.splitlines() if "left out:" in line and "angle" in line]
    values, descriptions, _ = angles_in(out)
    assert len(values) == 26 and set(descriptions.values()) == {"from the fitted tree"}
    assert np.isfinite(values["LKneeAngles"]).any()


@pytest.mark.parametrize("recording, extra, words", [
    (MOTION, ["--foot-flat"], "foot-flat option applies where static offsets are computed"),
    (MOTION, ["--calibration"], "a calibration is fitted on a standing"),
    (STATIC, ["--calibration", "--static", str(STATIC)], "its own static trial"),
    (MOTION, ["--measurements", "LKneeWidth=0"], "LKneeWidth is 0 mm; a length must be more"),
    (MOTION, ["--measurements", "LKneeWidth"], "is not NAME=NUMBER"),
    (MOTION, ["--measurements", "KneeWidht=100"], "'KneeWidht' is not one of"),
])
def test_bad_plug_in_gait_input_is_one_line_exit_2_nothing_written(tmp_path, capsys, recording,
                                                                   extra, words):
    out = tmp_path / "f.c3d"
    assert status(["fit", recording, "-o", out, "--angles", *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and words in err and "\n" not in err
    assert not out.exists()


@pytest.mark.parametrize("text, words", [("not xml <", "not XML"),
                                         ("<KinematicModel/>", "no StaticParameter")])
def test_a_bad_subject_file_is_one_line_exit_2(tmp_path, capsys, text, words):
    vsk, out = tmp_path / "bad.vsk", tmp_path / "f.c3d"
    vsk.write_text(text)
    assert main(["fit", str(MOTION), "-o", str(out), "--angles", "--subject", str(vsk)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and words in err and "\n" not in err and str(vsk) in err
    assert not out.exists()


def test_a_standing_trial_fitted_as_a_walk_gets_a_hint(tmp_path, capsys):
    assert main(["fit", str(STATIC), "-o", str(tmp_path / "s.c3d"), "--angles"]) == 0
    assert "looks like a standing trial" in capsys.readouterr().err


def test_a_calibration_without_angles_writes_the_offsets_and_no_angle_points(tmp_path, capsys):
    out = tmp_path / "s.c3d"
    assert main(["fit", str(STATIC), "-o", str(out), "--calibration"]) == 0
    c = ezc3d.c3d(str(out))
    assert "ANGLES" not in c["parameters"]["POINT"]
    assert float(c["parameters"]["PROCESSING"]["HeadOffset"]["value"][0]) == pytest.approx(
        0.353677, abs=1e-5)
    assert "static offsets (rad, written to PROCESSING)" in capsys.readouterr().out


def test_a_mapping_files_subject_table_is_an_explicit_source(tmp_path):
    mapping, out, report = tmp_path / "lab.toml", tmp_path / "m.c3d", tmp_path / "m.json"
    mapping.write_text('up = "+Z"\n[subject]\nLeftKneeWidth = 105\n')
    assert main(["fit", str(MOTION), "-o", str(out), "--markers", str(mapping), "--angles",
                 "--report", str(report)]) == 0
    used = json.loads(report.read_text())["plugin_gait"]["measurements"]
    assert used["LKneeWidth"] == {"value": 105.0, "unit": "mm", "source": "explicit values"}
    assert worst_against(MOTION, angles_in(out)[0]) < 0.001
