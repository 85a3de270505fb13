"""Our BVH through Blender's own BVH importer, default settings: joints where the fit put them."""

from __future__ import annotations

import numpy as np
import pytest

bpy = pytest.importorskip("bpy", reason="bpy is not installed")

from folders import SAMPLES  # noqa: E402

from arms_animation.core.c3d import read_c3d  # noqa: E402
from arms_animation.core.fit import fit  # noqa: E402
from arms_animation.core.pipeline import build  # noqa: E402
from arms_animation.core.skeleton import NODES  # noqa: E402
from arms_animation.core.writers.bvh import write_bvh  # noqa: E402


@pytest.mark.parametrize("source", ["PiG_Motion-FlatFoot-Full.c3d", "lifting"])
def test_blender_bone_heads_follow_the_joint_centres(tmp_path, source):
    """The fitted Plug-in Gait trial (a walk across the lab), and a motion at the origin."""
    animation = fit(read_c3d(SAMPLES / source)).animation if source.endswith(".c3d") \
        else build(source)
    path = tmp_path / "walk.bvh"
    write_bvh(path, animation)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    # the importer's defaults, spelled out: what docs/export.md tells a user to keep
    assert bpy.ops.import_anim.bvh(filepath=str(path), global_scale=1.0, axis_forward="-Z",
                                   axis_up="Y", frame_start=1, use_fps_scale=False,
                                   update_scene_fps=True,
                                   update_scene_duration=True) == {"FINISHED"}
    scene = bpy.context.scene
    rig = next(o for o in scene.objects if o.type == "ARMATURE")
    assert sorted(rig.pose.bones.keys()) == sorted(NODES)
    assert scene.render.fps == round(animation.fps)
    heads = np.empty((animation.frames, len(NODES), 3))
    for frame in range(animation.frames):
        scene.frame_set(frame + 1)
        world = rig.matrix_world
        for j, name in enumerate(NODES):
            heads[frame, j] = world @ rig.pose.bones[name].head
    error = np.linalg.norm(heads - animation.positions, axis=2)
    assert error.max() < 1e-4, f"worst {error.max() * 1000:.4f} mm"
