"""Plug-in Gait's 26 angle outputs for 100,000 frames, and what they add to a fit.

Run: ``python benchmarks/pig_angles_speed.py``. The Plug-in Gait motion trial
(315 frames) tiled to 100,000 frames; the target is at most 1 s. Then the
trial read, fitted and written with and without the angles, in interleaved
pairs (target: the median ratio at most 1.3 times). Prints wall-clock and CPU
times (best of 5), the ratio's median and range, and the verdicts; no asserts.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
from timing import best, verdict

from arms_animation.core.c3d import read_c3d
from arms_animation.core.fit import fit
from arms_animation.core.fit_options import FitOptions
from arms_animation.core.plugin_gait import (
    PigOptions,
    pig_angles,
    recording_markers,
    subject_measurements,
)

TRIAL = Path(__file__).resolve().parents[1] / "tests" / "data" / "PiG_Motion-FlatFoot-Full.c3d"
TARGET = 1.0  # seconds for 100,000 frames
FIT_RATIO = 1.3  # the whole fit with the angles, against the fit without them
PAIRS = 15


def fit_and_write(options: FitOptions, target: Path) -> None:
    from arms_animation.core.writers.c3d import write_animation

    result = fit(TRIAL, options)
    write_animation(target, result.animation, angles=result.angles or options.angles)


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
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "fitted.c3d"
        plain, angles = [], []
        for _ in range(PAIRS):  # interleaved, so a slow spell of the machine hits both
            for options, times in ((FitOptions(), plain), (FitOptions(angles=True), angles)):
                start = time.process_time()
                fit_and_write(options, out)
                times.append(time.process_time() - start)
    ratios = [a / p for a, p in zip(angles, plain, strict=True)]
    ratio = statistics.median(ratios)
    print(f"read + fit + write the trial, {PAIRS} interleaved pairs: "
          f"{statistics.median(plain) * 1e3:.0f} ms CPU, with the angles "
          f"{statistics.median(angles) * 1e3:.0f} ms: {ratio:.2f}x "
          f"({min(ratios):.2f}-{max(ratios):.2f}); target <= {FIT_RATIO:g}x: "
          f"{verdict(ratio <= FIT_RATIO)}")

if __name__ == "__main__":
    main()
