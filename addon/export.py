"""C3D from the armature as Blender plays it, so keys edited in Blender reach the file."""

from __future__ import annotations

from pathlib import Path

import bpy
import numpy as np

from ..core.errors import ArmsAnimationError
from ..core.skeleton import NODES
from .keying import scene_fps


def sample_positions(scene: bpy.types.Scene, obj: bpy.types.Object) -> np.ndarray:
    """(F, 15, 3) world positions of the pose bones' heads over the scene's frame range."""
    frames = range(scene.frame_start, scene.frame_end + 1)
    order = [obj.pose.bones.find(name) for name in NODES]
    if -1 in order:
        missing = NODES[order.index(-1)]
        raise ArmsAnimationError(f"the model has no bone {missing!r}: create the model again")
    heads = np.empty(len(obj.pose.bones) * 3, dtype=np.float32)
    out = np.empty((len(frames), len(NODES), 3))
    current = scene.frame_current
    try:
        for k, frame in enumerate(frames):
            scene.frame_set(frame)
            world = np.array(obj.matrix_world)
            obj.pose.bones.foreach_get("head", heads)
            local = heads.reshape(-1, 3)[order].astype(float)
            out[k] = local @ world[:3, :3].T + world[:3, 3]
    finally:
        scene.frame_set(current)
    return out


def export_c3d(scene: bpy.types.Scene, obj: bpy.types.Object, path: str | Path) -> int:
    """Write the armature's animation to ``path``; returns the number of frames."""
    from ..core.c3d import write_c3d

    positions = sample_positions(scene, obj)
    write_c3d(str(path), positions, scene_fps(scene))
    return positions.shape[0]
