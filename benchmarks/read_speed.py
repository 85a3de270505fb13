"""Reading speed: ``info`` wall time, ``read_c3d`` time, memory and throughput. No asserts.

Run: ``python benchmarks/read_speed.py``. Baselines are measured in the same
run (``python -c "import numpy"``, interleaved with ``info``), so the ratios
hold on a busy machine; each timing is the best of a few repeats.
"""

from __future__ import annotations

import os
import resource
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from timing import best, verdict

from arms_animation.core.c3d import read_c3d, write_c3d
from arms_animation.core.c3d.format import inspect_c3d

SAMPLES = Path(__file__).resolve().parents[1] / "tests" / "data"
# Peak resident memory of a fresh process: VmHWM (ru_maxrss survives exec on Linux).
HWM = ("import re\nprint(int(re.search(r'VmHWM:\\s+(\\d+)', "
       "open('/proc/self/status').read()).group(1)) * 1024)\n")
PEAK = "import sys\nfrom arms_animation.core.c3d import read_c3d\nr = read_c3d(sys.argv[1])\n" + HWM
BARE = "import numpy\n" + HWM


# As installed (pip compiles the package): this environment may say PYTHONDONTWRITEBYTECODE,
# which would recompile our modules on every run while numpy's come precompiled.
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def run(cmd: list[str]) -> tuple[float, float]:
    """Wall and CPU (user + system) seconds of one child process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True,
                   env=ENV)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def info_against_numpy(path: Path, rounds: int = 9) -> None:
    numpy_cmd = [sys.executable, "-c", "import numpy"]
    info_cmd = [sys.executable, "-m", "arms_animation", "info", str(path)]
    run(info_cmd)  # warm the page cache and write the bytecode
    bare, info = [], []
    for _ in range(rounds):  # interleaved: both see the same machine
        bare.append(run(numpy_cmd))
        info.append(run(info_cmd))
    wall = min(w for w, _ in info) / min(w for w, _ in bare)
    cpu = min(c for _, c in info) / min(c for _, c in bare)
    print(f"info {path.name}: {min(w for w, _ in info) * 1000:.0f} ms vs import numpy "
          f"{min(w for w, _ in bare) * 1000:.0f} ms wall = {wall:.2f}x (target <= 1.3x: "
          f"{verdict(wall <= 1.3)}); CPU time {cpu:.2f}x")


def peak_above_interpreter(path: Path) -> None:
    def hwm(*cmd: str) -> int:
        return min(int(subprocess.run([sys.executable, "-c", *cmd], capture_output=True,
                                      text=True, check=True, env=ENV).stdout) for _ in range(3))

    bare, peak = hwm(BARE), hwm(PEAK, str(path))
    size = path.stat().st_size
    ratio = (peak - bare) / size
    print(f"peak memory reading {path.name} ({size / 1e6:.0f} MB): {peak / 1e6:.0f} MB, "
          f"interpreter + numpy {bare / 1e6:.0f} MB: {(peak - bare) / 1e6:.0f} MB above "
          f"= {ratio:.2f}x the file (target <= 3x: {verdict(ratio <= 3)})")


def longer(src: Path, dst: Path, times: int) -> int:
    """``src`` (one of ours) with its frames repeated ``times`` times: a long file, cheaply."""
    s = inspect_c3d(src)
    frames = s.frame_count * times
    raw = bytearray(src.read_bytes()[: s.data_start])
    for name, group, fmt, value in (("ACTUAL_END_FIELD", "TRIAL", "<2H",
                                     (frames & 0xFFFF, frames >> 16)),
                                    ("LONG_FRAMES", "POINT", "<f", (float(frames),))):
        par = s.get(group, name)
        struct.pack_into(fmt, raw, par.offset + 2 + len(name) + 4 + len(par.dims), *value)
    struct.pack_into("<2H", raw, 6, 1, 65535)
    data = src.read_bytes()[s.data_start : s.data_start + s.frame_count * s.frame_bytes]
    with open(dst, "wb") as fh:
        fh.write(raw)
        for _ in range(times):
            fh.write(data)
    return frames


def throughput(path: Path, frames: int, repeats: int = 3) -> float:
    s = inspect_c3d(path)
    seconds = best(lambda: read_c3d(path), repeats)
    rec = read_c3d(path)
    whole = "whole" if rec.frames == frames else f"ONLY {rec.frames}"
    mb = s.frame_count * s.frame_bytes / 1e6
    print(f"read_c3d {frames:,} frames ({mb:.0f} MB of float data, read {whole}): "
          f"{seconds:.3f} s = {mb / seconds:.0f} MB/s (target >= 200 MB/s: "
          f"{verdict(mb / seconds >= 200)})")
    return seconds


def main() -> None:
    print(f"Python {sys.version.split()[0]}, numpy {np.__version__}, {os.cpu_count()} CPUs")
    with tempfile.TemporaryDirectory() as tmp:
        ours = Path(tmp) / "f100k.c3d"
        pos = np.random.default_rng(0).uniform(-1.0, 1.0, (100_000, 15, 3))
        pos[::7, 3] = np.nan
        write_c3d(ours, pos, 100)
        gait = SAMPLES / "Gait.c3d"
        info_against_numpy(gait if gait.is_file() else ours)
        seconds = throughput(ours, 100_000, repeats=5)
        print(f"read_c3d 100,000-frame file we wrote: {seconds:.3f} s in-process "
              f"(target <= 0.15 s: {verdict(seconds <= 0.15)})")
        peak_above_interpreter(ours)
        million = Path(tmp) / "f1m.c3d"
        frames = longer(ours, million, 10)
        throughput(million, frames)
        peak_above_interpreter(million)


if __name__ == "__main__":
    main()
