"""scripts/render_frames.py as users run it: a subprocess with the venv's Python (bpy module)."""

from __future__ import annotations

import importlib.util
import shutil
import subprocess
import sys
from pathlib import Path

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
    (["--motion", "dancing"], "unknown motion 'dancing'"),
    (["--motion", "{broken}"], "not valid TOML"),
    (["--frames", "1,x"], "--frames: 'x'"),
    (["--frames", "100-130"], "frame 130 is outside 1..125"),
    (["--resolution", "640by480"], "--resolution"),
    (["--out", "{blocker}/frames"], "not a directory"),
    (["--engine", "povray"], "invalid choice"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, args, message):
    broken = tmp_path / "broken.toml"
    broken.write_text("fps = [\n")
    blocker = tmp_path / "blocker"
    blocker.write_text("")
    out = tmp_path / "out"
    args = [a.format(broken=broken, blocker=blocker) for a in args]
    if "--out" not in args:
        args += ["--out", str(out)]
    proc = run(*args)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], lines
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["blocker", "broken.toml"]
