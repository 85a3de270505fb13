"""A fitted C3D file of ours loads as a motion (what ``render --motion fitted.c3d`` draws)."""

import json
import subprocess
import sys

import numpy as np
import pytest
from folders import SAMPLES

from arms_animation.core.errors import ArmsAnimationError
from arms_animation.core.fitted import load_motion
from arms_animation.core.pipeline import build
from arms_animation.core.skeleton import LABELS


def cli(*args):
    result = subprocess.run([sys.executable, "-m", "arms_animation", *map(str, args)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return result


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    """The Plug-in Gait trial fitted by the command line, with its report."""
    folder = tmp_path_factory.mktemp("fitted")
    out, report = folder / "walk-fit.c3d", folder / "walk.json"
    cli("fit", SAMPLES / "PiG_Motion-FlatFoot-Full.c3d", "-o", out, "--report", report)
    return out, json.loads(report.read_text())


def test_a_fitted_file_animates_every_joint_where_the_file_has_it(fitted):
    import ezc3d  # an independent reader of the file

    path, report = fitted
    animation = build(load_motion(path))
    c3d = ezc3d.c3d(str(path))
    labels = c3d["parameters"]["POINT"]["LABELS"]["value"]
    columns = [labels.index(label) for label in LABELS]
    points = c3d["data"]["points"][:3, columns].transpose(2, 1, 0) / 1000.0  # (frames, 15, 3) m
    valid = c3d["data"]["meta_points"]["residuals"][0, columns].T >= 0
    assert animation.frames == points.shape[0] == report["frames"]
    assert animation.first_frame == c3d["header"]["points"]["first_frame"] + 1
    assert animation.fps == c3d["parameters"]["POINT"]["RATE"]["value"][0]
    error = np.linalg.norm(animation.positions - points, axis=2)[valid]
    assert valid.mean() > 0.9 and error.max() < 1e-5  # a hundredth of a millimetre
    # the subject's own segments, as the fit measured them
    lengths = np.linalg.norm(animation.offsets, axis=1)
    for segment, figures in report["segments"].items():
        child = LABELS.index(segment.split("-")[1])
        assert lengths[child] * 1000 == pytest.approx(figures["length_mm"], abs=0.05), segment


def test_a_generated_file_loads_too_and_a_stature_does_not_apply(tmp_path):
    out = tmp_path / "lifting.c3d"
    cli("generate", "lifting", "-o", out)
    animation = build(load_motion(out))
    reference = build("lifting")
    assert animation.frames == reference.frames
    assert np.abs(animation.positions - reference.positions).max() < 1e-5
    with pytest.raises(ArmsAnimationError, match="own offsets") as caught:
        build(load_motion(out), stature=1.6)
    assert caught.value.option == "stature"


def test_a_recording_of_markers_is_refused_naming_what_it_lacks():
    with pytest.raises(ArmsAnimationError) as caught:
        load_motion(SAMPLES / "PiG_Motion-FlatFoot-Full.c3d")
    message = str(caught.value)
    assert "without the tree's 15 joint centres" in message and "BACK" in message
    assert "fitted to the model first, with fit" in message


def test_motion_names_and_files_load_as_before(tmp_path):
    assert load_motion("Bending").frames == 125
    motion = tmp_path / "wave.toml"
    motion.write_text('fps = 25\nframes = 6\n[joints.right_elbow]\n'
                      'keys = [{ frame = 1, axis = "X", angle = 0 }]\n')
    assert load_motion(motion).frames == 6
