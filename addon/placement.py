"""An imported take in the user's scene: where it stands, which way the views look, the floor.

The armature keeps the lab's coordinates in its own space (its bones match
``arms-animation fit``'s file there); where it stands in the scene is the
object's location alone. In a scene of the user's own (Blender's startup
cube sits at the origin, in most labs' walkway) the take is moved along its
walking direction until the whole walk lies ahead of every renderable object
of the user's. Every view looks at the figure from ahead of the walk or
across it (``VIEWS``, turned to the subject's heading: *front* faces the
subject), so the camera and its rays to the figure stay on that side and
nothing of the user's can come between. The ground is the lab's floor (z = 0
in the armature's space), not a guess under the lowest ankle.
"""

from __future__ import annotations

import math

import bpy
import numpy as np

from ..core.skeleton import INDEX
from .armature import RECORDING_KEY, find_models, is_model, stature_of
from .export import sample_positions
from .stage import REACH, RENDERABLE, STAGE_KEY, build_stage

HEADING_KEY = "arms_animation_heading"  # on a take: radians about Z from +Y to its front
FOLLOW_KEY = "arms_animation_follow"  # on a take: the stage camera follows its pelvis
STAGE_FRAMES = 200  # frames sampled to frame the camera on every model
CLEARANCE = 0.5  # metres between the user's objects and the nearest point of the walk


def heading_of(world: np.ndarray) -> float:
    """Radians about Z from +Y to the subject's mean facing (the hips' left-to-right line
    turned a quarter forward) over ``world`` (F, 15, 3) positions."""
    right = world[:, INDEX["right_hip"]] - world[:, INDEX["left_hip"]]
    right = right[np.isfinite(right).all(axis=1)]
    if not len(right):
        return 0.0
    facing = np.cross((0.0, 0.0, 1.0), right)[:, :2]
    facing = facing / np.maximum(np.linalg.norm(facing, axis=1, keepdims=True), 1e-12)
    mean = facing.mean(axis=0)
    if np.linalg.norm(mean) < 1e-6:
        return 0.0
    return math.atan2(-mean[0], mean[1])


def _ours(obj: bpy.types.Object) -> bool:
    while obj is not None:
        if is_model(obj) or STAGE_KEY in obj:
            return True
        obj = obj.parent
    return False


def users_objects(scene: bpy.types.Scene) -> list[bpy.types.Object]:
    """The renderable objects of the user's (not a model, its figure or markers, or the stage)."""
    return [obj for obj in scene.objects
            if obj.type in RENDERABLE and not obj.hide_render and not _ours(obj)]


def place_take(scene: bpy.types.Scene, model: bpy.types.Object) -> float:
    """Store the take's heading; move it along that heading clear of the user's objects.
    Returns the heading (radians about Z from +Y)."""
    bpy.context.view_layer.update()
    world = _sampled(scene, model)
    heading = heading_of(world)
    model[HEADING_KEY] = heading
    ahead = np.array([-math.sin(heading), math.cos(heading), 0.0])
    users = users_objects(scene)
    if not users:
        return heading
    corners = np.array([np.array(obj.matrix_world) @ (*corner, 1.0) for obj in users
                        for corner in obj.bound_box])[:, :3]
    reach = REACH * stature_of(model)
    points = world[np.isfinite(world).all(axis=2)]
    nearest = float((points @ ahead).min()) - reach
    shift = float((corners @ ahead).max()) + CLEARANCE - nearest
    if shift > 0:
        model.location = np.array(model.location) + shift * ahead
        bpy.context.view_layer.update()
    return heading


def _sampled(scene, model) -> np.ndarray:
    frames = np.unique(np.linspace(scene.frame_start, scene.frame_end, STAGE_FRAMES).round())
    return sample_positions(scene, model, frames)


def frame_models(scene: bpy.types.Scene, view: str | None = None) -> None:
    """Camera, light and ground around every model in the scene, over the scene's frames.

    With an imported take: the views turned to the newest take's heading, the ground at
    the lowest take's lab floor, the camera following the take's pelvis if it asked to.
    """
    models = find_models(scene)
    if not models:
        return
    bpy.context.view_layer.update()  # matrix_world after a move or a turn
    world = np.concatenate([_sampled(scene, model) for model in models], axis=1)
    stature = max(stature_of(model) for model in models)
    takes = [model for model in models if RECORDING_KEY in model]
    if not takes:
        build_stage(scene, world, stature, view)
        return
    floor = min(float((np.array(t.matrix_world) @ (0.0, 0.0, 0.0, 1.0))[2]) for t in takes)
    lead = takes[-1] if bpy.context.view_layer.objects.active not in takes else (
        bpy.context.view_layer.objects.active)
    follow = None
    if lead.get(FOLLOW_KEY):
        frames = np.arange(scene.frame_start, scene.frame_end + 1)
        world = sample_positions(scene, lead, frames)  # the camera frames the lead alone
        follow = (lead, world[:, INDEX["back"]])
    build_stage(scene, world, stature, view, floor=floor,
                heading=float(lead.get(HEADING_KEY, 0.0)), follow=follow)
