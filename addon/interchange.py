"""BVH and FBX of a model through Blender's own exporters, with the settings that round-trip.

Blender's defaults lose two things on the way back in: its BVH importer reads
Y up and -Z forward while its exporter writes Blender's own Z-up axes (the
figure comes back turned 90 degrees), and its FBX exporter's default bake of
all actions starts the keys at time zero while the importer adds one frame
(a take from frame 148 comes back from frame 1). So:

- BVH: every bone's location and rotation channels (not the root's only), the
  scene's frame range; the file holds the armature's own space (a take's lab
  coordinates in metres). Read it back with ``BVH_IMPORT`` (forward Y, up Z,
  start frame the scene's first).
- FBX: the armature and its figure, every bone keyed every frame, no leaf
  bones, no simplification, the scene's frame range at its own times. Read
  it back with ``FBX_IMPORT`` (animation offset 0, bones as they are).

Re-imported so, joint positions match to a few thousandths of a millimetre and
the first frame is the same.
"""

from __future__ import annotations

from pathlib import Path

import bpy

from ..core.errors import ArmsAnimationError
from .figure import find_figure

BVH_IMPORT = {"axis_forward": "Y", "axis_up": "Z", "rotate_mode": "NATIVE",
              "update_scene_fps": True}  # plus frame_start: the first frame exported
FBX_IMPORT = {"anim_offset": 0.0, "automatic_bone_orientation": False,
              "ignore_leaf_bones": False}


def export_bvh(scene: bpy.types.Scene, model: bpy.types.Object, path: str | Path) -> int:
    """Write ``model``'s animation over the scene's range to a BVH file; returns its frames."""
    _check(model, path)
    with _only_selected(model, ()):
        bpy.ops.export_anim.bvh(filepath=str(path), frame_start=scene.frame_start,
                                frame_end=scene.frame_end, root_transform_only=False,
                                rotate_mode="NATIVE", global_scale=1.0)
    return scene.frame_end - scene.frame_start + 1


def export_fbx(scene: bpy.types.Scene, model: bpy.types.Object, path: str | Path) -> int:
    """Write ``model`` and its figure, animated over the scene's range, to an FBX file."""
    _check(model, path)
    with _only_selected(model, find_figure(model)):
        bpy.ops.export_scene.fbx(
            filepath=str(path), use_selection=True, object_types={"ARMATURE", "MESH"},
            add_leaf_bones=False, bake_anim=True, bake_anim_use_all_bones=True,
            bake_anim_use_nla_strips=False, bake_anim_use_all_actions=False,
            bake_anim_force_startend_keying=True, bake_anim_step=1.0,
            bake_anim_simplify_factor=0.0)
    return scene.frame_end - scene.frame_start + 1


def _check(model, path) -> None:
    if model is None or model.type != "ARMATURE":
        raise ArmsAnimationError("no model to export: import a take or create the model first")
    parent = Path(path).parent
    if not parent.is_dir():
        raise ArmsAnimationError(f"{path}: the folder {parent} does not exist", option="filepath")


class _only_selected:
    """Select ``model`` (active) and ``others`` alone for an exporter; give the user's
    selection and active object back afterwards."""

    def __init__(self, model, others) -> None:
        self.objects = [model, *others]

    def __enter__(self) -> None:
        layer = bpy.context.view_layer
        self.active = layer.objects.active
        self.selected = [obj for obj in layer.objects if obj.select_get()]
        for obj in self.selected:
            obj.select_set(False)
        for obj in self.objects:
            obj.select_set(True)
        layer.objects.active = self.objects[0]

    def __exit__(self, *exc) -> None:
        layer = bpy.context.view_layer
        for obj in self.objects:
            obj.select_set(False)
        for obj in self.selected:
            obj.select_set(True)
        layer.objects.active = self.active
