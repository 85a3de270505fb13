"""The model as a Blender armature: one bone per node, rest = neutral pose
(docs/model.md, the Blender mapping).

The rest pose comes from the model's offsets (a stature's or a subject's), so
a synthetic motion and a fitted recording are built the same way. A scene may
hold several models, each in its own collection: the synthetic one that
*Create Model* makes, and any number of imported recordings.
"""

from __future__ import annotations

import bpy
import numpy as np

from ..core import quaternion as quat
from ..core.model import neutral_positions
from ..core.skeleton import MAIN_CHILD, NODES, PARENTS

MODEL_NAME = "Arms Animation"
STATURE_KEY = "arms_animation_stature"  # custom property: marks the model, holds its stature
MOTION_KEY = "arms_animation_motion"  # custom property: the name of the applied motion
RECORDING_KEY = "arms_animation_recording"  # custom property: the recording a model was fitted to
NO_MODEL = "no Arms Animation model in this scene: create the model first"
LEAF_TAIL = 0.06  # a leaf bone's length, as a fraction of stature


def rest_heads(obj: bpy.types.Object) -> np.ndarray:
    """(15, 3) the bones' rest heads in armature space, in NODES order: the model's neutral pose."""
    return np.array([obj.data.bones[name].head_local for name in NODES], dtype=float)


def is_model(obj: bpy.types.Object | None) -> bool:
    return obj is not None and obj.type == "ARMATURE" and STATURE_KEY in obj


def find_models(scene: bpy.types.Scene) -> list[bpy.types.Object]:
    """Every model armature in the scene, synthetic ones first, then by name."""
    models = [obj for obj in scene.objects if is_model(obj)]
    return sorted(models, key=lambda obj: (RECORDING_KEY in obj, obj.name))


def find_model(scene: bpy.types.Scene, context_object=None) -> bpy.types.Object | None:
    """The model the user means: the active one (or the one its figure belongs to), else the
    synthetic model, else the first imported one; None if the scene has none."""
    obj = context_object
    if obj is None and bpy.context.view_layer is not None:
        obj = bpy.context.view_layer.objects.active
    for candidate in (obj, getattr(obj, "parent", None)):
        if is_model(candidate) and scene.objects.get(candidate.name) is candidate:
            return candidate
    models = find_models(scene)
    return models[0] if models else None


def find_synthetic(scene: bpy.types.Scene) -> bpy.types.Object | None:
    """The model *Create Model* made (not an imported recording), or None."""
    return next((obj for obj in find_models(scene) if RECORDING_KEY not in obj), None)


def stature_of(obj: bpy.types.Object) -> float:
    return float(obj[STATURE_KEY])


def build_armature(scene: bpy.types.Scene, node_offsets: np.ndarray, stature: float,
                   name: str = MODEL_NAME) -> bpy.types.Object:
    """A new armature object with rest heads at ``node_offsets``' neutral pose, in a new
    collection of its own (named as the model) under the scene's."""
    heads = neutral_positions(np.asarray(node_offsets, dtype=float))
    collection = bpy.data.collections.new(name)
    scene.collection.children.link(collection)
    data = bpy.data.armatures.new(name)
    obj = bpy.data.objects.new(name, data)
    collection.objects.link(obj)
    obj[STATURE_KEY] = float(stature)
    _add_bones(obj, heads, LEAF_TAIL * stature)
    for pbone in obj.pose.bones:
        pbone.rotation_mode = "QUATERNION"
    return obj


def own_collection(obj: bpy.types.Object) -> bpy.types.Collection | None:
    """The collection ``build_armature`` made for the model (where its figure and markers go)."""
    return obj.users_collection[0] if obj.users_collection else None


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
