"""``info`` at any length: a 1,000,000-frame file against a plain read, and its start-up.

Run: ``python benchmarks/info_speed.py [FRAMES]`` (default 1,000,000; 0: the start-up
alone). Each figure is from fresh processes, interleaved so a burst of load hits both
alike; medians with their range. Targets: the summary in at most 1.5x the time of a
plain ``read_c3d`` of the same file and at most 2.5x the file's size in memory
(``tracemalloc``'s peak, above the interpreter); ``info`` of a small file
(Gait.c3d) within 1.3x ``python -c "import numpy"``.
"""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from timing import verdict

from arms_animation.core.c3d import write_c3d

SMALL = Path(__file__).resolve().parents[1] / "tests" / "data" / "Gait.c3d"
PAIRS = 3
STARTS = 11
CHILD = """
import sys, time, tracemalloc
from arms_animation.core.c3d import read_c3d
from arms_animation.core.info import read_summary
tracemalloc.start()
start = time.perf_counter()
read_c3d(sys.argv[1]) if sys.argv[2] == "read" else read_summary(sys.argv[1])
print(time.perf_counter() - start, tracemalloc.get_traced_memory()[1])
"""


def long_file(folder: Path, frames: int) -> Path:
    """15 points walking about for ``frames`` frames, with gaps: a float C3D we write."""
    rng = np.random.default_rng(0)
    steps = rng.normal(scale=0.001, size=(frames, 15, 3)).astype(np.float32)
    points = np.cumsum(steps, axis=0, dtype=np.float64)
    points[rng.random((frames, 15)) < 0.01] = np.nan
    path = folder / "long.c3d"
    write_c3d(path, points, 100.0)
    return path


def measured(path: Path, what: str) -> tuple[float, float]:
    done = subprocess.run([sys.executable, "-c", CHILD, str(path), what], check=True,
                          capture_output=True, text=True)
    seconds, peak = done.stdout.split()
    return float(seconds), float(peak)


# An installed package has its modules compiled (pip writes the .pyc files), as numpy has:
# the children may write theirs, whatever this shell says, so both start from bytecode.
CACHED = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def start_up(command: list[str]) -> tuple[float, float]:
    """Wall and CPU seconds of one child process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(command, check=True, capture_output=True, env=CACHED)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def spread(values: list[float], fmt: str = ".2f") -> str:
    return (f"{format(statistics.median(values), fmt)} "
            f"({format(min(values), fmt)}-{format(max(values), fmt)})")


def main() -> None:
    frames = int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000
    print(f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}; medians (range)")
    if frames:  # 0: the start-up alone
        with tempfile.TemporaryDirectory() as folder:
            path = long_file(Path(folder), frames)
            size = path.stat().st_size
            read, summary = [], []
            for _ in range(PAIRS):
                read.append(measured(path, "read"))
                summary.append(measured(path, "summary"))
        time_ratio = [s[0] / r[0] for r, s in zip(read, summary, strict=True)]
        memory = [s[1] / size for s in summary]
        print(f"{frames:,} frames ({size / 1e6:.0f} MB): read_c3d "
              f"{spread([r[0] for r in read])} s, "
              f"{spread([r[1] / size for r in read])}x the file; info's summary "
              f"{spread([s[0] for s in summary])} s")
        print(f"  summary / read time: {spread(time_ratio)}x [target <= 1.5x: "
              f"{verdict(statistics.median(time_ratio) <= 1.5)}]")
        print(f"  summary's peak memory: {spread(memory, '.3f')}x the file [target <= 2.5x: "
              f"{verdict(max(memory) <= 2.5)}]")
    info = [sys.executable, "-m", "arms_animation", "info", str(SMALL)]
    numpy = [sys.executable, "-c", "import numpy"]
    runs = {"info": [], "numpy": []}
    start_up(info), start_up(numpy)  # bytecode written, files in the page cache
    for _ in range(STARTS):
        runs["info"].append(start_up(info))
        runs["numpy"].append(start_up(numpy))
    for clock, k in (("wall", 0), ("CPU", 1)):
        ratio = [i[k] / n[k] for i, n in zip(runs["info"], runs["numpy"], strict=True)]
        print(f"info {SMALL.name} vs import numpy, {clock}: "
              f"{statistics.median([i[k] for i in runs['info']]) * 1e3:.0f} ms vs "
              f"{statistics.median([n[k] for n in runs['numpy']]) * 1e3:.0f} ms, ratio "
              f"{spread(ratio)}x [target <= 1.3x: {verdict(statistics.median(ratio) <= 1.3)}]")


if __name__ == "__main__":
    main()
