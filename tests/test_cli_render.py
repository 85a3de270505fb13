"""``arms-animation render`` where Blender's ``bpy`` module is missing: one line, exit 2."""

from __future__ import annotations

import subprocess
import sys

# bpy set to None in sys.modules makes ``import bpy`` fail, as in an environment without it.
NO_BPY = ("import sys; sys.modules['bpy'] = None; from arms_animation.cli import main; "
          "sys.exit(main(sys.argv[1:]))")


def test_render_without_bpy_says_what_to_install(tmp_path):
    proc = subprocess.run([sys.executable, "-c", NO_BPY, "render", "--out", str(tmp_path / "o")],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1
    assert proc.stderr.startswith("error: rendering needs Blender")
    assert "pip install 'arms-animation[blender]'" in proc.stderr
    assert not (tmp_path / "o").exists()


def test_render_lists_its_options_without_bpy():
    proc = subprocess.run([sys.executable, "-c", NO_BPY, "render", "--help"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0
    for option in ("--motion", "--frames", "--out", "--engine", "--resolution", "--view",
                   "--video", "--save", "--stature", "--clamp"):
        assert option in proc.stdout
