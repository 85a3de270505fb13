"""What the operators and the headless script do, as plain functions on a scene."""

from __future__ import annotations

from pathlib import Path

import bpy
import numpy as np

from ..core.anthropometry import check_stature, offsets
from ..core.errors import ArmsAnimationError
from ..core.pipeline import Animation, build
from .armature import (
    NO_MODEL,
    build_armature,
    find_model,
    find_synthetic,
    own_collection,
    rest_heads,
    stature_of,
)
from .figure import build_figure, find_figure
from .keying import key_animation
from .stage import build_stage, place_model, world_positions


def create_model(scene: bpy.types.Scene, stature: float,
                 node_offsets: np.ndarray | None = None) -> bpy.types.Object:
    """Build (or rebuild, replacing the old one and its keys) the scene's synthetic model:
    the stature's proportions, or a subject's own ``node_offsets`` (a fitted motion's).

    Imported recordings in the scene stay as they are.
    """
    stature = check_stature(stature)
    remove_model(find_synthetic(scene))
    armature = build_armature(scene, offsets(stature) if node_offsets is None else node_offsets,
                              stature)
    build_figure(armature, stature)
    place_model(scene, armature, stature)
    bpy.context.view_layer.update()  # matrix_world follows the new location
    build_stage(scene, world_positions(armature, rest_heads(armature)[None]), stature)
    return armature


def remove_model(old: bpy.types.Object | None) -> None:
    """Delete a model: its armature, figure, action, and its collection once empty."""
    if old is None:
        return
    collection = own_collection(old)
    action = old.animation_data.action if old.animation_data else None
    for obj in find_figure(old):
        mesh = obj.data
        bpy.data.objects.remove(obj)
        if mesh.users == 0:
            bpy.data.meshes.remove(mesh)
    data = old.data
    bpy.data.objects.remove(old)
    if data.users == 0:
        bpy.data.armatures.remove(data)
    if action is not None and action.users == 0:
        bpy.data.actions.remove(action)
    if (collection is not None and bpy.data.collections.get(collection.name) == collection
            and not collection.all_objects and not collection.children):
        bpy.data.collections.remove(collection)


def require_model(scene: bpy.types.Scene, synthetic: bool = False) -> bpy.types.Object:
    """The model the user means (``find_model``), or with ``synthetic`` the one *Create Model*
    made; an error if there is none."""
    model = find_synthetic(scene) if synthetic else find_model(scene)
    if model is None:
        raise ArmsAnimationError(NO_MODEL)
    return model


def animate(scene: bpy.types.Scene, source: str | Path, clamp: bool = False) -> Animation:
    """Key ``source`` (``bending``, ``lifting`` or a motion file) onto the synthetic model.

    The core checks everything before Blender data is touched, so a bad file
    changes nothing. The model's stature wins over a stature in the file.
    """
    model = require_model(scene, synthetic=True)
    animation = build(source, stature=stature_of(model), clamp=clamp)
    apply_animation(scene, animation)
    return animation


def apply_animation(scene: bpy.types.Scene, animation: Animation) -> None:
    """Key an animation the core has already built onto the model; frame the camera on it."""
    model = require_model(scene, synthetic=True)
    key_animation(scene, model, animation)
    build_stage(scene, world_positions(model, animation.positions), animation.stature)
