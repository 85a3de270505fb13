"""What ``--refine`` costs and buys on the Plug-in Gait trial. Prints, no asserts.

Run: ``python benchmarks/refine_cost.py`` (one core: BLAS threads are set to 1).
Three figures each for the closed form and the refined fit of
``tests/data/PiG_Motion-FlatFoot-Full.c3d`` (315 frames):

- the error: RMSE over the limb joints, the largest per-joint RMSE, the
  largest single-frame distance of any joint;
- the Python API's cost: ``fit(recording)`` against ``fit(recording,
  FitOptions(refine=True))``, the file already read, CPU seconds, best of five; and the
  fit step alone (``fit_centres`` on joint centres already found);
- the command line's: ``arms-animation fit TRIAL -o OUT`` with and without
  ``--refine``, a fresh process each (start-up, imports, reading and writing
  included), the child's CPU seconds, best of five (on a shared machine wall
  time measures the neighbours).
"""

from __future__ import annotations

import os

for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_name] = "1"  # one core, before numpy loads

import resource  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from timing import best  # noqa: E402

from arms_animation.core.c3d import read_c3d  # noqa: E402
from arms_animation.core.fit import LIMB_JOINTS, fit, fit_centres  # noqa: E402
from arms_animation.core.fit_options import FitOptions  # noqa: E402
from arms_animation.core.marker_sets import joint_centres  # noqa: E402
from arms_animation.core.skeleton import INDEX  # noqa: E402

TRIAL = Path(__file__).resolve().parents[1] / "tests" / "data" / \
    "PiG_Motion-FlatFoot-Full.c3d"
REPEATS = 5


def errors(result) -> tuple[float, float, float]:
    """mm: RMSE over the limb joints, the worst joint's RMSE, the worst single sample."""
    distance = 1000.0 * np.linalg.norm(result.animation.positions - result.centres.positions,
                                       axis=-1)
    limbs = distance[:, [INDEX[node] for node in LIMB_JOINTS]]
    per_joint = np.sqrt(np.nanmean(distance ** 2, axis=0))
    return (float(np.sqrt(np.nanmean(limbs ** 2))), float(np.nanmax(per_joint)),
            float(np.nanmax(distance)))


def command_line(*extra: str) -> float:
    with tempfile.TemporaryDirectory() as folder:
        command = [sys.executable, "-m", "arms_animation", "fit", str(TRIAL), "-o",
                   os.path.join(folder, "fit.c3d"), *extra]

        return best(lambda: subprocess.run(command, check=True, capture_output=True),
                    REPEATS, clock=children_cpu)


def children_cpu() -> float:
    """CPU seconds used so far by this process's finished children."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def main() -> None:
    recording = read_c3d(TRIAL)
    print(f"{TRIAL.name}: {recording.frames} frames")
    print(f"{'':<12}{'limb RMSE':>10}{'worst joint':>12}{'worst frame':>12}"
          f"{'API cpu s':>11}{'CLI cpu s':>11}")
    costs = {}
    for name, refine in (("closed form", False), ("refined", True)):
        with np.errstate(invalid="ignore"):
            result = fit(recording, FitOptions(refine=refine))
        api = best(lambda refine=refine: fit(recording, FitOptions(refine=refine)), REPEATS,
                   clock=time.process_time)
        cli = command_line(*(["--refine"] if refine else []))
        costs[name] = api, cli
        limb, joint, frame = errors(result)
        print(f"{name:<12}{limb:>10.2f}{joint:>12.2f}{frame:>12.1f}{api:>11.3f}{cli:>11.2f}")
    (api0, cli0), (api1, cli1) = costs["closed form"], costs["refined"]
    centres = joint_centres(recording)
    with np.errstate(invalid="ignore"):
        step0, step1 = (best(lambda r=r: fit_centres(centres, recording.rate,
                                                     options=FitOptions(refine=r)),
                             REPEATS, clock=time.process_time) for r in (False, True))
    print(f"--refine costs {api1 / api0:.1f}x in fit() (joint centres included), "
          f"{step1 / step0:.1f}x in the fit step alone ({step0:.3f} s against {step1:.3f} s), "
          f"{cli1 / cli0:.1f}x on the command line (a process's start-up, imports and file "
          "writing included)")


if __name__ == "__main__":
    main()
