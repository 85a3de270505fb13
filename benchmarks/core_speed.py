"""Core speed: evaluator, SLERP, C3D writing, memory. Prints figures and ratios; no asserts.

Run: ``python benchmarks/core_speed.py`` (``make benchmark``). Everything is
measured in this one run, so ratios hold on a busy machine even when the
absolute figures wander; each timing is the best of a few repeats.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import tempfile
import time

import ezc3d
import numpy as np
from timing import best, verdict

from arms_animation.core import anthropometry, model, pipeline
from arms_animation.core import quaternion as quat
from arms_animation.core.c3d import write_c3d
from arms_animation.core.skeleton import LABELS

JOINTS = 15


def random_articulations(frames: int) -> np.ndarray:
    return quat.normalize(np.random.default_rng(0).normal(size=(frames, JOINTS, 4)))


def per_joint_frame(fn, q: np.ndarray, repeats: int) -> float:
    return best(lambda: fn(q), repeats) / (q.shape[0] * JOINTS) * 1e9


def cpu_spread(fn, q: np.ndarray, repeats: int) -> list[float]:
    """CPU ns per joint-frame of each of ``repeats`` runs: time waiting for a core is not ours."""
    times = []
    for _ in range(repeats):
        start = time.process_time()
        fn(q)
        times.append((time.process_time() - start) / (q.shape[0] * JOINTS) * 1e9)
    return times


def evaluator() -> None:
    offsets = anthropometry.offsets()
    fast, slow = {}, {}
    for frames in (125, 10_000, 12_288, 1_000_000):  # 12,288: three whole blocks of 4,096
        runs = cpu_spread(lambda q: model.positions(q, offsets), random_articulations(frames),
                          5 if frames > 100_000 else 51)
        fast[frames] = float(np.median(runs))
        print(f"vectorised evaluator, {frames:>9,} frames: {fast[frames]:8.1f} ns per "
              f"joint-frame CPU, median ({min(runs):.1f}-{max(runs):.1f})")
    for frames in (125, 10_000):
        reference = model.HierarchicalModel(frames=frames)
        slow[frames] = per_joint_frame(reference.animate, random_articulations(frames), 1)
    for frames, ns in slow.items():
        print(f"recursive reference,  {frames:>9,} frames: {ns:8.1f} ns per joint-frame"
              f"  (vectorised is {ns / fast[frames]:.0f}x faster)")
    met = max(fast[10_000], fast[1_000_000]) <= 60 and slow[10_000] / fast[10_000] >= 50
    print(f"  target: <= 60 ns from 10,000 frames up, >= 50x the reference: "
          f"{verdict(met)}")


def slerp() -> None:
    n = 1_000_000
    rng = np.random.default_rng(1)
    q0, q1 = quat.normalize(rng.normal(size=(n, 4))), quat.normalize(rng.normal(size=(n, 4)))
    t = rng.random(n)
    ns = best(lambda: quat.slerp(q0, q1, t)) / n * 1e9
    print(f"SLERP, 1,000,000 interpolations: {ns:.1f} ns each  (target <= 150: "
          f"{verdict(ns <= 150)})")


def c3d_writing() -> None:
    frames = 60_000
    with tempfile.TemporaryDirectory() as folder:
        ours = os.path.join(folder, "ours.c3d")
        generated = pipeline.build("lifting", frames=frames)

        def generate_and_write():
            animation = pipeline.build("lifting", frames=frames)
            write_c3d(ours, animation.positions, animation.fps)

        def bare_write():
            c3d = ezc3d.c3d()
            c3d["parameters"]["POINT"]["RATE"]["value"] = np.array([25.0])
            c3d["parameters"]["POINT"]["LABELS"]["value"] = list(LABELS)
            points = np.ones((4, JOINTS, frames))
            points[:3] = generated.positions.transpose(2, 1, 0) * 1000.0
            c3d["data"]["points"] = points
            c3d.write(os.path.join(folder, "bare.c3d"))

        bare = best(bare_write)
        ours_time = best(generate_and_write)
    ratio = ours_time / bare
    print(f"60,000-frame motion generated and written: {ours_time:.3f} s; bare ezc3d write of "
          f"the same array: {bare:.3f} s; ratio {ratio:.2f} (target <= 1.5: "
          f"{verdict(ratio <= 1.5)})")


_PEAK = """
from arms_animation.core import pipeline
animation = pipeline.build("bending", frames=1_000_000)
assert animation.positions.shape == (1_000_000, 15, 3)
"""


# A tiny launcher spawns the measured process and reports its rusage: a child's
# ru_maxrss also counts the pages it had before exec, so it must not be forked
# from this (large) interpreter; the launcher's own few MB are below any figure.
_LAUNCH = """
import os, sys
pid = os.posix_spawn(sys.argv[1], sys.argv[1:], os.environ)
_, status, usage = os.wait4(pid, 0)
print(usage.ru_maxrss, os.waitstatus_to_exitcode(status))
"""


def _peak_mb(cmd: list[str]) -> float:
    """Peak resident memory (ru_maxrss) of one whole fresh process, in MB."""
    run = subprocess.run([sys.executable, "-c", _LAUNCH, *cmd], capture_output=True,
                         text=True, check=True)
    kb, code = run.stdout.split()[-2:]
    if int(code):
        raise RuntimeError(f"{cmd[:4]} failed: {run.stderr[-300:]}")
    return int(kb) / 1024  # kB on Linux


def peak_memory() -> None:
    """Peak memory of whole fresh processes, each against the interpreter with numpy alone."""
    if not hasattr(os, "posix_spawn"):
        print("peak memory: not measured (needs POSIX posix_spawn and wait4)")
        return
    base_mb = _peak_mb([sys.executable, "-c", "import numpy"])
    built_mb = _peak_mb([sys.executable, "-c", _PEAK])
    with tempfile.TemporaryDirectory() as folder:
        out = os.path.join(folder, "million.c3d")
        generate = [sys.executable, "-m", "arms_animation", "generate", "lifting", "-o", out,
                    "--frames", "1000000"]
        start = time.perf_counter()
        whole_mb = _peak_mb(generate)
        seconds = time.perf_counter() - start
        size_mb = os.path.getsize(out) / 1024**2
    print(f"peak memory, 1,000,000-frame motion built (articulations + positions): "
          f"{built_mb:.0f} MB (interpreter with numpy alone: {base_mb:.0f} MB; target < 2048: "
          f"{verdict(built_mb < 2048)})")
    print(f"peak memory of the whole `generate lifting --frames 1000000` process: "
          f"{whole_mb:.0f} MB, {seconds:.1f} s, writing {size_mb:.0f} MB of C3D (numpy alone: "
          f"{base_mb:.0f} MB; target < 2048: {verdict(whole_mb < 2048)})")


def main() -> None:
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}, numpy {np.__version__}, ezc3d {ezc3d.__version__}")
    evaluator()
    slerp()
    c3d_writing()
    peak_memory()


if __name__ == "__main__":
    main()
