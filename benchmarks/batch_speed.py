"""Batch speed-up: copies of the Plug-in Gait trial, ``--jobs 2`` against ``--jobs 1``.

Run: ``python benchmarks/batch_speed.py [COPIES ...]`` (default 20 50 200). Both
go through the batch runner and its real worker (read, fit, write C3D and
report JSON), each run whole: the workers' start is inside the figure, as a
user meets it. Runs interleave (jobs 1, jobs 2, ...) so a burst of load hits
both alike; the figure is the median of the per-pair ratios, with their range.
Also printed: the same ratio for pure-Python CPU work of one fit's size, the
most this run's cores could give, and the CPU seconds of jobs 2 (parent and
workers) over jobs 1's: what the processes cost beyond the work itself.
Target: jobs 2 at least 1.6x jobs 1 from 50 files (this machine has 2 cores).
"""

from __future__ import annotations

import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

from timing import verdict

from arms_animation.cli import batch

PAIRS = 3
TARGET, FROM = 1.6, 50
SAMPLE = Path(__file__).resolve().parents[1] / "tests" / "data" / \
    "PiG_Motion-FlatFoot-Full.c3d"


def one_run(files: list[Path], out: Path, jobs: int, work=None) -> tuple[float, float]:
    """Wall seconds, and CPU seconds of this process and its workers."""
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir()
    before = cpu()
    start = time.perf_counter()
    rows = batch.run_batch(files, work or batch.fit_worker(out), jobs=jobs)
    seconds = time.perf_counter() - start
    failed = [row for row in rows if row["status"] != batch.FITTED]
    if failed:
        sys.exit(f"{len(failed)} file(s) failed, first: {failed[0]['error']}")
    return seconds, cpu() - before


def cpu() -> float:
    """CPU seconds so far of this process and of its ended children (the workers)."""
    times = os.times()
    return times.user + times.system + times.children_user + times.children_system


def burn(file: Path) -> dict:
    """Pure-Python work of about one fit's CPU time: what the machine's cores give in parallel."""
    total = 0
    for i in range(400_000):
        total += i * i
    return {"frames": total % 7}


def ratios(files: list[Path], out: Path, work=None) -> tuple[list[float], ...]:
    """Per interleaved pair: seconds at jobs 1, the ratio jobs 1 / jobs 2, and the CPU ratio
    jobs 2 / jobs 1 (above 1: what the processes cost beyond the work)."""
    serial, ratio, work_ratio = [], [], []
    for _ in range(PAIRS):
        one, one_cpu = one_run(files, out, 1, work)
        two, two_cpu = one_run(files, out, 2, work)
        serial.append(one)
        ratio.append(one / two)
        work_ratio.append(two_cpu / one_cpu)
    return serial, ratio, work_ratio


def spread(values: list[float]) -> str:
    return f"{statistics.median(values):.2f}x ({min(values):.2f}-{max(values):.2f})"


def main() -> None:
    sizes = [int(a) for a in sys.argv[1:]] or [20, 50, 200]
    if not SAMPLE.exists():
        sys.exit(f"{SAMPLE} is absent: nothing to measure")
    print(f"copies of {SAMPLE.name}, {os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.1f}; median of {PAIRS} interleaved pairs (range)")
    with tempfile.TemporaryDirectory() as folder:
        data = Path(folder) / "data"
        data.mkdir()
        files = []
        for i in range(max(sizes)):
            files.append(data / f"trial{i:03d}.c3d")
            shutil.copy(SAMPLE, files[-1])
        out = Path(folder) / "out"
        for size in sizes:
            serial, ratio, work_ratio = ratios(files[:size], out)
            ceiling = ratios(files[:size], out, burn)[1]
            met = statistics.median(ratio) >= TARGET if size >= FROM else True
            target = f"target >= {TARGET}x: {verdict(met)}" if size >= FROM else "no target"
            print(f"{size:4d} files: --jobs 1 {statistics.median(serial):.2f} s; --jobs 2 "
                  f"speed-up {spread(ratio)}  {target}; pure CPU work {spread(ceiling)}; "
                  f"CPU time jobs 2 / jobs 1 {spread(work_ratio)}; load "
                  f"{os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
