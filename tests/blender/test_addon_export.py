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
