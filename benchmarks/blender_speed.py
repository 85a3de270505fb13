"""Blender speed with the ``bpy`` package: keying, export, rendering. Prints figures; no asserts.

Run: ``python benchmarks/blender_speed.py`` (``make benchmark``). The
``keyframe_insert`` loop is the baseline, measured in the same run.
"""

from __future__ import annotations

import os
import platform
import tempfile
import time
from pathlib import Path

import bpy
import numpy as np
from timing import best, verdict

import arms_animation
from arms_animation.addon import build, keying, recording, render
from arms_animation.addon.export import export_c3d, positions_by_frame_set
from arms_animation.core import pipeline
from arms_animation.core.skeleton import NODES

SAMPLES = Path(__file__).resolve().parents[1] / "tests" / "data"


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

        export_speed(scene, model, folder)
        import_speed(folder)
        retarget_speed()
        bpy.ops.wm.read_factory_settings(use_empty=True)
        scene = bpy.context.scene
        model = build.create_model(scene, 1.75)
        build.animate(scene, "bending")
        render.configure(scene, "WORKBENCH", (640, 480))
        first = best(lambda: render.render_still(scene, 1, os.path.join(folder, "f1.png")), 1)
        frame = best(lambda: render.render_still(scene, 67, os.path.join(folder, "f67.png")))
        print(f"Workbench render, 640x480: first frame {first:.2f} s, then {frame:.2f} s per "
              f"frame (target <= 2 s: {verdict(frame <= 2)})")
    arms_animation.unregister()


def export_speed(scene: bpy.types.Scene, model: bpy.types.Object, folder: str) -> None:
    """10,000 frames: the F-curve path against Blender's ``frame_set`` path, same file."""
    build.apply_animation(scene, pipeline.build("lifting", frames=10_000))
    path = os.path.join(folder, "long.c3d")
    fast = best(lambda: export_c3d(scene, model, path))
    frames = np.arange(scene.frame_start, scene.frame_end + 1)
    slow = best(lambda: positions_by_frame_set(scene, model, frames), 1)
    print(f"export of 10,000 frames from Blender: {fast:.3f} s (target <= 0.3 s: "
          f"{verdict(fast <= 0.3)}); frame_set sampling alone: {slow:.2f} s "
          f"({slow / fast:.0f}x slower)")


def import_speed(folder: str) -> None:
    """Markers as empties (193 points x 315 frames, from an array); recordings by the operator."""
    rng = np.random.default_rng(0)
    points = rng.uniform(-1.0, 1.0, (315, 193, 3))
    points[100:120, ::7] = np.nan
    labels = tuple(f"M{i:03d}" for i in range(193))

    def markers() -> None:
        bpy.ops.wm.read_factory_settings(use_empty=True)
        scene = bpy.context.scene
        animation = pipeline.build("lifting")
        model = recording.add_recording_model(scene, animation, {}, "markers", "markers.c3d")
        recording.add_markers(model, labels, ("marker",) * 193, points)

    seconds = best(markers, 3)
    print(f"193 markers x 315 frames as keyed empties (with a model): {seconds:.2f} s")
    from arms_animation.core.fit import fit

    pig = SAMPLES / "PiG_Motion-FlatFoot-Full.c3d"
    if pig.exists():
        for show in (False, True):
            seconds = _import(pig, show)
            target = 2.0 if show else 0.5
            print(f"import {pig.name} (315 frames, 193 points), markers "
                  f"{'shown' if show else 'not shown'}: {seconds:.2f} s (target < {target:g} s: "
                  f"{verdict(seconds < target)})")
    else:
        print(f"{pig} is absent: PiG import not measured")
    from arms_animation.core.c3d import read_c3d, write_c3d

    long = pipeline.build("lifting", frames=60_000)
    path = os.path.join(folder, "centres.c3d")
    write_c3d(path, long.positions, long.fps)
    seconds = _import(path, False, 2)
    core = best(lambda: fit(read_c3d(path)), 2)  # the baseline: arms-animation fit's work
    print(f"import of a 60,000-frame recording of joint centres: {seconds:.2f} s "
          f"(target < 3 s: {verdict(seconds < 3)}); of which reading and fitting (the core, "
          f"as arms-animation fit) {core:.2f} s, Blender {seconds - core:.2f} s")


def retarget_speed() -> None:
    """The PiG walk (315 frames) retargeted onto Blender's Rigify human metarig."""
    import addon_utils

    pig = SAMPLES / "PiG_Motion-FlatFoot-Full.c3d"
    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon_utils.enable("rigify", default_set=True)
    assert bpy.ops.arms_animation.import_recording(filepath=str(pig)) == {"FINISHED"}
    take = bpy.context.view_layer.objects.active
    bpy.ops.object.armature_human_metarig_add()
    rig = bpy.context.view_layer.objects.active

    def once() -> None:
        assert bpy.ops.arms_animation.retarget(source=take.name, target=rig.name,
                                               bone_map="RIGIFY_METARIG") == {"FINISHED"}

    seconds = best(once, 3)
    print(f"retarget of {pig.name} (315 frames) onto the Rigify metarig (159 bones): "
          f"{seconds:.3f} s (target <= 2 s: {verdict(seconds <= 2)})")
    addon_utils.disable("rigify", default_set=True)


def _import(path, show_markers: bool, repeats: int = 3) -> float:
    """Seconds of the fastest of ``repeats`` imports, each into a fresh empty scene (the reset
    and the freeing of the last import's data not timed)."""
    times = []
    for _ in range(repeats):
        bpy.ops.wm.read_factory_settings(use_empty=True)
        start = time.perf_counter()
        result = bpy.ops.arms_animation.import_recording(filepath=str(path),
                                                          show_markers=show_markers)
        times.append(time.perf_counter() - start)
        assert result == {"FINISHED"}, result
    return min(times)


if __name__ == "__main__":
    main()
