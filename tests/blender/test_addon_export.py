"""C3D from Blender against the core's C3D, before and after a key is edited."""

from __future__ import annotations

import numpy as np
import pytest

bpy = pytest.importorskip("bpy", reason="bpy is not installed")
ezc3d = pytest.importorskip("ezc3d")

from arms_animation.addon import compat  # noqa: E402
from arms_animation.core.c3d import write_c3d  # noqa: E402
from arms_animation.core.pipeline import build  # noqa: E402
from arms_animation.core.skeleton import LABELS, NODES  # noqa: E402


def read_points(path) -> tuple[np.ndarray, float, list[str]]:
    """(F, 15, 3) millimetres, the rate and the labels of a C3D file."""
    c3d = ezc3d.c3d(str(path))
    points = np.transpose(c3d["data"]["points"][:3], (2, 1, 0))
    rate = float(c3d["parameters"]["POINT"]["RATE"]["value"][0])
    return points, rate, list(c3d["parameters"]["POINT"]["LABELS"]["value"])


@pytest.mark.parametrize("motion", ["bending", "lifting"])
def test_blender_export_matches_the_core_file(model, tmp_path, motion):
    assert bpy.ops.arms_animation.animate(motion=motion.upper()) == {"FINISHED"}
    animation = build(motion)
    write_c3d(tmp_path / "core.c3d", animation.positions, animation.fps)
    result = bpy.ops.arms_animation.export_c3d(filepath=str(tmp_path / "blender.c3d"))
    assert result == {"FINISHED"}
    core, core_rate, core_labels = read_points(tmp_path / "core.c3d")
    ours, rate, labels = read_points(tmp_path / "blender.c3d")
    assert ours.shape == core.shape == (125, 15, 3)
    assert rate == core_rate == 25.0
    assert labels == core_labels == list(LABELS)
    assert np.abs(ours - core).max() < 0.01  # millimetres


def test_an_edited_key_shows_up_there_and_nowhere_else(model, tmp_path):
    bpy.ops.arms_animation.animate(motion="BENDING")
    bpy.ops.arms_animation.export_c3d(filepath=str(tmp_path / "before.c3d"))
    bone, frame = "left_shoulder", 40
    curve = next(c for c in compat.fcurves(model)
                 if c.data_path == f'pose.bones["{bone}"].rotation_quaternion'
                 and c.array_index == 1)
    key = curve.keyframe_points[frame - 1]
    assert key.co[0] == frame
    key.co = (frame, key.co[1] + 0.3)
    curve.update()
    bpy.ops.arms_animation.export_c3d(filepath=str(tmp_path / "after.c3d"))
    before, _, _ = read_points(tmp_path / "before.c3d")
    after, _, _ = read_points(tmp_path / "after.c3d")
    moved = np.abs(after - before).max(axis=2) > 0.01
    expected = np.zeros_like(moved)
    for name in ("left_elbow", "left_wrist"):  # the shoulder's descendants
        expected[frame - 1, NODES.index(name)] = True
    assert np.array_equal(moved, expected)
    assert np.abs(after - before).max() > 10.0  # millimetres: a visible change


def _export(tmp_path, name: str) -> np.ndarray:
    path = tmp_path / f"{name}.c3d"
    assert bpy.ops.arms_animation.export_c3d(filepath=str(path)) == {"FINISHED"}
    return read_points(path)[0]


def test_a_rig_blender_must_evaluate_gives_the_same_file(model, tmp_path):
    """A muted constraint changes no pose but sends the export through ``frame_set``."""
    bpy.ops.arms_animation.animate(motion="LIFTING")
    direct = _export(tmp_path, "direct")
    constraint = model.pose.bones["right_wrist"].constraints.new("LIMIT_ROTATION")
    constraint.mute = True
    evaluated = _export(tmp_path, "evaluated")
    assert np.abs(direct - evaluated).max() < 1e-3  # millimetres: 1e-6 m


def test_a_constraint_reaches_the_file(model, tmp_path):
    """The left elbow held straight: the left wrist stays an arm's length from the shoulder."""
    bpy.ops.arms_animation.animate(motion="BENDING")
    free = _export(tmp_path, "free")
    shoulder, wrist = NODES.index("left_shoulder"), NODES.index("left_wrist")
    reach = np.linalg.norm(free[:, wrist] - free[:, shoulder], axis=1)
    constraint = model.pose.bones["left_elbow"].constraints.new("LIMIT_ROTATION")
    constraint.use_limit_x = constraint.use_limit_y = constraint.use_limit_z = True
    constraint.owner_space = "LOCAL"
    held = _export(tmp_path, "held")
    arm = np.linalg.norm(held[:, wrist] - held[:, shoulder], axis=1)
    straight = np.linalg.norm(free[0, wrist] - free[0, shoulder])
    assert reach.min() < straight - 100  # the free elbow bends (millimetres)
    assert np.abs(arm - straight).max() < 0.01


def _heads_by_frame_set(scene, model) -> np.ndarray:
    """Millimetres, as Blender shows them frame by frame."""
    out = []
    for frame in range(scene.frame_start, scene.frame_end + 1):
        scene.frame_set(frame)
        out.append([np.array(model.matrix_world @ model.pose.bones[name].head)
                    for name in NODES])
    return 1000 * np.array(out)


def test_a_bezier_key_made_in_blender_reaches_the_file(model, tmp_path):
    """Keys 51-69 of the right elbow deleted, key 50 made Bezier: Blender's curve, not a line."""
    bpy.ops.arms_animation.animate(motion="BENDING")
    scene = bpy.context.scene
    curves = [c for c in compat.fcurves(model)
              if c.data_path == 'pose.bones["right_elbow"].rotation_quaternion']

    def edit(interpolation: str) -> None:
        for curve in curves:
            points = curve.keyframe_points
            while len(points) > 106 and points[50].co[0] < 70:
                points.remove(points[50])
            points[49].interpolation = interpolation
            curve.update()

    edit("BEZIER")
    ours = _export(tmp_path, "ours")
    expected = _heads_by_frame_set(scene, model)
    edit("LINEAR")
    linear = _heads_by_frame_set(scene, model)
    wrist = NODES.index("right_wrist")
    assert np.abs(expected[50:69, wrist] - linear[50:69, wrist]).max() > 1.0  # millimetres
    assert np.abs(ours - expected).max() < 1e-2


def test_a_driver_reaches_the_file(model, tmp_path):
    """A driver on the right elbow overrides its keys: the file follows the driver."""
    bpy.ops.arms_animation.animate(motion="BENDING")
    scene = bpy.context.scene
    keyed = _export(tmp_path, "keyed")
    bone = model.pose.bones["right_elbow"]
    for channel, value in enumerate(("1.0", "0.0", "0.0", "0.0")):  # the elbow held straight
        driver = bone.driver_add("rotation_quaternion", channel).driver
        driver.type, driver.expression = "SCRIPTED", value
    driven = _export(tmp_path, "driven")
    expected = _heads_by_frame_set(scene, model)
    wrist = NODES.index("right_wrist")
    assert np.abs(keyed[:, wrist] - expected[:, wrist]).max() > 100  # millimetres
    assert np.abs(driven - expected).max() < 1e-2
