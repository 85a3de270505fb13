"""A headless Workbench render shows the figure, and the arms where they moved."""

from __future__ import annotations

import numpy as np
import pytest

bpy = pytest.importorskip("bpy", reason="bpy is not installed")

from arms_animation.core.skeleton import NODES  # noqa: E402

WIDTH, HEIGHT = 320, 240


def load_png(path) -> np.ndarray:
    """(height, width, 4) floats, top row first."""
    image = bpy.data.images.load(str(path))
    try:
        pixels = np.empty(WIDTH * HEIGHT * 4, dtype=np.float32)
        assert tuple(image.size) == (WIDTH, HEIGHT)
        image.pixels.foreach_get(pixels)
    finally:
        bpy.data.images.remove(image)
    return pixels.reshape(HEIGHT, WIDTH, 4)[::-1]


def pixel(scene, point) -> tuple[int, int]:
    """Row and column of a world point in the scene camera's image."""
    from bpy_extras.object_utils import world_to_camera_view
    from mathutils import Vector

    x, y, _ = world_to_camera_view(scene, scene.camera, Vector(point))
    return int(round((1 - y) * HEIGHT)), int(round(x * WIDTH))


@pytest.fixture
def frames(model, tmp_path):
    from arms_animation.addon.render import configure, render_frames

    scene = bpy.context.scene
    bpy.ops.arms_animation.animate(motion="BENDING")
    configure(scene, "WORKBENCH", (WIDTH, HEIGHT))
    paths = render_frames(scene, (1, 67), tmp_path, "bending")
    assert [p.name for p in paths] == ["bending_0001.png", "bending_0067.png"]
    return scene, load_png(paths[0]), load_png(paths[1])


def near(mask: np.ndarray, row: int, column: int, radius: int = 5) -> int:
    return int(mask[max(0, row - radius): row + radius + 1,
                    max(0, column - radius): column + radius + 1].sum())


def test_the_figure_stands_out_and_the_arms_move(frames):
    from arms_animation.core.pipeline import build

    scene, first, flexed = frames
    figure = (flexed[..., 0] - flexed[..., 2]) > 0.25  # the figure is orange
    assert figure.sum() > 300
    background = flexed[2, 2, :3]  # a corner: the world colour, above the ground
    contrast = np.abs(flexed[figure][:, :3] - background).max(axis=1)
    assert contrast.min() > 0.1 and np.median(contrast) > 0.3
    positions = build("bending").positions
    moved = np.abs(flexed - first)[..., :3].max(axis=2) > 0.1
    assert moved.sum() > 50
    for frame in (0, 66):
        for name in ("left_wrist", "right_wrist"):
            assert near(moved, *pixel(scene, positions[frame, NODES.index(name)])) > 0
    for name in ("left_ankle", "right_ankle", "left_knee", "right_hip"):
        assert near(moved, *pixel(scene, positions[0, NODES.index(name)])) == 0


def test_the_render_operator_writes_the_frame_or_the_animation(model, tmp_path):
    scene = bpy.context.scene
    motion = tmp_path / "short.toml"
    motion.write_text('name = "short"\nfps = 25\nframes = 3\n')
    bpy.ops.arms_animation.animate(motion="FILE", filepath=str(motion))
    from arms_animation.addon.render import configure

    configure(scene, "WORKBENCH", (32, 24))
    scene.render.filepath = str(tmp_path / "out" / "take_")
    scene.frame_set(2)
    assert bpy.ops.arms_animation.render() == {"FINISHED"}
    assert [p.name for p in (tmp_path / "out").iterdir()] == ["take_0002.png"]
    assert bpy.ops.arms_animation.render(animation=True) == {"FINISHED"}
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [
        "take_0001.png", "take_0002.png", "take_0003.png"]
    blocker = tmp_path / "blocker"
    blocker.write_text("")
    scene.render.filepath = str(blocker / "take_")
    with pytest.raises(RuntimeError, match="not a directory"):
        bpy.ops.arms_animation.render()
