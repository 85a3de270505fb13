"""An imported take in Blender's own startup scene (Cube, Light, Camera), as Create Model is:
the cube never hides the figure from the scene camera, the figure fills a fair part of the
frame, the floor is the lab's, views are the subject's, a camera can follow the subject."""

from __future__ import annotations

import math

import numpy as np
import pytest

bpy = pytest.importorskip("bpy", reason="bpy is not installed")

from folders import SAMPLES  # noqa: E402
from test_first_run import first_hits, joints, users_things  # noqa: E402

from arms_animation.addon.options import VIEWS, enum_id  # noqa: E402
from arms_animation.core.skeleton import INDEX  # noqa: E402

PIG = SAMPLES / "PiG_Motion-FlatFoot-Full.c3d"


def import_take(**options):
    options.setdefault("filepath", str(PIG))
    assert bpy.ops.arms_animation.import_recording(**options) == {"FINISHED"}
    from arms_animation.addon.figure import find_figure

    take = bpy.context.view_layer.objects.active
    return take, find_figure(take)[0]


def coverage(scene, figure, tmp_path, frame: int) -> float:
    """The share of the scene camera's frame the figure covers in Workbench's render, with
    everything else hidden (background black)."""
    from arms_animation.addon.render import configure, preview, render_still

    hidden = [o for o in scene.objects if o is not figure and not o.hide_render]
    for obj in hidden:
        obj.hide_render = True
    world = scene.world.color[:]
    scene.world.color = (0.0, 0.0, 0.0)
    try:
        with preview(scene):
            configure(scene, "WORKBENCH", (160, 120))
            path = render_still(scene, frame, tmp_path / f"cover_{frame}.png")
    finally:
        for obj in hidden:
            obj.hide_render = False
        scene.world.color = world
    image = bpy.data.images.load(str(path))
    pixels = np.empty(160 * 120 * 4, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    bpy.data.images.remove(image)
    return float((pixels.reshape(-1, 4)[:, :3].max(axis=1) > 0.1).mean())


def test_the_cube_hides_nothing_of_the_take_from_any_view(startup, tmp_path):
    scene = startup
    before = users_things(scene)
    take, figure = import_take()
    assert users_things(scene) == before  # the user's objects are where they were
    first, last = scene.frame_start, scene.frame_end
    for view in VIEWS:
        scene.arms_animation.view = enum_id(view)
        assert bpy.ops.arms_animation.aim_camera() == {"FINISHED"}
        for frame in (first, (first + last) // 2, last):
            scene.frame_set(frame)
            assert first_hits(scene, joints(scene, take)) == {figure.name}, (view, frame)
        assert coverage(scene, figure, tmp_path, (first + last) // 2) >= 0.005, view


def test_the_take_keeps_the_labs_coordinates_in_its_own_space(startup):
    from arms_animation.addon.export import sample_positions
    from arms_animation.addon.recording import report_of
    from arms_animation.core.c3d import read_c3d
    from arms_animation.core.fit import fit

    scene = startup
    take, _ = import_take()
    assert report_of(take) is not None
    fitted = fit(read_c3d(str(PIG))).animation.positions
    world = np.array(take.matrix_world)
    assert np.allclose(world[:3, :3], np.eye(3))  # moved, never turned or scaled
    local = sample_positions(scene, take) - world[:3, 3]
    valid = np.isfinite(fitted)
    assert np.abs(local - fitted)[valid].max() < 1e-4
    ground = next(o for o in scene.objects if o.get("arms_animation_stage") == "ground")
    assert ground.location.z == pytest.approx(world[2, 3])  # the lab's floor, z = 0


def test_views_are_the_subjects_front_is_facing_it(startup):
    from arms_animation.addon.export import sample_positions

    scene = startup
    take, _ = import_take()
    root = sample_positions(scene, take)[:, INDEX["back"]]
    walk = (root[-1] - root[0])[:2]
    walk /= np.linalg.norm(walk)
    scene.arms_animation.view = "FRONT"
    bpy.ops.arms_animation.aim_camera()
    backward = np.array(scene.camera.matrix_world.col[2][:2])  # toward the camera
    assert backward @ walk / np.linalg.norm(backward) > 0.95  # ahead of the walker
    scene.arms_animation.view = "SIDE"
    bpy.ops.arms_animation.aim_camera()
    backward = np.array(scene.camera.matrix_world.col[2][:2])
    assert abs(backward @ walk) / np.linalg.norm(backward) < 0.2  # across the walk


def test_a_camera_that_follows_the_pelvis_looking_the_same_way(startup, tmp_path):
    from arms_animation.addon.export import sample_positions

    scene = startup
    take, figure = import_take(follow_camera=True)
    root = sample_positions(scene, take)[:, INDEX["back"]]
    seen = []
    for frame in (scene.frame_start, scene.frame_end):
        scene.frame_set(frame)
        camera = scene.camera.matrix_world
        seen.append((np.array(camera.translation), np.array(camera.to_3x3())))
        assert first_hits(scene, joints(scene, take)) == {figure.name}
    (start, turn0), (end, turn1) = seen
    assert np.allclose(turn0, turn1)  # the lab's view direction kept
    assert np.allclose((end - start)[:2], (root[-1] - root[0])[:2], atol=1e-4)
    assert end[2] == pytest.approx(start[2])
    assert coverage(scene, figure, tmp_path, scene.frame_end) > 0.02
    assert math.isclose(scene.camera.location.z, start[2], abs_tol=1e-6)


def _lowest_vertex(scene, take, figure) -> float:
    """The figure's lowest vertex over the take, metres above the lab's floor."""
    floor = np.array(take.matrix_world)[2, 3]
    lowest = np.inf
    for frame in range(scene.frame_start, scene.frame_end + 1):
        scene.frame_set(frame)
        evaluated = figure.evaluated_get(bpy.context.evaluated_depsgraph_get())
        mesh = evaluated.to_mesh()
        co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
        mesh.vertices.foreach_get("co", co)
        world = np.array(evaluated.matrix_world)
        lowest = min(lowest, float((co.reshape(-1, 3) @ world[:3, :3].T)[:, 2].min()
                                   + world[2, 3] - floor))
        evaluated.to_mesh_clear()
    return lowest


def test_no_vertex_of_a_levelled_figure_sinks_below_the_labs_floor(startup, tmp_path):
    """Feet no marker measures are levelled, reaching down to the floor from the subject's own
    lowest ankle: in no frame of the walk is a vertex more than 5 mm below z = 0 (the ankle
    moves no joint). The walk without its toe markers (renamed), so no foot is measured."""
    import ezc3d

    c3d = ezc3d.c3d(str(PIG))
    labels = c3d["parameters"]["POINT"]["LABELS"]["value"]
    renamed = [label + "_OFF" if label in ("LTOE", "RTOE") else label for label in labels]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = renamed
    c3d.write(str(tmp_path / "no-toes.c3d"))
    take, figure = import_take(filepath=str(tmp_path / "no-toes.c3d"))
    from arms_animation.addon.recording import report_of

    leaves = report_of(take)["leaves"]
    assert leaves["LAJC"]["source"] is None and leaves["RAJC"]["source"] is None
    assert -0.005 < _lowest_vertex(startup, take, figure) < 0.02  # on the floor, not floating


def test_measured_feet_stay_near_the_labs_floor(startup):
    """Feet turned with Plug-in Gait's feet reach the floor too: the box is rigid about the
    ankle where the subject's foot bends at its toes at push-off, so its toe dips a few
    centimetres there (30 mm on this walk), and never floats."""
    take, figure = import_take()
    assert -0.035 < _lowest_vertex(startup, take, figure) < 0.02
