"""Batches: many files in parallel, one row each, a bad file never stops the others."""

import csv
import functools

import pytest

from arms_animation.cli import batch, main
from arms_animation.core.errors import ArmsAnimationError


def count_bytes(file, out_dir):
    """A stand-in for the fit: refuses files that do not start like a C3D, writes a result."""
    data = file.read_bytes()
    if data[1:2] != b"\x50":
        raise ArmsAnimationError(f"{file}: not a C3D file (byte 2 is not 0x50)")
    (out_dir / file.with_suffix(".json").name).write_text(str(len(data)))
    return {"frames": len(data), "fitted_frames": len(data), "rmse_mm": 0.0,
            "markers": "bytes"}


@pytest.fixture
def folder(tmp_path):
    data = tmp_path / "data"
    data.mkdir()
    for name in ("a", "b", "d"):
        (data / f"{name}.c3d").write_bytes(b"\x02\x50" + bytes(10))
    (data / "c.c3d").write_bytes(b"not a c3d")
    (data / "notes.txt").write_text("ignored")
    return data


def worker(out_dir):
    return functools.partial(count_bytes, out_dir=out_dir)


def summary(out):
    with open(out / batch.SUMMARY, newline="") as stream:
        return list(csv.DictReader(stream))


@pytest.mark.parametrize("jobs", [1, 2])
def test_a_bad_file_is_reported_on_its_line_and_the_others_are_fitted(folder, tmp_path,
                                                                       capsys, jobs):
    out = tmp_path / "out"
    assert batch.run([str(folder)], out, worker, jobs=jobs) == 1
    rows = summary(out)
    assert [r["file"].rsplit("/", 1)[-1] for r in rows] == ["a.c3d", "b.c3d", "c.c3d", "d.c3d"]
    assert [r["status"] for r in rows] == ["fitted", "fitted", "failed", "fitted"]
    assert "not a C3D file" in rows[2]["error"] and rows[0]["error"] == ""
    assert sorted(p.name for p in out.glob("*.json")) == ["a.json", "b.json", "d.json"]
    printed, errors = capsys.readouterr()
    progress = [line for line in printed.splitlines() if line.startswith("[")]
    assert len(progress) == 4 and any("failed c.c3d: " in line for line in progress)
    assert "1 of 4 recordings could not be fitted" in errors


def test_every_file_fitted_exits_zero_and_globs_pick_files(folder, tmp_path):
    out = tmp_path / "out"
    assert batch.run([str(folder / "[ab].c3d"), str(folder / "d.c3d")], out, worker) == 0
    assert [r["status"] for r in summary(out)] == ["fitted"] * 3


def test_an_unexpected_exception_in_a_worker_is_a_failed_row(tmp_path):
    def broken(file):
        raise ZeroDivisionError("division by zero")

    rows = batch.run_batch([tmp_path / "x.c3d"], broken)
    assert rows[0]["status"] == "failed"
    assert rows[0]["error"] == "ZeroDivisionError: division by zero"


