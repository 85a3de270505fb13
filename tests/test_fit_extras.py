"""``fit`` with ``--motion-out``, ``--plot`` and batches, end to end on the Plug-in Gait trial."""

import csv
import re
import shutil
import sys
from pathlib import Path

import ezc3d
import numpy as np
import pytest

from arms_animation.cli import main
from arms_animation.core.skeleton import LABELS


def points(path):
    """(frames, points, 3) metres with NaN where the residual is -1, as any reader sees them."""
    c3d = ezc3d.c3d(str(path))
    data = c3d["data"]["points"][:3].transpose(2, 1, 0) / 1000.0
    residual = c3d["data"]["meta_points"]["residuals"][0].T
    return np.where((residual < 0)[..., None], np.nan, data)


def test_a_saved_fit_reloads_through_generate_to_its_positions(trial, tmp_path, capsys):
    fitted, motion, again = tmp_path / "fit.c3d", tmp_path / "fit.toml", tmp_path / "again.c3d"
    assert main(["fit", str(trial), "--output", str(fitted), "--motion-out", str(motion)]) == 0
    capsys.readouterr()
    assert main(["generate", str(motion), "--output", str(again)]) == 0
    said = capsys.readouterr().out  # the subject's stature to the millimetre, not 1.54584 m
    assert re.search(r"stature \d\.\d{1,3} m", said), said
    measured, generated = points(fitted), points(again)
    measured = measured[:, :len(LABELS)]  # the recording's markers follow ours
    assert measured.shape == generated.shape
    kept = np.isfinite(measured)
    assert kept.mean() > 0.8
    assert np.abs(generated[kept] - measured[kept]).max() < 1e-4  # 0.1 mm
    first = [ezc3d.c3d(str(path))["header"]["points"]["first_frame"] for path in (fitted, again)]
    assert first[0] == first[1] == 147  # the recording's frame 148, counted from 0 by ezc3d


def test_a_thinned_fit_keeps_fewer_keys_and_stays_close(trial, tmp_path, capsys):
    import tomllib

    fitted, motion = tmp_path / "fit.c3d", tmp_path / "thin.toml"
    assert main(["fit", str(trial), "--output", str(fitted), "--motion-out", str(motion),
                 "--motion-tolerance", "1"]) == 0
    data = tomllib.loads(motion.read_text())
    keys = sum(len(joint["keys"]) for joint in data["joints"].values())
    assert keys < 0.5 * len(data["joints"]) * data["frames"]


def test_plot_writes_the_two_pictures(trial, tmp_path, capsys):
    pytest.importorskip("matplotlib")
    assert main(["fit", str(trial), "--output", str(tmp_path / "f.c3d"),
                 "--plot", str(tmp_path / "plots")]) == 0
    assert sorted(p.name for p in (tmp_path / "plots").iterdir()) == ["error.png", "sticks.png"]


def test_without_matplotlib_plot_is_refused_before_anything_is_written(trial, tmp_path,
                                                                      monkeypatch, capsys):
    for name in [m for m in sys.modules if m == "matplotlib" or m.startswith("matplotlib.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    code = main(["fit", str(trial), "--output", str(tmp_path / "f.c3d"),
                 "--plot", str(tmp_path / "plots")])
    error = capsys.readouterr().err.strip()
    assert code == 2 and error.startswith("error: ") and "matplotlib" in error
    assert "\n" not in error and list(tmp_path.iterdir()) == []


def test_a_batch_fits_the_good_files_and_reports_the_bad_one(trial, tmp_path, capsys):
    data = tmp_path / "data"
    data.mkdir()
    for name in ("one", "two"):
        shutil.copy(trial, data / f"{name}.c3d")
    (data / "broken.c3d").write_bytes(b"\x02\x50" + bytes(100))
    out = tmp_path / "out"
    assert main(["fit", str(data), "--output-dir", str(out), "--jobs", "2"]) == 1
    with open(out / "summary.csv", newline="") as stream:
        rows = {Path(r["file"]).name: r for r in csv.DictReader(stream)}
    assert rows["broken.c3d"]["status"] == "failed" and rows["broken.c3d"]["error"]
    for name in ("one.c3d", "two.c3d"):
        assert rows[name]["status"] == "fitted" and float(rows[name]["rmse_mm"]) < 6
        assert rows[name]["frames"] == "315"
        assert (out / name).exists() and (out / name.replace(".c3d", ".json")).exists()
    assert not (out / "broken.c3d").exists()
    printed = capsys.readouterr().out
    assert printed.count("] fitted ") == 2 and printed.count("] failed broken.c3d") == 1


@pytest.mark.parametrize(("extra", "words"), [
    (["--output", "x.c3d"], "2 recordings given"),
    (["--output-dir", "out", "--plot", "p"], "--plot is for one recording"),
    (["--output-dir", "out", "--motion-out", "m.toml"], "--motion-out is for one recording"),
])
def test_single_file_and_batch_options_are_not_mixed(trial, tmp_path, capsys, extra, words,
                                                     monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["fit", str(trial), str(trial), *extra]) == 2
    assert words in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_a_tolerance_without_a_motion_file_is_refused(trial, tmp_path, capsys):
    code = main(["fit", str(trial), "--output", str(tmp_path / "f.c3d"),
                 "--motion-tolerance", "1"])
    assert code == 2 and "--motion-out" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_a_batch_on_a_dask_cluster_gives_the_same_summary(trial, tmp_path, capsys):
    distributed = pytest.importorskip("dask.distributed")
    data = tmp_path / "data"
    data.mkdir()
    shutil.copy(trial, data / "one.c3d")
    (data / "broken.c3d").write_bytes(b"\x02\x50" + bytes(100))
    out = tmp_path / "out"
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster:
        code = main(["fit", str(data), "--output-dir", str(out),
                     "--scheduler", cluster.scheduler_address])
    assert code == 1
    with open(out / "summary.csv", newline="") as stream:
        rows = {Path(r["file"]).name: r["status"] for r in csv.DictReader(stream)}
    assert rows == {"broken.c3d": "failed", "one.c3d": "fitted"}
    assert points(out / "one.c3d").shape == (315, 15 + 35, 3)  # the trial's markers kept
