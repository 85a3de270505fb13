"""``arms-animation retarget`` where Blender's ``bpy`` module is missing: its help, and one
line saying what to install, exit 2, nothing written."""

from __future__ import annotations

import subprocess
import sys

from folders import SAMPLES

# bpy set to None in sys.modules makes ``import bpy`` fail, as in an environment without it.
NO_BPY = ("import sys; sys.modules['bpy'] = None; from arms_animation.cli import main; "
          "sys.exit(main(sys.argv[1:]))")


def run(*args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", NO_BPY, "retarget", *map(str, args)],
                          capture_output=True, text=True, timeout=60)


def test_retarget_without_bpy_says_what_to_install(tmp_path):
    character = tmp_path / "character.blend"
    character.write_bytes(b"BLENDER")
    proc = run(SAMPLES / "PiG_Motion-FlatFoot-Full.c3d", "--character", character,
               "--output", tmp_path / "walk.blend")
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1
    assert proc.stderr.startswith("error: retargeting needs Blender")
    assert "pip install 'arms-animation[blender]'" in proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["character.blend"]


def test_retarget_lists_its_options_without_bpy():
    proc = run("--help")
    assert proc.returncode == 0
    for option in ("--character", "--output", "--armature", "--bone-map", "--follow-take",
                   "RIGIFY_METARIG", "MIXAMO", "--markers", "--static", "--lowpass"):
        assert option in proc.stdout
