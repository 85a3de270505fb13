"""An imported Plug-in Gait trial's feet, hands and head turn as the subject's did."""

from __future__ import annotations

import numpy as np
import pytest

bpy = pytest.importorskip("bpy", reason="bpy is not installed")

from folders import SAMPLES  # noqa: E402

from arms_animation.core.c3d import read_c3d  # noqa: E402
from arms_animation.core.plugin_gait.measurements import subject_measurements  # noqa: E402
from arms_animation.core.plugin_gait.model import pig_segments, recording_markers  # noqa: E402

PIG = SAMPLES / "PiG_Motion-FlatFoot-Full.c3d"
BONES = {"left_ankle": ("left", "foot"), "right_ankle": ("right", "foot"),
         "left_wrist": ("left", "hand"), "right_wrist": ("right", "hand"),
         "head": (None, "head")}


def _spread(directions: np.ndarray) -> float:
    """The largest angle (degrees) of unit vectors ``(n, 3)`` from their mean direction."""
    mean = directions.mean(axis=0)
    mean /= np.linalg.norm(mean)
    return float(np.degrees(np.arccos(np.clip(directions @ mean, -1.0, 1.0))).max())


def test_feet_hands_and_head_bones_turn_with_the_plug_in_gait_frames(scene):
    assert bpy.ops.arms_animation.import_recording(filepath=str(PIG)) == {"FINISHED"}
    model = bpy.context.view_layer.objects.active
    recording = read_c3d(str(PIG))
    segments = pig_segments(recording_markers(recording), subject_measurements(recording))
    world = np.array(model.matrix_world)[:3, :3]  # the lab's axes as the take is placed
    seen = {bone: [] for bone in BONES}
    across = {bone: [] for bone in BONES}
    foot_in_shank = []
    for frame in range(recording.frames):
        scene.frame_set(recording.first_frame + frame)
        for bone, (side, name) in BONES.items():
            segment = segments.head if side is None else getattr(segments.side(side), name)
            axes = segment.frame[frame]
            if not np.isfinite(axes).all():
                continue
            pose = world @ np.array(model.pose.bones[bone].matrix)[:3, :3]
            lab = world @ axes
            seen[bone].append(lab.T @ pose[:, 1])  # the bone's direction, in the frame's axes
            across[bone].append(lab.T @ pose[:, 0])  # and its roll
        shank = np.array(model.pose.bones["left_knee"].matrix)[:3, :3]
        foot_in_shank.append(shank.T @ np.array(model.pose.bones["left_ankle"].matrix)[:3, 1])
    for bone in BONES:
        assert len(seen[bone]) >= 280, bone
        assert _spread(np.array(seen[bone])) < 0.5, bone
        assert _spread(np.array(across[bone])) < 0.5, bone
    # and the foot moves against the shank: the ankle bone's direction in the knee bone's axes
    assert _spread(np.array(foot_in_shank)) > 10.0
