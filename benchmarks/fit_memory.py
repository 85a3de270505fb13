"""Fit memory and time per frame from 315 to 1,000,000 frames, closed form and refined.

Run: ``python benchmarks/fit_memory.py [--whole] [FRAMES ...]`` (default 315 31500
315000 1000000). The Plug-in Gait trial of ``tests/data`` is tiled in time to each
length and written as a C3D (its markers and model outputs, as markers; with
``--whole``, the trial's own frames repeated byte for byte: its analog channels and
force plates too, which the fitted file keeps, up to 65,000 frames); each
fit runs in a fresh process (``arms_animation fit FILE --output OUT.c3d``'s
work: read, fit, write), which reports the peak of the memory it allocated
(``tracemalloc``, numpy's arrays included: above the interpreter and the
imports) and its CPU time. Medians
of a few runs with their range. Targets: peak memory within 3x the file's size,
and CPU time per frame within 30 % of the 31,500-frame figure at every length.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from timing import verdict

TRIAL = Path(__file__).resolve().parents[1] / "tests" / "data" / \
    "PiG_Motion-FlatFoot-Full.c3d"
LENGTHS = (315, 31_500, 315_000, 1_000_000)
CHILD = """
import sys, time, tracemalloc
from arms_animation.core.fit import fit
from arms_animation.core.fit_options import FitOptions
from arms_animation.core.writers.c3d import write_animation
tracemalloc.start()
start = time.process_time()
result = fit(sys.argv[1], FitOptions(refine=sys.argv[2] == "1"))
write_animation(sys.argv[3], result.animation)
seconds = time.process_time() - start
print(seconds, tracemalloc.get_traced_memory()[1])
"""


def tiled(folder: Path, frames: int) -> Path:
    """The trial's points tiled in time to ``frames``, as a plain marker file."""
    from arms_animation.core.c3d import read_c3d, write_c3d

    trial = read_c3d(TRIAL)
    keep = [i for i, kind in enumerate(trial.types)
            if kind == "marker" and len(trial.labels[i]) <= 16]  # the writer's label limit
    copies = -(-frames // trial.frames)
    points = np.tile(trial.points[:, keep], (copies, 1, 1))[:frames]
    path = folder / f"tiled{frames}.c3d"
    write_c3d(path, points, trial.rate, [trial.labels[i] for i in keep],
              [trial.descriptions[i][:32] for i in keep])
    return path


def tiled_whole(folder: Path, frames: int) -> Path:
    """The trial's data section repeated to ``frames``, its frame counts patched: every
    point, analog channel and force plate of it (the header's last frame is 16-bit)."""
    import struct

    from arms_animation.core.c3d.format import inspect_c3d

    s = inspect_c3d(TRIAL)
    last = s.first_frame + frames - 1
    if last > 65535:
        sys.exit(f"--whole tiles up to {65535 - s.first_frame + 1:,} frames")
    raw = TRIAL.read_bytes()
    head = bytearray(raw[: s.data_start])
    struct.pack_into("<H", head, 8, last)
    for group, name, values in (("POINT", "FRAMES", (frames,)),
                                ("TRIAL", "ACTUAL_END_FIELD", (last & 0xFFFF, last >> 16))):
        p = s.get(group, name)
        struct.pack_into(f"<{len(values)}H", head, p.offset + 2 + len(p.name) + 4 + len(p.dims),
                         *values)
    data = raw[s.data_start : s.data_start + s.frame_count * s.frame_bytes]
    path = folder / f"whole{frames}.c3d"
    with open(path, "wb") as fh:
        fh.write(head)
        left = frames
        while left:
            n = min(left, s.frame_count)
            fh.write(data[: n * s.frame_bytes])
            left -= n
        fh.write(bytes(-fh.tell() % 512))
    return path


def one_fit(path: Path, refine: bool, out: Path) -> tuple[float, float]:
    """(CPU seconds, peak bytes above the interpreter) of one fit in a fresh process."""
    done = subprocess.run([sys.executable, "-c", CHILD, str(path), "1" if refine else "0",
                           str(out)], capture_output=True, text=True, check=True)
    seconds, peak = done.stdout.split()
    return float(seconds), float(peak)


def spread(values: list[float], fmt: str) -> str:
    return (f"{format(statistics.median(values), fmt)} "
            f"({format(min(values), fmt)}-{format(max(values), fmt)})")


def main() -> None:
    whole = "--whole" in sys.argv
    lengths = [int(a) for a in sys.argv[1:] if a != "--whole"] or list(LENGTHS)
    if not TRIAL.exists():
        sys.exit(f"{TRIAL} is absent: nothing to measure")
    print(f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}; "
          "median (range) of fresh processes")
    with tempfile.TemporaryDirectory() as folder:
        for refine in (False, True):
            rows = []
            for frames in lengths:
                path = (tiled_whole if whole else tiled)(Path(folder), frames)
                size = path.stat().st_size
                runs = 3 if frames * (10 if refine else 1) <= 400_000 else 1
                figures = [one_fit(path, refine, Path(folder) / "out.c3d") for _ in range(runs)]
                rows.append((frames, size, [s / frames * 1e6 for s, _ in figures],
                             [peak / size for _, peak in figures]))
                path.unlink()
            base = {f: statistics.median(t) for f, _, t, _ in rows}
            reference = base.get(31_500, base[lengths[0]])
            for frames, size, per_frame, ratio in rows:
                flat = abs(statistics.median(per_frame) / reference - 1) <= 0.3
                print(f"{'refined' if refine else 'closed form':11s} {frames:>9,} frames "
                      f"({size / 1e6:7.1f} MB): {spread(per_frame, '.0f')} us/frame CPU "
                      f"[within 30 % of 31,500 frames': {verdict(flat)}], peak "
                      f"{spread(ratio, '.2f')}x the file [target <= 3x: "
                      f"{verdict(max(ratio) <= 3)}]", flush=True)

if __name__ == "__main__":
    main()
