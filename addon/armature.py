"""The model as a Blender armature (SPEC section 9): one bone per node, rest = neutral pose."""

from __future__ import annotations

import bpy
import numpy as np

from ..core import quaternion as quat
from ..core.anthropometry import offsets
from ..core.model import positions
from ..core.skeleton import MAIN_CHILD, NODES, PARENTS

MODEL_NAME = "Arms Animation"
STATURE_KEY = "arms_animation_stature"  # custom property: marks the model, holds its stature
MOTION_KEY = "arms_animation_motion"  # custom property: the name of the applied motion
NO_MODEL = "no Arms Animation model in this scene: create the model first"
LEAF_TAIL = 0.06  # a leaf bone's length, as a fraction of stature


def neutral_positions(stature: float) -> np.ndarray:
    """(15, 3) node positions in metres with every articulation identity."""
    return positions(quat.identity((1, len(NODES))), offsets(stature))[0]


def find_model(scene: bpy.types.Scene) -> bpy.types.Object | None:
    """The scene's model armature, or None."""
    for obj in scene.objects:
        if obj.type == "ARMATURE" and STATURE_KEY in obj:
            return obj
    return None


def stature_of(obj: bpy.types.Object) -> float:
    return float(obj[STATURE_KEY])


def build_armature(scene: bpy.types.Scene, stature: float) -> bpy.types.Object:
    """A new armature object for ``stature`` (metres) linked to ``scene``."""
    heads = neutral_positions(stature)
    data = bpy.data.armatures.new(MODEL_NAME)
    obj = bpy.data.objects.new(MODEL_NAME, data)
    scene.collection.objects.link(obj)
    obj[STATURE_KEY] = float(stature)
    _add_bones(obj, heads, LEAF_TAIL * stature)
    for pbone in obj.pose.bones:
        pbone.rotation_mode = "QUATERNION"
    return obj


def _add_bones(obj: bpy.types.Object, heads: np.ndarray, leaf: float) -> None:
    index = {name: i for i, name in enumerate(NODES)}
    with _edit_mode(obj):
        edit = obj.data.edit_bones
        for name, parent in zip(NODES, PARENTS, strict=True):
            bone = edit.new(name)
            bone.head = heads[index[name]]
            bone.tail = _tail(name, parent, heads, index, leaf)
            bone.roll = 0.0
            if parent is not None:
                bone.parent = edit[parent]
                bone.use_connect = False


def _tail(name: str, parent: str | None, heads: np.ndarray, index: dict, leaf: float):
    head = heads[index[name]]
    if name in MAIN_CHILD:
        return heads[index[MAIN_CHILD[name]]]
    if name == "head" or parent is None:
        return head + np.array([0.0, 0.0, leaf])
    direction = head - heads[index[parent]]  # a leaf continues its segment
    return head + leaf * direction / np.linalg.norm(direction)


class _edit_mode:
    """Edit-mode on ``obj`` without an active window: ``object.mode_set`` needs a context."""

    def __init__(self, obj: bpy.types.Object) -> None:
        self.obj = obj

    def __enter__(self) -> None:
        view_layer = bpy.context.view_layer
        self.previous = view_layer.objects.active
        view_layer.objects.active = self.obj
        with bpy.context.temp_override(active_object=self.obj, object=self.obj):
            bpy.ops.object.mode_set(mode="EDIT")

    def __exit__(self, *exc) -> None:
        with bpy.context.temp_override(active_object=self.obj, object=self.obj):
            bpy.ops.object.mode_set(mode="OBJECT")
        bpy.context.view_layer.objects.active = self.previous


def rest_rotations(obj: bpy.types.Object) -> np.ndarray:
    """(15, 4) each bone's rest rotation M in armature space, in NODES order."""
    matrices = np.array([np.array(obj.data.bones[name].matrix_local)[:3, :3] for name in NODES])
    return quat.from_matrix(matrices)
