"""Joint centres from markers: how much of the fit's 20,000 frames/s budget they take.

Run: ``python benchmarks/joint_centres_speed.py``. The baseline, measured in
the same run, is reading the same recording with ``read_c3d``; prints figures,
no asserts.
"""

from __future__ import annotations

import dataclasses
import os
import platform
import sys
from pathlib import Path

import numpy as np
from timing import best

from arms_animation.core.c3d import read_c3d
from arms_animation.core.marker_sets import joint_centres

SAMPLE = Path(__file__).resolve().parents[1] / "tests" / "data" / (
    "PiG_Motion-FlatFoot-Full.c3d")


def main() -> None:
    if not SAMPLE.exists():
        sys.exit(f"{SAMPLE} is absent: this benchmark needs the sample recordings in tests/data")
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}, numpy {np.__version__}")
    recording = read_c3d(SAMPLE)
    joint_centres(recording)                              # imports, first-call costs
    reading = best(lambda: read_c3d(SAMPLE), 10)
    print(f"baseline: read_c3d of {SAMPLE.name} ({recording.frames} frames): "
          f"{reading * 1000:.2f} ms")
    tiled = dataclasses.replace(recording, points=np.tile(recording.points, (100, 1, 1)),
                                residuals=np.tile(recording.residuals, (100, 1)))
    for markers in ("auto", "plug-in-gait"):
        for rec in (recording, tiled):
            seconds = best(lambda r=rec, m=markers: joint_centres(r, m), 10 if rec is recording
                           else 3)
            print(f"joint_centres({markers!r}), {rec.frames} frames: {seconds * 1000:.2f} ms = "
                  f"{rec.frames / seconds:,.0f} frames/s ({seconds / reading:.2f}x reading "
                  f"the {recording.frames}-frame file)")


if __name__ == "__main__":
    main()
