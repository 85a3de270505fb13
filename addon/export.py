"""C3D from the armature as Blender plays it, so keys edited in Blender reach the file.

Two ways to get the pose bones' heads, giving the same positions:

- *From the F-curves* (the fast path): when the pose comes from the model's
  own action alone (no constraints, drivers, NLA strips, parent or other
  animated channels), read each F-curve's keys, interpolate them over the
  frame range with numpy (Blender's own ``evaluate`` for a curve with
  non-linear keys), turn the bone rotations back into articulations and
  evaluate the tree with the core.
- *With* ``frame_set`` (the general path): let Blender evaluate every frame,
  whatever drives the bones.
"""

from __future__ import annotations

import re
from pathlib import Path

import bpy
import numpy as np

from ..core import quaternion as quat
from ..core.errors import ArmsAnimationError
from ..core.model import positions
from ..core.skeleton import NODES, PARENT_INDEX
from ..core.vertical import MODEL_SCREEN
from . import compat
from .armature import rest_heads, rest_rotations, stature_of
from .keying import scene_fps

CHANNEL = re.compile(r'pose\.bones\["([^"]+)"\]\.(rotation_quaternion|location)')
_LINEAR = bpy.types.Keyframe.bl_rna.properties["interpolation"].enum_items["LINEAR"].value


def sample_positions(scene: bpy.types.Scene, obj: bpy.types.Object,
                     frames: np.ndarray | None = None) -> np.ndarray:
    """(F, 15, 3) world positions of the pose bones' heads over the scene's frame range
    (or at ``frames``)."""
    _check_bones(obj)
    if frames is None:
        frames = np.arange(scene.frame_start, scene.frame_end + 1)
    frames = np.asarray(frames, dtype=float)
    curves = _own_curves(obj)
    if curves is not None:
        return positions_from_fcurves(obj, curves, frames)
    return positions_by_frame_set(scene, obj, frames)


def _check_bones(obj: bpy.types.Object) -> None:
    missing = [name for name in NODES if obj.pose.bones.find(name) == -1]
    if missing:
        raise ArmsAnimationError(f"the model has no bone {missing[0]!r}: create the model again")


def positions_by_frame_set(scene: bpy.types.Scene, obj: bpy.types.Object,
                           frames: np.ndarray) -> np.ndarray:
    """The general path: Blender evaluates each frame (constraints, drivers, NLA and all)."""
    _check_bones(obj)
    order = [obj.pose.bones.find(name) for name in NODES]
    heads = np.empty(len(obj.pose.bones) * 3, dtype=np.float32)
    out = np.empty((len(frames), len(NODES), 3))
    current = scene.frame_current
    try:
        for k, frame in enumerate(frames):
            scene.frame_set(int(frame))
            world = np.array(obj.matrix_world)
            obj.pose.bones.foreach_get("head", heads)
            local = heads.reshape(-1, 3)[order].astype(float)
            out[k] = local @ world[:3, :3].T + world[:3, 3]
    finally:
        scene.frame_set(current)
    return out


def positions_from_fcurves(obj: bpy.types.Object, curves: dict[tuple[str, str, int], object],
                           frames: np.ndarray) -> np.ndarray:
    """The fast path: the F-curves sampled with numpy, the tree evaluated by the core."""
    articulations, root = motion_from_fcurves(obj, curves, frames)
    local = positions(articulations, rest_offsets(rest_heads(obj)), root)
    world = np.array(obj.matrix_world)
    return local @ world[:3, :3].T + world[:3, 3]


