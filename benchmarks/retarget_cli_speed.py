"""``arms-animation retarget`` of the PiG walk onto a Rigify metarig's .blend: the whole
command's wall time and its parts. Prints figures; no asserts.

Run: ``python benchmarks/retarget_cli_speed.py`` (``make benchmark``). The whole command
is a fresh process each time (Python, bpy, the fit, Blender's file reading and writing);
the parts are timed in this process: the checks and the fit (the core), the character
opened and the take brought in, the retarget alone, the save. The baseline is a process
that only imports bpy, measured in the same run.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import bpy
from timing import best, verdict

from arms_animation.addon import retarget_headless
from arms_animation.cli import parser
from arms_animation.cli.retarget import make_plan

PIG = Path(__file__).resolve().parents[1] / "tests" / "data" / "PiG_Motion-FlatFoot-Full.c3d"


def character(folder: Path) -> Path:
    """Blender's Rigify human metarig alone in a .blend."""
    import addon_utils

    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon_utils.enable("rigify", default_set=True)
    bpy.ops.object.armature_human_metarig_add()
    path = folder / "metarig.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path), copy=True)
    return path  # Rigify stays on: its load handler fails on the file's opening once it is off


def main() -> None:
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}, bpy {bpy.app.version_string}, load average "
          f"{os.getloadavg()[0]:.1f}")
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        blend = character(folder)
        argv = ["retarget", str(PIG), "--character", str(blend), "--output",
                str(folder / "walk.blend"), "--bone-map", "RIGIFY_METARIG"]

        def command() -> None:
            subprocess.run([sys.executable, "-m", "arms_animation", *argv], check=True,
                           capture_output=True)

        whole = best(command, 3)
        start_up = best(lambda: subprocess.run([sys.executable, "-c", "import bpy"],
                                               check=True), 3)
        parts = []
        for _ in range(3):
            start = time.perf_counter()
            plan = make_plan(parser().parse_args(argv))
            checked = time.perf_counter()
            done = retarget_headless.run_plan(plan)
            parts.append((checked - start, time.perf_counter() - checked, done.seconds))
        fit, blender, alone = min(parts, key=lambda p: sum(p))
    print(f"retarget command, {PIG.name} (315 frames) onto the Rigify metarig .blend: "
          f"{whole:.2f} s wall (target <= 2 s: {verdict(whole <= 2)}); of which starting "
          f"Python and bpy {start_up:.2f} s, checks and fit {fit:.2f} s, Blender (open, "
          f"take, retarget, save) {blender:.2f} s; the retarget alone {alone:.3f} s "
          f"(target <= 2 s: {verdict(alone <= 2)})")


if __name__ == "__main__":
    main()