def test_the_dask_path_gives_the_same_rows(folder, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    out = tmp_path / "out"
    out.mkdir()
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster:
        rows = batch.run_batch(batch.recordings([str(folder)]), worker(out),
                               scheduler=cluster.scheduler_address)
    assert [r["status"] for r in rows] == ["fitted", "fitted", "failed", "fitted"]
    assert sorted(p.name for p in out.glob("*.json")) == ["a.json", "b.json", "d.json"]


def test_an_unreachable_scheduler_is_one_line(tmp_path):
    dask = pytest.importorskip("dask")
    quick = dask.config.set({"distributed.comm.timeouts.connect": "1s"})
    with quick, pytest.raises(ArmsAnimationError, match="cannot reach the Dask scheduler"):
        batch.run_batch([tmp_path / "x.c3d"], len, scheduler="tcp://127.0.0.1:9")


@pytest.mark.parametrize(("patterns", "words"), [
    (["nowhere/*.c3d"], "no C3D file matches it"),
])
def test_nothing_to_fit_is_refused(patterns, words, tmp_path):
    with pytest.raises(ArmsAnimationError, match=words):
        batch.run(patterns, tmp_path / "out", worker)
    assert not (tmp_path / "out").exists()


def test_two_recordings_with_one_name_are_refused_before_any_work(tmp_path):
    for sub in ("s1", "s2"):
        (tmp_path / sub).mkdir()
        (tmp_path / sub / "walk.c3d").write_bytes(b"\x02\x50")
    with pytest.raises(ArmsAnimationError, match="would both be written"):
        batch.run([str(tmp_path / "s*" / "walk.c3d")], tmp_path / "out", worker)
    assert not (tmp_path / "out").exists()  # not even the folder is made


def test_jobs_must_be_a_count(tmp_path):
    with pytest.raises(ArmsAnimationError) as error:
        batch.run_batch([tmp_path / "x.c3d"], len, jobs=0)
    assert error.value.option == "jobs"


def crash_on_c(file, out_dir):
    """A stand-in whose process dies on one file, as out of memory or a crash in C would."""
    import os

    if file.name == "c.c3d":
        os._exit(1)
    return count_bytes(file, out_dir)


def test_a_file_that_kills_its_process_fails_alone(folder, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    rows = batch.run_batch(batch.recordings([str(folder)]),
                           functools.partial(crash_on_c, out_dir=out), jobs=2)
    assert [r["status"] for r in rows] == ["fitted", "fitted", "failed", "fitted"]
    assert "the process fitting it died" in rows[2]["error"]


def test_links_to_one_recording_are_fitted_under_their_own_names(tmp_path):
    real = tmp_path / "walk.c3d"
    real.write_bytes(b"\x02\x50")
    study = tmp_path / "study"
    study.mkdir()
    for name in ("p1.c3d", "p2.c3d"):
        (study / name).symlink_to(real)
    files = batch.recordings([str(study)])
    assert [file.name for file in files] == ["p1.c3d", "p2.c3d"]
    assert [t.name for t in batch.outputs(files, tmp_path / "out").values()] == ["p1.c3d",
                                                                              "p2.c3d"]


def die_while_writing_c(file, out_dir):
    """A stand-in whose process dies on one file halfway through an atomic write."""
    import os

    if file.name == "c.c3d":
        (out_dir / ".arms_x1y2z3.tmp.c3d").write_bytes(b"half a file")
        os._exit(1)
    return count_bytes(file, out_dir)


def test_a_process_killed_while_writing_leaves_no_half_written_file(folder, tmp_path):
    out = tmp_path / "out"
    status = batch.run([str(folder)], out,
                       lambda where: functools.partial(die_while_writing_c, out_dir=where),
                       jobs=2)
    assert status == 1
    assert sorted(p.name for p in out.iterdir()) == ["a.json", "b.json", "d.json",
                                                     batch.SUMMARY]


@pytest.mark.parametrize("extra", [
    ["--jobs", "0"],
    ["--jobs", "-3"],
    ["--scheduler", "tcp://127.0.0.1:9"],  # nobody listens there
    ["--markers", "no-such-set"],
    ["--markers", "missing.toml"],
    ["--static", "missing.c3d"],
    ["--hips", "functional", "--functional-trial", "missing.c3d"],
    ["--subject", "missing.vsk"],
    ["--lowpass", "-1"],
    ["--output", "one.c3d"],
])
def test_a_refused_batch_writes_nothing(folder, tmp_path, capsys, extra):
    out = tmp_path / "out"
    assert main(["fit", str(folder), "--output-dir", str(out), *extra]) == 2
    errors = capsys.readouterr().err.splitlines()
    assert len(errors) == 1 and errors[0].startswith("error: ")
    assert not out.exists()
    assert not (tmp_path / "one.c3d").exists()


def test_a_batch_stopped_before_its_first_file_leaves_no_folder(folder, tmp_path):
    def interrupted(file):
        raise KeyboardInterrupt

    out = tmp_path / "out"
    with pytest.raises(KeyboardInterrupt):
        batch.run([str(folder)], out, lambda where: interrupted)
    assert not out.exists()
    out.mkdir()  # a folder the user made is theirs: kept, even empty
    with pytest.raises(KeyboardInterrupt):
        batch.run([str(folder)], out, lambda where: interrupted)
    assert out.is_dir()
