"""BVH and FBX through Blender's own exporters and importers, with the add-on's settings:
the same joint positions (within 1 mm) in every frame and the same first frame."""

from __future__ import annotations

import numpy as np
import pytest

bpy = pytest.importorskip("bpy", reason="bpy is not installed")

from folders import SAMPLES  # noqa: E402

from arms_animation.addon import compat  # noqa: E402
from arms_animation.addon.export import sample_positions  # noqa: E402
from arms_animation.core.skeleton import NODES  # noqa: E402

PIG = SAMPLES / "PiG_Motion-FlatFoot-Full.c3d"


@pytest.fixture
def take(startup):
    """The PiG walk imported into Blender's startup scene (so moved clear of the cube)."""
    assert bpy.ops.arms_animation.import_recording(filepath=str(PIG)) == {"FINISHED"}
    return bpy.context.view_layer.objects.active


def heads(scene, obj, frames) -> np.ndarray:
    """(F, 15, 3) world positions of the bones named as our nodes, as Blender shows them."""
    out = np.empty((len(frames), len(NODES), 3))
    for k, frame in enumerate(frames):
        scene.frame_set(int(frame))
        world = np.array(obj.matrix_world)
        out[k] = [world[:3, :3] @ np.array(obj.pose.bones[n].head) + world[:3, 3] for n in NODES]
    return out


def imported(before: set, kind: str = "ARMATURE") -> bpy.types.Object:
    (obj,) = [o for o in bpy.context.scene.objects if o not in before and o.type == kind]
    return obj


def first_key(obj) -> float:
    return min(curve.range()[0] for curve in compat.fcurves(obj))


def test_bvh_comes_back_in_the_labs_coordinates_from_the_same_frame(take, tmp_path):
    from arms_animation.addon.interchange import BVH_IMPORT

    scene = bpy.context.scene
    frames = np.arange(scene.frame_start, scene.frame_end + 1)
    lab = sample_positions(scene, take, frames) - np.array(take.matrix_world)[:3, 3]
    selected = sorted(o.name for o in scene.objects if o.select_get())
    assert bpy.ops.arms_animation.export_bvh(filepath=str(tmp_path / "walk.bvh")) == {"FINISHED"}
    assert sorted(o.name for o in scene.objects if o.select_get()) == selected
    before = set(scene.objects)
    bpy.ops.import_anim.bvh(filepath=str(tmp_path / "walk.bvh"), frame_start=scene.frame_start,
                            **BVH_IMPORT)
    again = imported(before)
    assert first_key(again) == scene.frame_start == 148
    assert np.abs(heads(scene, again, frames) - lab).max() < 0.001


def test_fbx_comes_back_where_it_stood_from_the_same_frame(take, tmp_path):
    from arms_animation.addon.interchange import FBX_IMPORT

    scene = bpy.context.scene
    frames = np.arange(scene.frame_start, scene.frame_end + 1)
    world = sample_positions(scene, take, frames)
    assert bpy.ops.arms_animation.export_fbx(filepath=str(tmp_path / "walk.fbx")) == {"FINISHED"}
    before = set(scene.objects)
    bpy.ops.import_scene.fbx(filepath=str(tmp_path / "walk.fbx"), **FBX_IMPORT)
    again = imported(before)
    assert imported(before, "MESH").parent == again  # the figure comes along
    assert first_key(again) == scene.frame_start == 148
    assert np.abs(heads(scene, again, frames) - world).max() < 0.001


def test_an_export_into_a_missing_folder_is_refused_in_one_line(take, tmp_path):
    for operator in (bpy.ops.arms_animation.export_bvh, bpy.ops.arms_animation.export_fbx):
        with pytest.raises(RuntimeError, match="does not exist") as error:
            operator(filepath=str(tmp_path / "nowhere" / "walk.bvh"))
        assert "\n" not in str(error.value).strip()
    assert not (tmp_path / "nowhere").exists()
