"""What the operators and the headless script do, as plain functions on a scene."""

from __future__ import annotations

from pathlib import Path

import bpy

from ..core.anthropometry import check_stature
from ..core.errors import ArmsAnimationError
from ..core.pipeline import Animation, build
from .armature import NO_MODEL, build_armature, find_model, neutral_positions, stature_of
from .figure import build_figure, find_figure
from .keying import key_animation
from .stage import build_stage, place_model, world_positions


def create_model(scene: bpy.types.Scene, stature: float) -> bpy.types.Object:
    """Build (or rebuild, replacing the old one and its keys) the scene's model."""
    stature = check_stature(stature)
    remove_model(scene)
    armature = build_armature(scene, stature)
    build_figure(armature, stature)
    place_model(scene, armature, stature)
    bpy.context.view_layer.update()  # matrix_world follows the new location
    build_stage(scene, world_positions(armature, neutral_positions(stature)[None]), stature)
    return armature


def remove_model(scene: bpy.types.Scene) -> None:
    old = find_model(scene)
    if old is None:
        return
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


def require_model(scene: bpy.types.Scene) -> bpy.types.Object:
    model = find_model(scene)
    if model is None:
        raise ArmsAnimationError(NO_MODEL)
    return model


def animate(scene: bpy.types.Scene, source: str | Path, clamp: bool = False) -> Animation:
    """Key ``source`` (``bending``, ``lifting`` or a motion file) onto the scene's model.

    The core checks everything before Blender data is touched, so a bad file
    changes nothing. The model's stature wins over a stature in the file.
    """
    model = require_model(scene)
    animation = build(source, stature=stature_of(model), clamp=clamp)
    apply_animation(scene, animation)
    return animation


def apply_animation(scene: bpy.types.Scene, animation: Animation) -> None:
    """Key an animation the core has already built onto the model; frame the camera on it."""
    model = require_model(scene)
    key_animation(scene, model, animation)
    build_stage(scene, world_positions(model, animation.positions), animation.stature)