def motion_from_fcurves(obj: bpy.types.Object, curves: dict[tuple[str, str, int], object],
                        frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The model's articulations (F, 15, 4) and root (F, 3, armature space) from its
    F-curves (``(bone, channel, index)`` -> curve), as Blender plays them."""
    rotation = np.empty((len(frames), len(NODES), 4))
    for i, name in enumerate(NODES):
        pbone = obj.pose.bones[name]
        for channel in range(4):
            curve = curves.get((name, "rotation_quaternion", channel))
            rotation[:, i, channel] = (pbone.rotation_quaternion[channel] if curve is None
                                       else sample(curve, frames))
    # q = M q_bone M^-1 (keying's rule undone): the scalar part stays, the vector part turns
    # by M. Blender normalises a pose quaternion before use, so the core gets unit ones.
    articulations = np.empty_like(rotation)
    articulations[..., 0] = rotation[..., 0]
    articulations[..., 1:] = quat.rotate(rest_rotations(obj), rotation[..., 1:])
    articulations /= np.linalg.norm(articulations, axis=-1, keepdims=True)
    location = np.empty((len(frames), 3))
    root = obj.pose.bones[NODES[0]]
    for channel in range(3):
        curve = curves.get((NODES[0], "location", channel))
        location[:, channel] = root.location[channel] if curve is None else sample(curve, frames)
    bone = obj.data.bones[NODES[0]]
    return articulations, np.array(bone.head_local) + location @ np.array(
        bone.matrix_local)[:3, :3].T


def rest_offsets(heads: np.ndarray) -> np.ndarray:
    """Each node's offset from its parent, from the rest heads; the root's is zero."""
    return heads - heads[np.maximum(PARENT_INDEX, 0)]


def sample(curve: bpy.types.FCurve, frames: np.ndarray) -> np.ndarray:
    """The curve's values at ``frames``: numpy for linear keys, Blender's ``evaluate`` else."""
    points = curve.keyframe_points
    count = len(points)
    if (count == 0 or len(curve.modifiers) or curve.extrapolation != "CONSTANT"
            or 16 * len(frames) < count):  # a few frames of a long curve: cheaper one by one
        return _evaluate(curve, frames)
    co = np.empty(2 * count, dtype=np.float32)
    points.foreach_get("co", co)
    keys, values = co[0::2].astype(float), co[1::2].astype(float)
    if (np.diff(keys) <= 0).any():
        return _evaluate(curve, frames)
    if count == len(frames) and np.array_equal(keys, frames):  # one key per frame: ours
        return values
    at = np.searchsorted(keys, frames).clip(0, count - 1)
    if (keys[at] == frames).all():  # every frame a key: any interpolation passes through it
        return values[at]
    codes = np.empty(count, dtype=np.int32)
    points.foreach_get("interpolation", codes)
    inside = (frames > keys[0]) & (frames < keys[-1])
    segment = np.searchsorted(keys, frames[inside], side="right") - 1
    if (codes[segment] != _LINEAR).any():
        return _evaluate(curve, frames)
    return np.interp(frames, keys, values)


def _evaluate(curve: bpy.types.FCurve, frames: np.ndarray) -> np.ndarray:
    """Blender's own reading of a curve numpy cannot interpolate (Bezier keys, modifiers)."""
    return np.array([curve.evaluate(frame) for frame in frames])


def _own_curves(obj: bpy.types.Object) -> dict | None:
    """The bone F-curves by (bone, property, index), or None where anything besides them and
    the pose bones' own rotation and root location moves the bones."""
    data = obj.animation_data
    if data is None or data.action is None or data.drivers or len(data.nla_tracks):
        return None
    if data.action_influence != 1.0 or data.action_blend_type != "REPLACE":
        return None
    if (obj.parent is not None or obj.constraints or obj.data.animation_data is not None
            or obj.data.pose_position != "POSE"):
        return None
    for pbone in obj.pose.bones:
        if pbone.constraints or pbone.rotation_mode != "QUATERNION" or tuple(pbone.scale) != (
                1.0, 1.0, 1.0):
            return None
        if pbone.name != NODES[0] and any(pbone.location):
            return None
    for bone in obj.data.bones:
        if not (bone.use_inherit_rotation and bone.inherit_scale == "FULL"
                and bone.use_local_location):
            return None
    curves = {}
    for curve in compat.fcurves(obj):
        match = CHANNEL.fullmatch(curve.data_path)
        if match is None or curve.mute or (match[2] == "location" and match[1] != NODES[0]):
            return None
        if match[1] not in NODES:
            continue  # a bone outside the tree moves nothing of it
        curves[(match[1], match[2], curve.array_index)] = curve
    return curves


SCREEN_KEY = "arms_animation_screen"  # custom property on an imported model: its lab's axes


def export_c3d(scene: bpy.types.Scene, obj: bpy.types.Object, path: str | Path) -> int:
    """Write the armature's animation to ``path``; returns the number of frames.

    The file's first frame is the scene's first. Its screen axes are the
    recording's for an imported model that still stands in its lab's frame
    (object not turned), else Blender's (+X, +Z up). What Blender shows is the
    joints' positions: the animation written carries no articulations of its own.
    """
    from ..core.pipeline import Animation
    from ..core.writers.c3d import write_animation

    positions_ = sample_positions(scene, obj)
    screen = MODEL_SCREEN
    turned = not np.allclose(np.array(obj.matrix_world)[:3, :3], np.eye(3), atol=1e-9)
    if SCREEN_KEY in obj and not turned:
        screen = tuple(str(axis) for axis in obj[SCREEN_KEY])
    shown = Animation(obj.name, scene_fps(scene), stature_of(obj),
                      np.full((*positions_.shape[:2], 4), np.nan), positions_,
                      rest_offsets(rest_heads(obj)),
                      first_frame=scene.frame_start, screen=screen)
    write_animation(str(path), shown)
    return positions_.shape[0]
