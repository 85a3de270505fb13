"""Fit speed: the whole pipeline from the open file to the articulations. Prints, no asserts.

Run: ``python benchmarks/fit_speed.py`` (one core: BLAS threads are set to 1).
The Plug-in Gait trial of ``tests/data`` is tiled in time into a long
recording (its markers and model outputs, as markers), written once; then,
each the best of a few runs, in this one process: reading it (the
baseline), reading plus the joint centres, the closed-form fit, the refined
fit. Also the evaluator's block size (``model._CHUNK``) swept.
"""

from __future__ import annotations

import os

for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_name] = "1"  # one core, before numpy loads

import platform  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from timing import best, verdict  # noqa: E402

from arms_animation.core import anthropometry, model  # noqa: E402
from arms_animation.core import quaternion as quat  # noqa: E402
from arms_animation.core.c3d import read_c3d, write_c3d  # noqa: E402
from arms_animation.core.fit import fit  # noqa: E402
from arms_animation.core.fit_options import FitOptions  # noqa: E402
from arms_animation.core.marker_sets import joint_centres  # noqa: E402

TRIAL = Path(__file__).resolve().parents[1] / "tests" / "data" / \
    "PiG_Motion-FlatFoot-Full.c3d"
COPIES = 64  # 315 frames x 64 = 20,160 frames


def long_recording(folder: str) -> Path:
    """The trial's points (markers and model outputs) tiled in time, as a plain marker file."""
    trial = read_c3d(TRIAL)
    keep = [i for i, kind in enumerate(trial.types)
            if kind == "marker" and len(trial.labels[i]) <= 16]  # the writer's label limit
    points = np.tile(trial.points[:, keep], (COPIES, 1, 1))
    path = Path(folder) / "long.c3d"
    write_c3d(path, points, trial.rate, [trial.labels[i] for i in keep],
              [trial.descriptions[i][:32] for i in keep])
    return path


def rate(frames: int, seconds: float) -> str:
    return f"{seconds:7.3f} s  {frames / seconds:9,.0f} frames/s"


def cpu(fn, repeats: int = 3) -> float:
    """CPU seconds of the fastest run (``best`` gives wall time, printed beside)."""
    return best(fn, repeats, clock=time.process_time)


def pipeline(path: Path) -> None:
    frames = read_c3d(path).frames
    print(f"recording: {frames:,} frames, markers {fit(read_c3d(path)).report.markers}")
    for clock, timer in (("wall", best), ("CPU", cpu)):
        print(f"-- {clock} time")
        steps(path, frames, timer)


def steps(path: Path, frames: int, timer) -> None:
    reading = timer(lambda: read_c3d(path), 3)
    centres = timer(lambda: joint_centres(read_c3d(path)), 3)
    closed = timer(lambda: fit(read_c3d(path)), 3)
    refined = timer(lambda: fit(read_c3d(path), FitOptions(refine=True)), 2)
    print(f"read only (baseline)          {rate(frames, reading)}")
    print(f"read + joint centres          {rate(frames, centres)}  ({centres / reading:.1f}x read)")
    print(f"read + centres + closed form  {rate(frames, closed)}  ({closed / reading:.1f}x read)"
          f"  target >= 20,000 frames/s: {verdict(frames / closed >= 20_000)}")
    print(f"read + centres + refined fit  {rate(frames, refined)}  ({refined / reading:.1f}x read)"
          f"  target >= 2,000 frames/s: {verdict(frames / refined >= 2_000)}")


def chunk_sweep() -> None:
    """The evaluator's ns per joint-frame for several block sizes, 200,000 frames."""
    offsets = anthropometry.offsets()
    q = quat.normalize(np.random.default_rng(0).normal(size=(200_000, 15, 4)))
    chosen = model._CHUNK
    figures = []
    for chunk in (256, 1024, 4096, 16384, 65536, 200_000):
        model._CHUNK = chunk
        figures.append(f"{chunk:,}: {best(lambda: model.positions(q, offsets), 5) / 3e6 * 1e9:.1f}")
    model._CHUNK = chosen
    print("evaluator block size sweep, ns per joint-frame at 200,000 frames: " + ", ".join(figures))


def main() -> None:
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}, numpy {np.__version__}")
    if not TRIAL.exists():
        sys.exit(f"{TRIAL} is absent: the fit benchmark needs the sample recordings in tests/data")
    with tempfile.TemporaryDirectory() as folder:
        pipeline(long_recording(folder))
    chunk_sweep()


if __name__ == "__main__":
    main()
