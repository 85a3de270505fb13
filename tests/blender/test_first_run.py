"""A new user's first run, in Blender's own startup scene (Cube, Light, Camera).

After Create Model and Animate, the scene camera sees the figure, not the
default cube; nothing of the user's is deleted or moved; the quick preview
render gives the scene its own settings back.
"""

from __future__ import annotations

import numpy as np
import pytest

bpy = pytest.importorskip("bpy", reason="bpy is not installed")

from arms_animation.addon.options import VIEWS, enum_id  # noqa: E402
from arms_animation.core.skeleton import NODES  # noqa: E402

WIDTH, HEIGHT = 320, 240


def users_things(scene):
    return sorted((o.name, o.type, tuple(round(v, 6) for v in o.matrix_world.translation),
                   o.hide_render) for o in scene.objects if not o.name.startswith("Arms"))


def joints(scene, model) -> np.ndarray:
    """(15, 3) world positions of the bone heads at the current frame."""
    world = np.array(model.matrix_world)
    heads = np.array([model.pose.bones[name].head for name in NODES])
    return heads @ world[:3, :3].T + world[:3, 3]


def first_hits(scene, points: np.ndarray) -> set[str]:
    """The name of the first object each ray from the scene camera to a point meets."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    origin = np.array(scene.camera.matrix_world.translation)
    names = set()
    for point in points:
        direction = point - origin
        hit, *_, obj, _ = scene.ray_cast(depsgraph, origin.tolist(), direction.tolist(),
                                         distance=float(np.linalg.norm(direction)) + 1.0)
        names.add(obj.original.name if hit else "nothing")
    return names


def test_the_startup_scene_keeps_its_objects_and_the_camera_sees_the_figure(startup):
    from arms_animation.addon.armature import find_model
    from arms_animation.addon.figure import FIGURE_NAME

    scene = startup
    before = users_things(scene)
    assert {"Cube", "Light", "Camera"} <= {o.name for o in scene.objects}
    assert bpy.ops.arms_animation.create_model(stature=1.75) == {"FINISHED"}
    assert bpy.ops.arms_animation.animate(motion="BENDING") == {"FINISHED"}
    assert users_things(scene) == before  # nothing deleted, moved or hidden
    model = find_model(scene)
    assert scene.camera.name.startswith("Arms Animation")
    for view in VIEWS:
        scene.arms_animation.view = enum_id(view)
        assert bpy.ops.arms_animation.aim_camera() == {"FINISHED"}
        for frame in (1, 67, 125):
            scene.frame_set(frame)
            assert first_hits(scene, joints(scene, model)) == {FIGURE_NAME}, (view, frame)


def test_blenders_own_render_of_the_startup_scene_shows_both_colours(startup, tmp_path):
    """F12 as the scene stands (Workbench here for speed): blue left and orange right arms."""
    from bpy_extras.object_utils import world_to_camera_view

    from arms_animation.addon.armature import find_model

    scene = startup
    bpy.ops.arms_animation.create_model(stature=1.75)
    bpy.ops.arms_animation.animate(motion="LIFTING")
    scene.frame_set(125)
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.render.resolution_x, scene.render.resolution_y = WIDTH, HEIGHT
    scene.render.resolution_percentage = 100
    scene.render.filepath = str(tmp_path / "f12.png")
    bpy.ops.render.render(write_still=True)
    image = load_png(tmp_path / "f12.png")
    blue = image[..., 2] - image[..., 0] > 0.25
    orange = image[..., 0] - image[..., 2] > 0.25
    model = find_model(scene)
    heads = joints(scene, model)
    for name, mask in (("left_wrist", blue), ("right_wrist", orange),
                       ("left_knee", blue), ("right_knee", orange)):
        x, y, _ = world_to_camera_view(scene, scene.camera, _vector(heads[NODES.index(name)]))
        row, column = int(round((1 - y) * HEIGHT)), int(round(x * WIDTH))
        assert mask[max(0, row - 4): row + 5, max(0, column - 4): column + 5].any(), name


def test_the_quick_preview_gives_the_scene_its_settings_back(startup, tmp_path):
    scene = startup
    bpy.ops.arms_animation.create_model(stature=1.75)
    own = (scene.render.engine, scene.render.resolution_x, scene.render.resolution_y,
           scene.view_settings.view_transform)
    camera = np.array(scene.camera.matrix_world)
    scene.render.filepath = str(tmp_path / "quick_")
    assert bpy.ops.arms_animation.render() == {"FINISHED"}
    (path,) = tmp_path.iterdir()
    image = bpy.data.images.load(str(path))
    assert tuple(image.size) == (640, 480)
    bpy.data.images.remove(image)
    assert (scene.render.engine, scene.render.resolution_x, scene.render.resolution_y,
            scene.view_settings.view_transform) == own
    assert np.allclose(np.array(scene.camera.matrix_world), camera)


def test_the_model_stands_at_the_cursor_when_nothing_is_in_the_way(startup):
    from arms_animation.addon.armature import find_model

    scene = startup
    bpy.data.objects.remove(bpy.data.objects["Cube"])
    scene.cursor.location = (1.0, 2.0, 0.5)
    bpy.ops.arms_animation.create_model(stature=1.75)
    assert tuple(find_model(scene).location) == pytest.approx((1.0, 2.0, 0.5))


def _vector(point):
    from mathutils import Vector

    return Vector(point.tolist())


def load_png(path) -> np.ndarray:
    """(height, width, 4) floats, top row first."""
    image = bpy.data.images.load(str(path))
    try:
        width, height = image.size
        pixels = np.empty(width * height * 4, dtype=np.float32)
        image.pixels.foreach_get(pixels)
    finally:
        bpy.data.images.remove(image)
    return pixels.reshape(height, width, 4)[::-1]


def test_aim_camera_moves_the_camera_to_the_panels_view(startup):
    scene = startup
    bpy.ops.arms_animation.create_model(stature=1.75)
    seen = {}
    for view in ("FRONT", "SIDE", "TOP"):
        scene.arms_animation.view = view
        assert bpy.ops.arms_animation.aim_camera() == {"FINISHED"}
        seen[view] = tuple(round(v, 3) for v in scene.camera.matrix_world.col[2][:3])
    assert len(set(seen.values())) == 3  # three different looking directions
    assert seen["TOP"][2] > 0.9  # from above, the camera's backward axis points up
