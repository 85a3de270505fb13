"""A batch on a real Dask cluster: a scheduler and two workers, each its own process.

The cluster is started as a lab would start it (``dask scheduler``, ``dask
worker ADDRESS``) on 127.0.0.1; one worker is killed halfway through the batch.
"""

import csv
import json
import os
import re
import signal
import subprocess
import sys
import time

import pytest
from folders import SAMPLES

from arms_animation.cli import batch
from arms_animation.core.c3d import read_c3d, write_c3d

distributed = pytest.importorskip("dask.distributed")
FILES = 200
KILL_AFTER = FILES // 2  # files reported before one worker is killed


@pytest.fixture(scope="module")
def recordings(tmp_path_factory):
    """200 short recordings cut from the Plug-in Gait trial, and one file that is not a C3D."""
    folder = tmp_path_factory.mktemp("data")
    trial = read_c3d(SAMPLES / "PiG_Motion-FlatFoot-Full.c3d")
    keep = [i for i, kind in enumerate(trial.types)
            if kind == "marker" and len(trial.labels[i]) <= 16]
    for i in range(FILES):
        first = i % (trial.frames - 12)
        write_c3d(folder / f"walk{i:03d}.c3d", trial.points[first : first + 12, keep],
                  trial.rate, [trial.labels[k] for k in keep],
                  [trial.descriptions[k][:32] for k in keep])
    (folder / "notes.c3d").write_text("not a C3D file")
    return folder


def start(*args, **kw) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "dask", *args], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, **kw)


@pytest.fixture
def cluster(tmp_path):
    """The scheduler's address, and its two workers' processes; all stopped afterwards."""
    file = tmp_path / "scheduler.json"
    processes = [start("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                       "--scheduler-file", str(file))]
    try:
        deadline = time.monotonic() + 60
        while not (file.exists() and file.stat().st_size):
            assert time.monotonic() < deadline, "the scheduler did not start in 60 s"
            time.sleep(0.2)
        address = json.loads(file.read_text())["address"]
        workers = [start("worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                         "--host", "127.0.0.1", "--name", f"w{i}") for i in (1, 2)]
        processes += workers
        with distributed.Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        yield address, workers
    finally:
        for process in processes:
            if process.poll() is None:
                process.kill()
            process.wait(timeout=30)


def summary(folder):
    with open(folder / batch.SUMMARY, newline="") as stream:
        return list(csv.DictReader(stream))


def test_a_batch_on_a_cluster_that_loses_a_worker_gives_the_summary_of_jobs_1(
        recordings, cluster, tmp_path):
    address, workers = cluster
    command = [sys.executable, "-m", "arms_animation", "fit", str(recordings), "--output-dir"]
    alone = subprocess.run([*command, str(tmp_path / "alone"), "--jobs", "1"],
                           capture_output=True, text=True, timeout=300)
    assert alone.returncode == 1, alone.stderr  # the one file that is not a C3D
    run = subprocess.Popen([*command, str(tmp_path / "cluster"), "--scheduler", address],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    reported = []
    for line in run.stdout:
        reported.append(line)
        if len(reported) == KILL_AFTER:
            os.kill(workers[0].pid, signal.SIGKILL)  # halfway: a worker lost
    errors = run.stderr.read()
    assert run.wait(timeout=300) == 1, errors
    assert workers[0].poll() is not None
    assert summary(tmp_path / "cluster") == summary(tmp_path / "alone")
    rows = summary(tmp_path / "cluster")
    assert len(rows) == FILES + 1
    assert [row["file"] for row in rows if row["status"] == "failed"] == [
        str(recordings / "notes.c3d")]
    progress = [line for line in reported if line.startswith("[")]
    assert len(progress) == FILES + 1  # each file reported once, none twice
    names = {re.search(r"\] (?:fitted|failed) (\S+?):", line).group(1) for line in progress}
    assert len(names) == FILES + 1
    written = sorted(p.name for p in (tmp_path / "cluster").iterdir())
    expected = sorted([f"walk{i:03d}.{ext}" for i in range(FILES) for ext in ("c3d", "json")]
                      + [batch.SUMMARY])
    assert written == expected  # one of each, no half-written or temporary file left
    for i in (0, 99, 199):
        name = f"walk{i:03d}.c3d"
        assert (tmp_path / "cluster" / name).read_bytes() == (tmp_path / "alone" /
                                                              name).read_bytes()
    assert "1 of 201 recordings could not be fitted" in errors


def test_an_address_nobody_listens_on_is_one_line_and_exit_2(tmp_path):
    import socket

    with socket.socket() as free:
        free.bind(("127.0.0.1", 0))
        port = free.getsockname()[1]
    start_time = time.monotonic()
    run = subprocess.run([sys.executable, "-m", "arms_animation", "fit",
                          str(SAMPLES / "Gait.c3d"), "--output-dir", str(tmp_path / "out"),
                          "--scheduler", f"tcp://127.0.0.1:{port}"],
                         capture_output=True, text=True, timeout=60)
    seconds = time.monotonic() - start_time
    assert run.returncode == 2
    assert run.stdout == "" and len(run.stderr.strip().splitlines()) == 1
    assert "cannot reach the Dask scheduler" in run.stderr
    assert seconds < 10
    assert not (tmp_path / "out").exists()  # nothing made


def test_an_address_that_is_no_scheduler_is_one_line_and_nothing_made(tmp_path, capsys):
    import socket

    import dask

    from arms_animation.cli import main

    with socket.socket() as silent:  # accepts the connection, never answers Dask's handshake
        silent.bind(("127.0.0.1", 0))
        silent.listen()
        port = silent.getsockname()[1]
        with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
            status = main(["fit", str(SAMPLES / "Gait.c3d"), "--output-dir",
                           str(tmp_path / "out"), "--scheduler", f"tcp://127.0.0.1:{port}"])
    assert status == 2
    errors = capsys.readouterr().err.splitlines()
    assert len(errors) == 1 and "cannot reach the Dask scheduler" in errors[0]
    assert not (tmp_path / "out").exists()
