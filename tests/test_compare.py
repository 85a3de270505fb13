"""``compare``: two C3D files as joint-angle and joint-position differences."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from folders import SAMPLES

REPO = Path(__file__).resolve().parents[1]
PIG = SAMPLES / "PiG_Motion-FlatFoot-Full.c3d"


def run(*args):
    return subprocess.run([sys.executable, "-m", "arms_animation", *map(str, args)],
                          capture_output=True, text=True, timeout=300)


def test_a_file_compared_with_itself_gives_zero(tmp_path):
    out = tmp_path / "same.json"
    result = run("compare", PIG, PIG, "--json", out, "--cycles")
    assert result.returncode == 0, result.stderr
    figures = json.loads(out.read_text())
    assert set(figures["angles"]) >= {"LElbowAngles", "RKneeAngles", "LPelvisAngles"}
    assert all(v["rms_deg"] == [0, 0, 0] for v in figures["angles"].values())
    assert all(v["rmse_mm"] == 0 for v in figures["positions"].values())
    assert len(figures["cycles"]["Left"]) == 2 and len(figures["cycles"]["Right"]) == 3
    assert "LElbowAngles" in result.stdout


def test_a_recording_and_its_fit_compare_cycle_by_cycle(tmp_path):
    """The fitted file keeps the recording's EVENT foot strikes, so --cycles works on it."""
    fitted = tmp_path / "fitted.c3d"
    assert run("fit", PIG, "--output", fitted).returncode == 0
    out = tmp_path / "cycles.json"
    result = run("compare", PIG, fitted, "--json", out, "--cycles")
    assert result.returncode == 0, result.stderr
    figures = json.loads(out.read_text())
    assert len(figures["cycles"]["Left"]) == 2 and len(figures["cycles"]["Right"]) == 3
    assert max(figures["angles"]["LElbowAngles"]["rms_deg"]) < 2.0
    # one trial: its positions compare as they stand, within the fit's millimetres
    assert figures["positions_as"].startswith("as they stand: the roots run together")
    assert "compared as they stand" in result.stdout
    assert max(v["rmse_mm"] for v in figures["positions"].values()) < 15


def test_two_trials_compare_positions_after_aligning_the_root_not_where_they_were(tmp_path):
    """A walk against a standing trial of the same subject, metres apart in one lab."""
    from arms_animation.core import compare
    from arms_animation.core.skeleton import INDEX

    static = SAMPLES / "PiG_Calibration-FlatFoot-Full.c3d"
    a, b = compare.trial(str(PIG)), compare.trial(str(static))
    apart = np.nanmedian(np.linalg.norm(compare.resample(a.positions[:, INDEX["back"]])
                                        - compare.resample(b.positions[:, INDEX["back"]]),
                                        axis=-1))
    assert apart > 0.5  # where they were: most of a metre apart in the median
    out = tmp_path / "two.json"
    result = run("compare", PIG, static, "--json", out)
    assert result.returncode == 0, result.stderr
    figures = json.loads(out.read_text())
    assert figures["positions_as"].startswith("after aligning the root")
    assert "compared after aligning the root" in result.stdout
    rmse = {label: v["rmse_mm"] for label, v in figures["positions"].items()}
    assert rmse["BACK"] == 0 and max(rmse.values()) < 400  # posture: walking against standing
    assert rmse["LHJC"] < 30 and rmse["RHJC"] < 30  # the pelvis itself barely differs


def test_a_shifted_copy_differs_by_the_shift(tmp_path):
    from arms_animation.core import compare

    a = compare.trial(str(PIG))
    shifted = {k: v + [1.0, 2.0, 0.0] for k, v in a.angles.items()}
    b = compare.Trial(a.path, a.rate, a.first_frame, shifted, a.angles_from, None, None,
                      a.strikes)
    figures = compare.compare(a, b, frames_as_is=True)
    assert np.allclose(figures["angles"]["LShoulderAngles"]["rms_deg"], [1, 2, 0])
    assert np.allclose(figures["angles"]["LElbowAngles"]["rms_deg"], [1, 2, 0])  # no 0 forced
    assert "positions" not in figures  # no joint centres on one side


