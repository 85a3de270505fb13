"""Articulations onto pose bones (SPEC section 9): one LINEAR key per frame, arrays in one go.

``q_bone = M^-1 q M`` turns a node's articulation (axes parallel to its
parent's frame) into its bone's pose rotation (the bone's rest frame), with
``M`` the bone's rest rotation in armature space. Keys are made
hemisphere-continuous: Blender interpolates the four channels separately.
"""

from __future__ import annotations

import bpy
import numpy as np

from ..core import quaternion as quat
from ..core.pipeline import Animation
from ..core.skeleton import NODES
from . import compat
from .armature import MOTION_KEY, rest_rotations

ACTION_NAME = "Arms Animation Action"
ACTION_KEY = "arms_animation_action"  # custom property: an action this add-on baked
_LINEAR = bpy.types.Keyframe.bl_rna.properties["interpolation"].enum_items["LINEAR"].value


def bone_rotations(articulations: np.ndarray, rest: np.ndarray) -> np.ndarray:
    """(F, 15, 4) articulations to pose-bone quaternions, each frame's near the last."""
    local = quat.multiply(quat.conjugate(rest), quat.multiply(articulations, rest))
    return quat.same_hemisphere(local, axis=0)


def set_scene_timing(scene: bpy.types.Scene, fps: float, frames: int) -> None:
    """Scene rate = ``fps`` (non-integer through fps_base); frame range 1..frames."""
    whole = max(1, round(fps))
    scene.render.fps = whole
    scene.render.fps_base = whole / fps
    scene.frame_start = 1
    scene.frame_end = frames


def scene_fps(scene: bpy.types.Scene) -> float:
    return round(scene.render.fps / scene.render.fps_base, 6)


def key_animation(scene: bpy.types.Scene, obj: bpy.types.Object, animation: Animation) -> None:
    """Bake ``animation`` onto the armature ``obj``, replacing any keys it had."""
    rotations = bone_rotations(animation.articulations, rest_rotations(obj))
    action = _the_action(obj)
    action.name = f"{ACTION_NAME}: {animation.name}"
    bag = compat.channels(obj, action)
    compat.clear(bag)
    frames = np.arange(1, animation.frames + 1, dtype=float)
    for i, name in enumerate(NODES):
        path = f'pose.bones["{name}"].rotation_quaternion'
        for channel in range(4):
            fcurve = compat.new_fcurve(bag, path, channel, name)
            write_keys(fcurve, frames, rotations[:, i, channel])
    for pbone in obj.pose.bones:
        pbone.rotation_mode = "QUATERNION"
    obj[MOTION_KEY] = animation.name
    set_scene_timing(scene, animation.fps, animation.frames)
    scene.frame_set(scene.frame_current)


def write_keys(fcurve: bpy.types.FCurve, frames: np.ndarray, values: np.ndarray) -> None:
    """All keys of one F-curve at once: ``add(n)``, ``foreach_set``, ``update``."""
    points = fcurve.keyframe_points
    points.add(len(frames))
    points.foreach_set("co", np.column_stack((frames, values)).astype(np.float32).ravel())
    points.foreach_set("interpolation", np.full(len(frames), _LINEAR, dtype=np.int32))
    fcurve.update()


def _the_action(obj: bpy.types.Object) -> bpy.types.Action:
    """The model's one action: the one it already has if we baked it, else a new one."""
    data = obj.animation_data
    if data is not None and data.action is not None and ACTION_KEY in data.action:
        return data.action
    action = bpy.data.actions.new(ACTION_NAME)
    action[ACTION_KEY] = True
    return action
