"""Plug-in Gait's 26 angle outputs for 100,000 frames: markers to angles, one call.

Run: ``python benchmarks/pig_angles_speed.py``. The Plug-in Gait motion trial
(315 frames) tiled to 100,000 frames; the target is at most 1 s. Prints the
wall-clock and CPU times (best of 5) and the verdict; no asserts.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from timing import best, verdict

from arms_animation.core.c3d import read_c3d
from arms_animation.core.plugin_gait import (
    PigOptions,
    pig_angles,
    recording_markers,
    subject_measurements,
)

TRIAL = Path(__file__).resolve().parents[1] / "tests" / "data" / "PiG_Motion-FlatFoot-Full.c3d"
TARGET = 1.0  # seconds for 100,000 frames


def main() -> None:
    recording = read_c3d(TRIAL)
    measurements = subject_measurements(recording)
    options = PigOptions(up=recording.y_screen)
    for frames in (315, 100_000):
        markers = {k: np.resize(v, (frames, 3)) for k, v in recording_markers(recording).items()}
        result = pig_angles(markers, measurements, options)
        assert len(result.angles) == 26
        wall = best(lambda m=markers: pig_angles(m, measurements, options), 5)
        cpu = best(lambda m=markers: pig_angles(m, measurements, options), 5,
                   clock=time.process_time)
        line = (f"{frames:>7,} frames: 26 outputs in {wall:.3f} s wall, {cpu:.3f} s CPU "
                f"({wall / frames * 1e6:.2f} us/frame)")
        if frames == 100_000:
            line += f"; target <= {TARGET:g} s: {verdict(wall <= TARGET)}"
        print(line)


if __name__ == "__main__":
    main()
