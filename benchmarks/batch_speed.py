"""Batch throughput: 200 copies of the Plug-in Gait trial, ``--jobs 1`` against ``--jobs 2``.

Run: ``python benchmarks/batch_speed.py [COPIES]``. Both runs go through the
batch runner and its real worker (read, fit, write C3D and report JSON), in
this one run, so the ratio holds on a busy machine. Each figure is the best of
three interleaved runs with joblib's worker processes already started (as in
any batch longer than a few files); the first, cold run (start-up included) is
printed too, and so is the ratio of pure-Python CPU work of the same size
through the same runner: the most a run on a busy machine can show. Target: jobs 2
at least 1.5x the throughput of jobs 1 (this machine has 2 cores).
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

from timing import verdict

from arms_animation.cli import batch

REPEATS = 3
SAMPLE = Path(__file__).resolve().parents[1] / "tests" / "data" / \
    "PiG_Motion-FlatFoot-Full.c3d"


def one_run(files: list[Path], out: Path, jobs: int) -> float:
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir()
    worker = batch.fit_worker(out)
    start = time.perf_counter()
    rows = batch.run_batch(files, worker, jobs=jobs)
    seconds = time.perf_counter() - start
    failed = [row for row in rows if row["status"] != batch.FITTED]
    if failed:
        sys.exit(f"{len(failed)} file(s) failed, first: {failed[0]['error']}")
    return seconds


def burn(file: Path) -> dict:
    """Pure-Python work of about one fit's CPU time: what the machine's cores give in parallel."""
    total = 0
    for i in range(400_000):
        total += i * i
    return {"frames": total % 7}


def calibration(files: list[Path]) -> float:
    """Throughput ratio of ``burn`` at jobs 2 against jobs 1: the ceiling on this run's ratio."""
    batch.run_batch(files[:4], burn, jobs=2)  # workers started
    times = {jobs: min(timed(lambda j=jobs: batch.run_batch(files, burn, jobs=j))
                       for _ in range(REPEATS)) for jobs in (1, 2)}
    return times[1] / times[2]


def timed(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def main() -> None:
    copies = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    if not SAMPLE.exists():
        sys.exit(f"{SAMPLE} is absent: nothing to measure")
    with tempfile.TemporaryDirectory() as folder:
        data = Path(folder) / "data"
        data.mkdir()
        files = []
        for i in range(copies):
            files.append(data / f"trial{i:03d}.c3d")
            shutil.copy(SAMPLE, files[-1])
        out = Path(folder) / "out"
        cold = one_run(files, out, 2)  # joblib's worker processes start here
        runs = {1: [], 2: []}
        for _ in range(REPEATS):  # interleaved, so a burst of load hits both alike
            for jobs in (1, 2):
                runs[jobs].append(one_run(files, out, jobs))
        serial, parallel = min(runs[1]), min(runs[2])
        ceiling = calibration(files)
    ratio = serial / parallel
    print(f"{copies} copies of {SAMPLE.name}, {os.cpu_count()} cores")
    print(f"--jobs 1: {serial:.2f} s, {copies / serial:.1f} files/s")
    print(f"--jobs 2: {parallel:.2f} s, {copies / parallel:.1f} files/s "
          f"(cold start {cold:.2f} s, {serial / cold:.2f}x)")
    print(f"throughput jobs 2 / jobs 1: {ratio:.2f}x (target >= 1.5x: {verdict(ratio >= 1.5)})")
    print(f"the same for pure CPU work of the same size: {ceiling:.2f}x (what this machine's "
          f"cores gave in parallel during this run; load average {os.getloadavg()[0]:.1f})")


if __name__ == "__main__":
    main()
