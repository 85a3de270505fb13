"""Blender speed with the ``bpy`` package: keying, export, rendering. Prints figures; no asserts.

Run: ``python benchmarks/blender_speed.py`` (``make benchmark``). The
``keyframe_insert`` loop is the baseline, measured in the same run.
"""

from __future__ import annotations

import os
import platform
import tempfile

import bpy
import numpy as np
from timing import best, verdict

import arms_animation
from arms_animation.addon import build, keying, render
from arms_animation.addon.export import export_c3d
from arms_animation.core import pipeline
from arms_animation.core.skeleton import NODES


def keyframe_insert_loop(model: bpy.types.Object, rotations: np.ndarray) -> None:
    """The slow way, for comparison: one ``keyframe_insert`` per bone per frame."""
    for frame, pose in enumerate(rotations, start=1):
        for name, q in zip(NODES, pose, strict=True):
            bone = model.pose.bones[name]
            bone.rotation_quaternion = q
            bone.keyframe_insert("rotation_quaternion", frame=frame)


def main() -> None:
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}, bpy {bpy.app.version_string}")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    arms_animation.register()
    scene = bpy.context.scene
    model = build.create_model(scene, 1.75)

    for name in ("bending", "lifting"):
        animation = pipeline.build(name)
        seconds = best(lambda a=animation: keying.key_animation(scene, model, a), 5)
        print(f"keying {name} (125 frames x 15 bones): {seconds * 1000:.1f} ms "
              f"(target <= 20 ms: {verdict(seconds <= 0.020)})")

    long = pipeline.build("lifting", frames=100_000)
    bulk = best(lambda: keying.key_animation(scene, model, long), 1)
    cut = keying.bone_rotations(long.articulations[:2000], keying.rest_rotations(model))
    model = build.create_model(scene, 1.75)  # a fresh armature with no action: the baseline
    loop = best(lambda: keyframe_insert_loop(model, cut), 1)
    print(f"keying 100,000 frames x 15 bones in bulk: {bulk:.2f} s (target <= 3 s: "
          f"{verdict(bulk <= 3)}); keyframe_insert loop over 2,000 frames: {loop:.2f} s "
          f"({loop / bulk * 50:.0f}x slower per frame)")

    model = build.create_model(scene, 1.75)
    build.animate(scene, "bending")
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, "bending.c3d")
        seconds = best(lambda: export_c3d(scene, model, path))
        print(f"export of the 125-frame animation from Blender: {seconds:.3f} s "
              f"(target <= 0.3 s: {verdict(seconds <= 0.3)})")

        render.configure(scene, "WORKBENCH", (640, 480))
        first = best(lambda: render.render_still(scene, 1, os.path.join(folder, "f1.png")), 1)
        frame = best(lambda: render.render_still(scene, 67, os.path.join(folder, "f67.png")))
        print(f"Workbench render, 640x480: first frame {first:.2f} s, then {frame:.2f} s per "
              f"frame (target <= 2 s: {verdict(frame <= 2)})")
    arms_animation.unregister()


if __name__ == "__main__":
    main()
