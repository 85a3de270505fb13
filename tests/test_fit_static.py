"""A static trial whose marker set differs from the recording's is named in a warning."""

import subprocess
import sys

from folders import SAMPLES


def run(*args):
    return subprocess.run([sys.executable, "-m", "arms_animation", *map(str, args)],
                          capture_output=True, text=True, timeout=120)


def samples(*names):
    paths = [SAMPLES / name for name in names]
    return paths


def test_a_static_trial_of_another_marker_set_is_named_with_both(tmp_path):
    motion, static = samples("PiG_Motion-FlatFoot-Full.c3d", "Gait.c3d")
    result = run("fit", motion, "-o", tmp_path / "f.c3d", "--static", static)
    assert result.returncode == 0, result.stderr
    (line,) = [line for line in result.stderr.splitlines() if "static trial" in line]
    assert "mixed" in line and "pig-outputs" in line and str(static) in line


def test_a_static_trial_of_the_same_marker_set_says_nothing_of_it(tmp_path):
    motion, static = samples("PiG_Motion-FlatFoot-Full.c3d", "PiG_Calibration-FlatFoot-Full.c3d")
    result = run("fit", motion, "-o", tmp_path / "f.c3d", "--static", static)
    assert result.returncode == 0, result.stderr
    assert "static trial" not in result.stderr


def test_without_head_markers_the_thorax_does_not_lean_forward(tmp_path):
    import numpy as np

    from arms_animation.core.c3d import read_c3d

    (gait,) = samples("Gait.c3d")  # no head markers: the neck cluster is never whole
    result = run("fit", gait, "-o", tmp_path / "f.c3d", "--angles")
    assert result.returncode == 0, result.stderr
    fitted = read_c3d(tmp_path / "f.c3d")
    for label in ("LSpineAngles", "LShoulderAngles", "RShoulderAngles"):
        assert abs(np.nanmedian(fitted.point(label)[:, 0])) < 15, label  # walking upright