def test_an_output_one_file_does_not_hold_is_shown_as_such_never_as_zero():
    from arms_animation.core import compare

    a = compare.trial(str(PIG))
    fewer = {k: v for k, v in a.angles.items() if k != "RKneeAngles"}
    b = compare.Trial(a.path, a.rate, a.first_frame, fewer, a.angles_from, None, None, a.strikes)
    figures = compare.compare(a, b, frames_as_is=True)
    assert figures["angles"]["RKneeAngles"]["rms_deg"] == [None, None, None]
    assert figures["angles"]["LKneeAngles"]["rms_deg"] == [0, 0, 0]
    (row,) = [line for line in compare.table(figures).splitlines() if "RKneeAngles" in line]
    assert row.split()[1:] == ["-", "-", "-"] and "0.00" not in row


def test_plots_one_png_per_joint(tmp_path):
    pytest.importorskip("matplotlib")
    result = run("compare", PIG, PIG, "--plot", tmp_path / "plots")
    assert result.returncode == 0, result.stderr
    pngs = sorted(p.name for p in (tmp_path / "plots").iterdir())
    assert len(pngs) == 26 and "LElbowAngles.png" in pngs  # Plug-in Gait's 26 outputs
    assert (tmp_path / "plots" / "LElbowAngles.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("content", [b"", b"fps = 25\nframes = 3\n", bytes(600)])
def test_a_non_c3d_input_is_one_line_and_writes_nothing(tmp_path, content):
    bad = tmp_path / "bad.c3d"
    bad.write_bytes(content)
    out = tmp_path / "out.json"
    result = run("compare", bad, bad, "--json", out)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "bad.c3d" in lines[0]
    assert not out.exists()


def test_a_bad_json_path_is_refused_before_any_work(tmp_path):
    result = run("compare", tmp_path / "absent.c3d", tmp_path / "absent.c3d", "--json",
                 tmp_path / "x.txt")
    assert result.returncode == 2 and "--json" in result.stderr and ".json" in result.stderr


def test_our_file_against_itself_through_the_fit_gives_zero(tmp_path):
    out = tmp_path / "b.c3d"
    assert run("generate", "bending", "-o", out).returncode == 0
    result = run("compare", out, out, "--json", tmp_path / "b.json")
    assert result.returncode == 0, result.stderr
    figures = json.loads((tmp_path / "b.json").read_text())
    assert all(v["rms_deg"] == [0, 0, 0] for v in figures["angles"].values())


def test_fitting_on_the_way_reads_the_same_angles_as_the_files_own(tmp_path):
    """bending vs lifting: once from files with angle points, once fitted from the centres."""
    files = {}
    for motion in ("bending", "lifting"):
        for extra in ((), ("--angles",)):
            out = tmp_path / f"{motion}{'_angles' if extra else ''}.c3d"
            assert run("generate", motion, "-o", out, *extra).returncode == 0
            files[motion, bool(extra)] = out
    figures = {}
    for own in (True, False):
        out = tmp_path / f"{own}.json"
        result = run("compare", files["bending", own], files["lifting", own], "--json", out)
        assert result.returncode == 0, result.stderr
        figures[own] = json.loads(out.read_text())
    assert figures[True]["angles_from"] == ["the file's own angle points"] * 2
    assert figures[False]["angles_from"][0].startswith("fitted")
    for label in ("LElbowAngles", "RElbowAngles", "LShoulderAngles", "RShoulderAngles"):
        own, fitted = (np.array(figures[k]["angles"][label]["rms_deg"]) for k in (True, False))
        # a straight arm (lifting) shows no twist to joint centres: shoulder z is the fit's guess
        assert own[0] > 10 and np.allclose(own[:2], fitted[:2], atol=0.5), label
    assert figures[True]["positions"]["LWJC"]["rmse_mm"] > 100  # both in the model's space


def test_cycles_of_a_file_without_events_say_so_and_where_events_come_from(tmp_path):
    ours = tmp_path / "bending.c3d"
    assert run("generate", "bending", "-o", ours, "--angles").returncode == 0
    result = run("compare", ours, ours, "--cycles")
    assert result.returncode == 2 and result.stdout == ""
    (line,) = result.stderr.splitlines()
    assert line.startswith(f"error: {ours}: has no EVENT group, so no foot strikes")
    assert "Vicon Nexus or Mokka" in line and "gait-event detector" in line
    assert line.endswith("(option --cycles)")
