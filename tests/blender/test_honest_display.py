"""What a take did not measure is not shown as measured: never-measured segments are not
drawn, held poses are marked on the timeline, frames out of view can be trimmed."""

from __future__ import annotations

import numpy as np
import pytest

bpy = pytest.importorskip("bpy", reason="bpy is not installed")

from folders import SAMPLES  # noqa: E402

from arms_animation.core.c3d import read_c3d  # noqa: E402
from arms_animation.core.fit import fit  # noqa: E402
from arms_animation.core.skeleton import NODES  # noqa: E402

LEGS_ONLY = SAMPLES / "FunctionalLHip.c3d"  # hips and legs: no neck, head or arms
GAIT = SAMPLES / "Gait.c3d"  # the subject walks in and out of view; no head markers


def import_take(path, **options):
    from arms_animation.addon.figure import find_figure

    assert bpy.ops.arms_animation.import_recording(filepath=str(path), **options) == {
        "FINISHED"}
    take = bpy.context.view_layer.objects.active
    return take, find_figure(take)[0]


def drawn_joints(figure) -> set[str]:
    """The bones some vertex of the figure follows."""
    names = {group.index: group.name for group in figure.vertex_groups}
    return {names[g.group] for v in figure.data.vertices for g in v.groups if g.weight > 0}


def test_segments_never_measured_are_not_drawn(scene):
    valid = fit(read_c3d(str(LEGS_ONLY))).animation.valid
    measured = {n for n, seen in zip(NODES, valid.any(axis=0), strict=True) if seen}
    assert "left_elbow" not in measured and "left_knee" in measured  # legs only
    _, figure = import_take(LEGS_ONLY)
    drawn = drawn_joints(figure)
    assert drawn and drawn <= measured  # nothing of the arms, neck or head
    assert {"left_knee", "right_ankle", "back"} <= drawn
    _, figure = import_take(GAIT)
    assert "head" not in drawn_joints(figure)  # Gait.c3d never measures the head
    assert "left_wrist" in drawn_joints(figure)


def test_frames_out_of_view_are_marked_and_trimmed_on_request(scene):
    animation = fit(read_c3d(str(GAIT))).animation
    seen = np.flatnonzero(animation.valid.any(axis=1)) + animation.first_frame
    assert seen[0] > animation.first_frame and seen[-1] < animation.first_frame + 486
    import_take(GAIT)
    assert (scene.frame_start, scene.frame_end) == (1, 487)  # without trim: every frame
    markers = {m.frame: m.name for m in scene.timeline_markers}
    assert markers[animation.first_frame].endswith("out of view")
    assert markers[int(seen[0])].endswith("measured") or "held" in markers[int(seen[0])]
    assert markers[int(seen[-1]) + 1].endswith("out of view")
    import_take(GAIT, trim=True)
    assert (scene.frame_start, scene.frame_end) == (int(seen[0]), int(seen[-1]))


def test_a_joint_left_out_for_a_while_is_marked_held_there(scene):
    import dataclasses

    from arms_animation.addon.held import mark_held
    from arms_animation.addon.recording import add_recording_model
    from arms_animation.core.pipeline import build

    base = build("lifting")
    valid = np.ones((base.frames, 15), dtype=bool)
    valid[30:40, NODES.index("left_elbow")] = False
    valid[30:40, NODES.index("left_wrist")] = False
    animation = dataclasses.replace(base, valid=valid, first_frame=10)
    model = add_recording_model(scene, animation, {}, "gap", "gap.c3d")
    assert mark_held(scene, model, animation) == 2
    names = {m.frame: m.name for m in scene.timeline_markers}
    assert names == {40: "Arms Animation: gap: held LEJC LWJC", 50: "Arms Animation: gap: measured"}


def test_every_pose_keyed_where_joints_were_left_out_is_a_rotation(scene):
    """Gait.c3d leaves every joint out for hundreds of frames: the keys there hold poses,
    each a unit quaternion (a zero one would make the bone vanish)."""
    from arms_animation.addon import compat

    take, _ = import_take(GAIT)
    channels = {}
    for curve in compat.fcurves(take):
        if curve.data_path.endswith("rotation_quaternion"):
            co = np.empty(2 * len(curve.keyframe_points), dtype=np.float32)
            curve.keyframe_points.foreach_get("co", co)
            channels.setdefault(curve.data_path, [None] * 4)[curve.array_index] = co[1::2]
    assert len(channels) == len(NODES)
    for path, values in channels.items():
        norm = np.linalg.norm(np.array(values), axis=0)
        assert np.allclose(norm, 1.0, atol=1e-5), path
