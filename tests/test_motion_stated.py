"""A clinical key beyond its joint's range is reported in the angles the file gave."""

import pytest

from arms_animation.core.angles import clinical_angles
from arms_animation.core.errors import ArmsAnimationError
from arms_animation.core.pipeline import build


def motion(tmp_path, joint: str, angle: str, value: float):
    path = tmp_path / "t.toml"
    path.write_text(f"fps = 25\nframes = 5\n[joints.{joint}]\n"
                    f"keys = [{{ frame = 1, {angle} = {value} }}]\n")
    return path


@pytest.mark.parametrize("value, words", [
    (200, "flexion 200.0 deg exceeds 145"),
    (370, "flexion 370.0 deg exceeds 145"),
    (-10, "flexion -10.0 deg is below 0"),
])
def test_an_elbow_key_beyond_its_range_is_named_as_written(tmp_path, value, words):
    with pytest.raises(ArmsAnimationError, match=words):
        build(motion(tmp_path, "right_elbow", "flexion", value))


def test_a_clamped_elbow_key_stops_at_the_limit_it_passed(tmp_path):
    for value, limit in ((200, 145.0), (-10, 0.0)):
        animation = build(motion(tmp_path, "right_elbow", "flexion", value), clamp=True)
        assert clinical_angles(animation.articulations)["RElbowAngles"][0, 0] == \
            pytest.approx(limit, abs=1e-6)


def test_a_hip_key_beyond_180_is_named_as_written(tmp_path):
    with pytest.raises(ArmsAnimationError, match="flexion 200.0 deg"):
        build(motion(tmp_path, "left_hip", "flexion", 200))


def test_a_measured_motion_names_its_frames_as_its_recording_does(tmp_path):
    path = tmp_path / "m.toml"
    path.write_text('fps = 25\nframes = 5\nlimits = "report"\nfirst_frame = 148\n'
                    "[joints.right_elbow]\nkeys = [{ frame = 2, flexion = 0 }, "
                    "{ frame = 3, flexion = -10 }, { frame = 4, flexion = 0 }]\n")
    (warning,) = [w for w in build(path).warnings if "outside the anatomical range" in w]
    assert "frame 150 of the recording" in warning


def test_a_pipe_given_as_a_motion_file_is_refused_at_once(tmp_path):
    import os
    import subprocess
    import sys

    fifo = tmp_path / "m.toml"
    os.mkfifo(fifo)
    result = subprocess.run([sys.executable, "-m", "arms_animation", "generate", str(fifo),
                             "-o", str(tmp_path / "f.c3d")], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 2 and "not a regular file" in result.stderr
    assert not (tmp_path / "f.c3d").exists()


def test_a_redirected_motion_file_still_reads(tmp_path):
    import subprocess
    import sys

    (tmp_path / "m.toml").write_text("fps = 25\nframes = 5\n")
    with open(tmp_path / "m.toml") as stdin:
        result = subprocess.run([sys.executable, "-m", "arms_animation", "generate", "/dev/stdin",
                                 "-o", str(tmp_path / "f.c3d")], stdin=stdin,
                                capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
