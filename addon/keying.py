"""Articulations onto pose bones: one LINEAR key per frame, arrays in one go
(docs/model.md, the Blender mapping).

``q_bone = M^-1 q M`` turns a node's articulation (axes parallel to its
parent's frame) into its bone's pose rotation (the bone's rest frame), with
``M`` the bone's rest rotation in armature space. Keys are made
hemisphere-continuous: Blender interpolates the four channels separately.

A fitted recording also moves its root: ``back``'s location keys put the bone
head on the measured root, so the armature object keeps the identity
transform and world coordinates are the lab's. Where the fit left a joint out
(NaN), its bone *holds* the pose of the nearest frame before it (or after it,
before the first valid frame): keys must be numbers, and a held bone is
easier to read than one snapping to the neutral pose. The fit's report (and
``arms-animation fit``'s file) say which frames were left out; a C3D exported
from Blender holds the held positions as Blender shows them.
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
    """(F, 15, 4) articulations to pose-bone quaternions, each frame's near the last.

    ``M^-1 q M`` keeps ``q``'s scalar part and turns its vector part by ``M^-1``.
    """
    local = np.empty_like(articulations, dtype=float)
    local[..., 0] = articulations[..., 0]
    local[..., 1:] = quat.rotate(quat.conjugate(rest), articulations[..., 1:])
    return quat.same_hemisphere(local, axis=0)


def set_scene_timing(scene: bpy.types.Scene, fps: float, frames: int, first: int = 1) -> None:
    """Scene rate = ``fps`` (non-integer through fps_base); frame range first..first+frames-1."""
    whole = max(1, round(fps))
    scene.render.fps = whole
    scene.render.fps_base = whole / fps
    scene.frame_start = first  # end first: the start may not pass the end
    scene.frame_end = first + frames - 1
    scene.frame_start = first


def scene_fps(scene: bpy.types.Scene) -> float:
    return round(scene.render.fps / scene.render.fps_base, 6)


def key_animation(scene: bpy.types.Scene, obj: bpy.types.Object, animation: Animation) -> None:
    """Bake ``animation`` onto the armature ``obj``, replacing any keys it had."""
    rotations = bone_rotations(held_articulations(animation.articulations), rest_rotations(obj))
    action = _the_action(obj)
    action.name = f"{ACTION_NAME}: {animation.name}"
    bag = compat.channels(obj, action)
    compat.clear(bag)
    first = animation.first_frame
    frames = np.arange(first, first + animation.frames, dtype=float)
    for i, name in enumerate(NODES):
        path = f'pose.bones["{name}"].rotation_quaternion'
        for channel in range(4):
            fcurve = compat.new_fcurve(bag, path, channel, name)
            write_keys(fcurve, frames, rotations[:, i, channel])
    if animation.root is not None:
        root = NODES[0]
        location = root_locations(hold(animation.root), obj)
        for channel in range(3):
            fcurve = compat.new_fcurve(bag, f'pose.bones["{root}"].location', channel, root)
            write_keys(fcurve, frames, location[:, channel])
    for pbone in obj.pose.bones:
        pbone.rotation_mode = "QUATERNION"
        pbone.location = (0.0, 0.0, 0.0)
    obj[MOTION_KEY] = animation.name
    set_scene_timing(scene, animation.fps, animation.frames, first)
    scene.frame_set(min(max(scene.frame_current, scene.frame_start), scene.frame_end))


def hold(values: np.ndarray) -> np.ndarray:
    """(F, ...) with every frame holding a NaN the last finite value before it (the first
    finite one before that); rows never finite become NaN-free zeros for the caller to fix."""
    values = np.asarray(values, dtype=float)
    flat = values.reshape(len(values), -1)
    good = np.isfinite(flat)
    if good.all():
        return values
    rows = np.arange(len(flat))[:, None]
    last = np.maximum.accumulate(np.where(good, rows, -1), axis=0)
    first = np.argmax(good, axis=0)  # the first finite row of each column
    source = np.where(last >= 0, last, first[None, :])
    held = flat[source, np.arange(flat.shape[1])[None, :]]
    return np.nan_to_num(held, nan=0.0).reshape(values.shape)


def held_articulations(articulations: np.ndarray) -> np.ndarray:
    """Articulations with NaN frames held per joint (see ``hold``); identity where never valid."""
    out = hold(articulations)
    bad = ~np.isfinite(articulations).all(axis=-1).any(axis=0)  # joints never valid
    out[:, bad] = quat.identity((len(out), int(bad.sum())))
    return out


def root_locations(root: np.ndarray, obj: bpy.types.Object) -> np.ndarray:
    """(F, 3) ``back``'s pose location putting its head on ``root`` (armature space):
    head = rest head + M · location, with M the bone's rest rotation."""
    bone = obj.data.bones[NODES[0]]
    rest = np.array(bone.matrix_local)[:3, :3]
    return (root - np.array(bone.head_local)) @ rest  # rows: M^T (root - head)


def write_keys(fcurve: bpy.types.FCurve, frames: np.ndarray, values: np.ndarray) -> None:
    """All keys of one F-curve at once: ``add(n)``, then ``foreach_set``.

    Handles go on the key itself instead of through ``fcurve.update()`` (which
    would sort the keys, already in order, and recompute every handle: most
    of the time on a long motion); LINEAR keys never read them, and Blender
    recomputes them when a key is edited.
    """
    points = fcurve.keyframe_points
    points.add(len(frames))
    co = np.column_stack((frames, values)).astype(np.float32).ravel()
    for attribute in ("co", "handle_left", "handle_right"):
        points.foreach_set(attribute, co)
    points.foreach_set("interpolation", np.full(len(frames), _LINEAR, dtype=np.int32))


def _the_action(obj: bpy.types.Object) -> bpy.types.Action:
    """The model's one action: the one it already has if we baked it, else a new one."""
    data = obj.animation_data
    if data is not None and data.action is not None and ACTION_KEY in data.action:
        return data.action
    action = bpy.data.actions.new(ACTION_NAME)
    action[ACTION_KEY] = True
    return action
