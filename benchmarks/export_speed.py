"""Export speed: 100,000 frames to BVH, TRC, MOT and CSV, time and memory. No asserts.

Run: ``python benchmarks/export_speed.py``. The animation is the fitted
Plug-in Gait trial repeated to 100,000 frames (1000 s at 100 Hz: a long
session). Each format is written five times, each time to a new file (as an
export of a new take): the median wall and CPU seconds (CPU of every thread:
the writers work on every core) with their range. Beside them: one more write
over the existing file (ext4 flushes a file renamed over another before the
rename), and the baseline in the same run, the same bytes written by one
``write`` call (the disk's part, which no formatter removes). Memory is each writer's
peak resident memory above the process before it started writing (the
interpreter, numpy and the animation itself), in a fresh process per format,
against the file's size. Targets: 1 s; 3x the output.

Where the ``opensim`` package is installed (``.venv-opensim``), OpenSim's
inverse kinematics on our ``.trc`` of the Plug-in Gait trial is timed beside
our fit of the same trial.
"""

from __future__ import annotations

import dataclasses
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from timing import best, verdict

FRAMES = 100_000
FORMATS = ("bvh", "trc", "mot", "csv")
RUNS = 5
SAMPLE = Path(__file__).resolve().parents[1] / "tests" / "data" / "PiG_Motion-FlatFoot-Full.c3d"


def long_walk(frames: int = FRAMES):
    from arms_animation.core.c3d import read_c3d
    from arms_animation.core.fit import fit

    walk = fit(read_c3d(SAMPLE)).animation
    repeats = -(-frames // walk.frames)

    def tile(a):
        return np.tile(a, (repeats,) + (1,) * (a.ndim - 1))[:frames]

    return dataclasses.replace(walk, articulations=tile(walk.articulations),
                               positions=tile(walk.positions), root=tile(walk.root),
                               valid=tile(walk.valid))


def writer(kind: str):
    from arms_animation.cli.export import write

    return lambda path, animation: write(Path(path), kind, animation)


CHILD = """
import re, sys
sys.path.insert(0, {here!r})
from export_speed import long_walk, writer
animation = long_walk()
def status(key):
    return int(re.search(key + r':\\s+(\\d+)', open('/proc/self/status').read()).group(1)) * 1024
# the high-water mark so far is the fit's and the tiling's: reset it to the present
open('/proc/self/clear_refs', 'w').write('5')
before = status('VmRSS')
writer({kind!r})(sys.argv[1], animation)
print(status('VmHWM') - before)
"""


def memory(kind: str, folder: Path) -> tuple[int, int]:
    """The writer's peak memory above its start, and the file's size, in bytes."""
    out = folder / f"memory.{kind}"
    code = CHILD.format(here=str(Path(__file__).parent), kind=kind)
    result = subprocess.run([sys.executable, "-c", code, str(out)], capture_output=True,
                            text=True, check=True)
    return int(result.stdout.split()[-1]), out.stat().st_size


def runs(fn, repeats: int = RUNS) -> tuple[list[float], list[float]]:
    """Wall and CPU seconds (every thread's) of each run."""
    walls, cpus = [], []
    for k in range(repeats):
        wall, cpu = time.perf_counter(), time.process_time()
        fn(k)
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
    return walls, cpus


def spread(values: list[float]) -> str:
    return f"{statistics.median(values):.2f} ({min(values):.2f}-{max(values):.2f})"


def main(formats: tuple[str, ...] = FORMATS) -> None:
    animation = long_walk()
    print(f"{FRAMES} frames ({FRAMES / animation.fps:g} s at {animation.fps:g} Hz), "
          f"{RUNS} runs each, a new file each run; median (min-max)")
    print(f"{'format':<7}{'wall s':>18}{'CPU s':>18}{'overwrite s':>12}{'bytes only s':>13}"
          f"{'MB':>7}{'peak MB':>9}{'x file':>7}  target")
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        for kind in formats:
            write = writer(kind)

            def fresh(k: int, kind=kind, write=write) -> None:
                path = folder / f"run{k}.{kind}"
                write(path, animation)
                path.unlink()

            walls, cpus = runs(fresh)
            path = folder / f"long.{kind}"
            write(path, animation)
            overwrite = min(runs(lambda k, p=path, w=write: w(p, animation))[0])
            data = path.read_bytes()  # the baseline: the same bytes, written by one call
            floor, _ = runs(lambda k, d=data: (folder / f"raw{k}").write_bytes(d))
            for extra in folder.glob("raw*"):
                extra.unlink()
            peak, size = memory(kind, folder)
            ok = statistics.median(walls) <= 1.0 and peak <= 3 * size
            print(f"{kind:<7}{spread(walls):>18}{spread(cpus):>18}{overwrite:12.2f}"
                  f"{statistics.median(floor):13.2f}{size / 1e6:7.1f}{peak / 1e6:9.1f}"
                  f"{peak / size:7.2f}  {verdict(ok)}")


def ik_against_fit() -> None:
    """OpenSim's inverse kinematics on our .trc and .osim, against our own fit's time."""
    try:
        import opensim as osim
    except ImportError:
        print("opensim is not installed: no inverse kinematics timing")
        return
    from arms_animation.core.c3d import read_c3d
    from arms_animation.core.fit import fit
    from arms_animation.core.writers.osim import write_osim
    from arms_animation.core.writers.trc import write_trc

    recording = read_c3d(SAMPLE)
    ours = best(lambda: fit(recording))
    walk = fit(recording).animation
    with tempfile.TemporaryDirectory() as folder:
        trc, model = Path(folder) / "walk.trc", Path(folder) / "walk.osim"
        write_trc(trc, walk)
        write_osim(model, walk)
        times = osim.TimeSeriesTableVec3(str(trc)).getIndependentColumn()

        def ik() -> None:
            opened = osim.Model(str(model))  # held here: the tool does not own its model
            tool = osim.InverseKinematicsTool()
            tool.setModel(opened)
            tool.setMarkerDataFileName(str(trc))
            tool.setStartTime(times[0])
            tool.setEndTime(times[-1])
            tool.setResultsDir(folder)
            tool.setOutputMotionFileName(str(Path(folder) / "ik.mot"))
            tool.run()

        theirs = best(ik, repeats=1)
    print(f"Plug-in Gait trial, {walk.frames} frames: our fit {ours:.3f} s, "
          f"OpenSim inverse kinematics on our .trc {theirs:.1f} s")


if __name__ == "__main__":
    main(tuple(sys.argv[1:]) or FORMATS)  # e.g. ``export_speed.py csv``: that format alone
    ik_against_fit()
