"""Plug-in Gait's angles of the tree for a whole motion, against its positions in the same run.

Run: ``python benchmarks/angles_speed.py``. Prints the time per frame of both
and their ratio; no asserts.
"""

from __future__ import annotations

import numpy as np
from timing import best

from arms_animation.core import anthropometry, model
from arms_animation.core import quaternion as quat
from arms_animation.core.angles import clinical_angles


def main() -> None:
    offsets = anthropometry.offsets()
    for frames in (125, 100_000):
        q = quat.normalize(np.random.default_rng(0).normal(size=(frames, 15, 4)))
        angles = best(lambda q=q: clinical_angles(q), 5)
        positions = best(lambda q=q: model.positions(q, offsets), 5)
        print(f"{frames:>7,} frames: angles {angles / frames * 1e6:7.2f} us/frame, positions "
              f"{positions / frames * 1e6:7.2f} us/frame, ratio {angles / positions:.2f}x")


if __name__ == "__main__":
    main()
