"""scripts/render_frames.py as users run it: a subprocess with the venv's Python (bpy module)."""

from __future__ import annotations

import importlib.util
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.skipif(importlib.util.find_spec("bpy") is None,
                                reason="bpy is not installed")

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "render_frames.py"
SHORT = ('name = "wave"\nfps = 25\nframes = 6\n[joints.right_elbow]\n'
         'keys = [{ frame = 1, axis = "X", angle = 0 }, { frame = 6, axis = "X", angle = 90 }]\n')


def run(*args: str, script: Path = SCRIPT, cwd: Path | None = None):
    return subprocess.run([sys.executable, str(script), *args], capture_output=True, text=True,
                          timeout=120, cwd=cwd)


def test_writes_the_requested_frames_with_progress(tmp_path):
    out = tmp_path / "frames"
    proc = run("--motion", "lifting", "--frames", "1,60-61", "--out", str(out),
               "--resolution", "64x48")
    assert proc.returncode == 0, proc.stderr
    names = ["lifting_0001.png", "lifting_0060.png", "lifting_0061.png"]
    assert sorted(p.name for p in out.iterdir()) == names
    progress = [line for line in proc.stdout.splitlines() if line.startswith("frame ")]
    assert progress == [f"frame {k} of 3: {out / name}" for k, name in enumerate(names, 1)]
    assert (out / names[0]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_video_and_a_blend_for_the_farm(tmp_path):
    motion = tmp_path / "wave.toml"
    motion.write_text(SHORT)
    proc = run("--motion", str(motion), "--video", str(tmp_path / "wave.mp4"),
               "--save", str(tmp_path / "wave.blend"), "--resolution", "64x48")
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["wave.blend", "wave.mp4", "wave.toml"]
    assert (tmp_path / "wave.mp4").read_bytes()[4:8] == b"ftyp"
    check = ("import bpy, sys; bpy.ops.wm.open_mainfile(filepath=sys.argv[1]);"
             "s = bpy.context.scene;"
             "print(s.frame_start, s.frame_end, s.camera is not None, len(bpy.data.actions))")
    opened = subprocess.run([sys.executable, "-c", check, str(tmp_path / "wave.blend")],
                            capture_output=True, text=True, timeout=60)
    assert opened.stdout.strip().splitlines()[-1] == "1 6 True 1"


def test_runs_from_a_clone_under_any_directory_name(tmp_path):
    clone = tmp_path / "my-checkout"
    shutil.copytree(ROOT, clone, ignore=shutil.ignore_patterns(
        ".git", ".venv*", "wheels", "build", "dist", "out", "tests", "__pycache__", "*.zip"))
    proc = run("--frames", "67", "--out", str(tmp_path / "o"), "--resolution", "32x24",
               script=clone / "scripts" / "render_frames.py", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert [p.name for p in (tmp_path / "o").iterdir()] == ["bending_0067.png"]


@pytest.mark.parametrize("args, message", [
    (["--motion", "dancing"], "dancing: no such motion file, nor a built-in motion (built-in: "
                              "bending, lifting)"),
    (["--motion", "{broken}"], "not valid TOML"),
    (["--frames", "1,x"], "--frames: 'x'"),
    (["--frames", "100-130"], "frame 130 is outside 1..125"),
    (["--resolution", "640by480"], "--resolution"),
    (["--out", "{blocker}/frames"], "not a directory"),
    (["--out", "{tmp}/typo/frames"], "does not exist"),
    (["--video", "{tmp}/typo/take.mp4", "--frames", "1-3"], "typo does not exist"),
    (["--save", "{tmp}/typo/scene.blend"], "typo does not exist"),
    (["--engine", "povray"], "invalid choice"),
    (["--view", "below"], "invalid choice"),
    (["--video", "{tmp}/take.mov"], "must end in .mp4 or .mkv or .avi"),
    (["--video", "{tmp}/take.mp4", "--frames", "1,3"], "one range a-b"),
    (["--save", "{tmp}/scene.txt"], "must end in .blend"),
    (["--stature", "9"], "plausible stature"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, args, message):
    broken = tmp_path / "broken.toml"
    broken.write_text("fps = [\n")
    blocker = tmp_path / "blocker"
    blocker.write_text("")
    out = tmp_path / "out"
    args = [a.format(broken=broken, blocker=blocker, tmp=tmp_path) for a in args]
    if "--out" not in args:
        args += ["--out", str(out)]
    proc = run(*args)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], lines
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["blocker", "broken.toml"]


@pytest.mark.parametrize("suffix, magic", [(".mkv", b"\x1a\x45\xdf\xa3"), (".avi", b"RIFF")])
def test_the_video_container_follows_the_extension_and_frames_pick_the_range(
        tmp_path, suffix, magic):
    video = tmp_path / f"take{suffix}"
    proc = run("--motion", "bending", "--frames", "60-64", "--video", str(video),
               "--resolution", "64x48")
    assert proc.returncode == 0, proc.stderr
    assert "EGL" not in proc.stderr
    assert video.read_bytes()[:4] == magic
    assert f"video: {video} (frames 60-64)" in proc.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == [video.name]  # no PNGs, no out/


def test_arms_animation_render_is_the_same_command(tmp_path):
    out = tmp_path / "frames"
    proc = subprocess.run([sys.executable, "-m", "arms_animation", "render", "--motion",
                           "Lifting", "--frames", "125", "--view", "side", "--out", str(out),
                           "--resolution", "64x48"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert [p.name for p in out.iterdir()] == ["lifting_0125.png"]
    assert "EGL" not in proc.stderr  # Blender's harmless EGL_BAD_MATCH lines kept out
    bad = subprocess.run([sys.executable, "-m", "arms_animation", "render", "--stature", "9",
                          "--out", str(tmp_path / "no")], capture_output=True, text=True,
                         timeout=120)
    assert bad.returncode == 2 and not (tmp_path / "no").exists()
    assert bad.stderr.strip().splitlines() == [bad.stderr.strip()]
    assert "plausible stature" in bad.stderr and "(option --stature)" in bad.stderr


def test_views_show_a_forward_raise_from_the_side_and_the_front_faces_the_camera():
    """Where the camera of each view puts the lifting figure's wrist, start and end."""
    import bpy
    from bpy_extras.object_utils import world_to_camera_view
    from mathutils import Vector

    import arms_animation
    from arms_animation.addon.build import animate, create_model
    from arms_animation.addon.stage import reframe
    from arms_animation.core.skeleton import NODES

    bpy.ops.wm.read_factory_settings(use_empty=True)
    arms_animation.register()
    try:
        scene = bpy.context.scene
        create_model(scene, 1.75)
        animation = animate(scene, "lifting")
        wrist = animation.positions[:, NODES.index("right_wrist")]
        head = animation.positions[0, NODES.index("head")]

        def seen(view, point):
            reframe(scene, view)
            bpy.context.view_layer.update()  # the camera's matrix_world follows
            return np.array(world_to_camera_view(scene, scene.camera, Vector(point.tolist())))

        side = seen("side", wrist[-1]) - seen("side", wrist[0])
        assert side[0] > 0.1 and side[1] > 0.2  # forward is to the right, and up
        front = seen("front", wrist[-1]) - seen("front", wrist[0])
        assert abs(front[0]) < 0.05 and front[2] < 0  # toward the camera, not sideways
        assert seen("front", wrist[0])[0] < 0.5  # the right hand on the image's left
        top = seen("top", head + [0, 1.0, 0]) - seen("top", head)
        assert top[1] > 0.2 and abs(top[0]) < 0.01  # in front is up in the image
    finally:
        arms_animation.unregister()


def test_blender_older_than_4_2_is_refused_in_one_line():
    from arms_animation.addon.compat import MIN_BLENDER, check_blender
    from arms_animation.core.errors import ArmsAnimationError

    manifest = (ROOT / "blender_manifest.toml").read_text()
    assert f'blender_version_min = "{".".join(map(str, MIN_BLENDER))}"' in manifest
    with pytest.raises(ArmsAnimationError) as caught:
        check_blender((4, 1, 1))
    assert str(caught.value) == ("Arms Animation needs Blender 4.2.0 or newer; "
                                 "this is Blender 4.1.1")
    check_blender((4, 2, 0))
    check_blender((5, 0, 1))


def test_frames_are_numbered_from_the_motions_first_frame(tmp_path):
    motion = tmp_path / "late.toml"
    # keys count from 1 within the file; the C3D file and the scene number from first_frame
    motion.write_text(SHORT.replace("frames = 6\n", "frames = 6\nfirst_frame = 100\n"))
    out = tmp_path / "frames"
    early = run("--motion", str(motion), "--frames", "1", "--out", str(out))
    assert early.returncode == 2 and "frame 1 is outside 100..105" in early.stderr
    assert not out.exists()
    proc = run("--motion", str(motion), "--frames", "100,105", "--out", str(out),
               "--resolution", "32x24")
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in out.iterdir()) == ["wave_0100.png", "wave_0105.png"]
    # the elbow's two keys land on scene frames 100 and 105: two poses
    assert (out / "wave_0100.png").read_bytes() != (out / "wave_0105.png").read_bytes()


def test_a_fitted_file_of_ours_renders_as_its_motion(tmp_path):
    from folders import SAMPLES

    fitted = tmp_path / "walk-fit.c3d"
    fit = subprocess.run([sys.executable, "-m", "arms_animation", "fit",
                          str(SAMPLES / "PiG_Motion-FlatFoot-Full.c3d"), "-o", str(fitted)],
                         capture_output=True, text=True, timeout=120)
    assert fit.returncode == 0, fit.stderr
    out = tmp_path / "frames"
    proc = subprocess.run([sys.executable, "-m", "arms_animation", "render", "--motion",
                           str(fitted), "--frames", "148,300", "--out", str(out),
                           "--resolution", "64x48"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "not a motion file" not in proc.stderr
    # numbered as the recording's frames (148..462); the subject walks: two different images
    assert sorted(p.name for p in out.iterdir()) == ["walk-fit_0148.png", "walk-fit_0300.png"]
    assert (out / "walk-fit_0148.png").read_bytes() != (out / "walk-fit_0300.png").read_bytes()
