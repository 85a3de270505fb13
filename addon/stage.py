"""Camera, light, ground and world, so a render shows the figure with no manual step.

In a scene of the user's own (Blender's startup scene: a cube at the 3D
cursor) the model stands at the 3D cursor, moved along +X, the model's right,
just past every renderable object that reaches that far; the add-on's camera
becomes the scene camera and always looks from the +X side of the figure's
left edge (``VIEWS``), so nothing of the user's, all of it on the -X side, can
stand between the camera and the figure. Nothing of the user's is deleted or
changed except ``scene.camera``; a scene without a world gets a dark one.
An imported take is placed by ``placement`` instead: views turned to the
subject's heading, the ground at the lab's floor, the camera following the
subject's pelvis on request.
"""

from __future__ import annotations

import math

import bpy
import numpy as np
from mathutils import Matrix, Vector

from ..core.anthropometry import ANKLE_HEIGHT
from . import compat
from .figure import HAND, material
from .options import DEFAULT_VIEW, VIEWS, view_word

STAGE_KEY = "arms_animation_stage"  # custom property: camera, light or ground
BACKGROUND = (0.01, 0.012, 0.02)
GROUND_COLOUR = (0.35, 0.36, 0.38, 1.0)
BOX_KEY = "arms_animation_box"  # on the camera: the box it frames, low then high
VIEW_KEY = "arms_animation_view"  # on the camera: the name of its view
HEADING_KEY = "arms_animation_heading"  # on the camera: radians about Z from +Y to the front
FOLLOW_NAME = "Arms Animation Follow"  # the camera's constraint that follows a take's pelvis
# How far a limb can reach from the root sideways, as a fraction of stature (half the
# shoulder width, arm, forearm and hand: 0.13 + 0.186 + 0.146 + 0.108), with a margin.
REACH = 0.65
RENDERABLE = {"MESH", "CURVE", "CURVES", "SURFACE", "META", "FONT", "VOLUME", "POINTCLOUD",
              "GPENCIL", "GREASEPENCIL"}


def _stage_object(scene: bpy.types.Scene, role: str, make) -> bpy.types.Object:
    for obj in scene.objects:
        if obj.get(STAGE_KEY) == role:
            return obj
    obj = bpy.data.objects.new(f"Arms Animation {role.title()}", make())
    obj[STAGE_KEY] = role
    scene.collection.objects.link(obj)
    return obj


def stage_objects(scene: bpy.types.Scene) -> list[bpy.types.Object]:
    return [obj for obj in scene.objects if STAGE_KEY in obj]


def place_model(scene: bpy.types.Scene, model: bpy.types.Object, stature: float) -> None:
    """Stand ``model`` at the 3D cursor, moved along +X clear of the user's renderable objects."""
    ours = {model, *model.children}
    x = [corner[0] for obj in scene.objects
         if obj.type in RENDERABLE and obj not in ours and STAGE_KEY not in obj
         and not obj.hide_render
         for corner in (obj.matrix_world @ Vector(c) for c in obj.bound_box)]
    cursor = scene.cursor.location
    clear = max(x) + REACH * stature if x else cursor.x
    model.location = (max(cursor.x, clear), cursor.y, cursor.z)
    model.rotation_mode = "QUATERNION"
    model.rotation_quaternion = (1.0, 0.0, 0.0, 0.0)
    model.scale = (1.0, 1.0, 1.0)


def world_positions(model: bpy.types.Object, positions: np.ndarray) -> np.ndarray:
    """(..., 3) positions in the armature's space to world coordinates."""
    world = np.array(model.matrix_world)
    return positions @ world[:3, :3].T + world[:3, 3]


def build_stage(scene: bpy.types.Scene, positions: np.ndarray, stature: float,
                view: str | None = None, *, floor: float | None = None, heading: float = 0.0,
                follow: tuple[bpy.types.Object, np.ndarray] | None = None) -> None:
    """Frame the camera on every frame of ``positions`` (F, 15, 3) world metres; light, ground.

    ``view`` is a name of ``VIEWS``; None keeps the camera's view (three-quarter at first).
    ``heading`` turns the views about Z (radians from +Y to the figure's front: a take's
    walking direction). ``floor``: the ground's height (a lab's z = 0), else under the lowest
    ankle. ``follow`` (model, its root's world path (F, 3)): the camera follows the root
    over the ground, looking the same way, framing the figure about it instead of the walkway.
    """
    low, high = _box(positions, stature)
    camera = _stage_object(scene, "camera", lambda: bpy.data.cameras.new("Arms Animation Camera"))
    scene.camera = camera
    _follow(camera, None if follow is None else follow[0])
    if follow is not None:  # the figure's box about its root's path over the ground
        path = np.asarray(follow[1], dtype=float) * (1.0, 1.0, 0.0)
        low, high = _box(positions - path[:, None], stature)
    camera[BOX_KEY] = [*low.tolist(), *high.tolist()]
    camera[VIEW_KEY] = check_view(view or camera.get(VIEW_KEY, DEFAULT_VIEW))
    camera[HEADING_KEY] = float(heading)
    frame_camera(scene, camera, low, high, camera[VIEW_KEY], heading=float(heading))
    low, high = _box(positions, stature)
    sun = _stage_object(scene, "light", lambda: bpy.data.lights.new("Arms Animation Light", "SUN"))
    sun.data.energy = 3.0
    sun.rotation_euler = (math.radians(40), math.radians(10), math.radians(30))
    ground = _stage_object(scene, "ground", lambda: _plane_mesh("Arms Animation Ground"))
    size = 2.5 * float(np.max(high - low))
    centre = (low + high) / 2
    if floor is None:  # the floor under the lowest ankle, at Winter's ankle height below it
        floor = float(positions[..., 2].min()) - ANKLE_HEIGHT * stature
    ground.location = (centre[0], centre[1], floor)
    ground.scale = (size, size, 1.0)
    if not ground.data.materials:
        ground.data.materials.append(material("Arms Animation Ground", GROUND_COLOUR))
    if scene.world is None:
        _world(scene)


def _box(positions: np.ndarray, stature: float) -> tuple[np.ndarray, np.ndarray]:
    """The box around ``positions`` with the hands, feet and head's reach."""
    low = positions.reshape(-1, 3).min(axis=0) - HAND * stature
    high = positions.reshape(-1, 3).max(axis=0) + HAND * stature
    low[2] = min(low[2], float(positions[..., 2].min()) - ANKLE_HEIGHT * stature)  # the feet
    return low, high


def _follow(camera: bpy.types.Object, model: bpy.types.Object | None) -> None:
    """A Copy Location constraint (offset, over the ground) on ``model``'s root bone, or none."""
    old = camera.constraints.get(FOLLOW_NAME)
    if old is not None:
        camera.constraints.remove(old)
    if model is None:
        return
    follow = camera.constraints.new("COPY_LOCATION")
    follow.name = FOLLOW_NAME
    follow.target = model
    follow.subtarget = model.pose.bones[0].name
    follow.use_z = False  # the camera's height stays: the pelvis's bob is not the camera's
    follow.use_offset = True


def check_view(view: str) -> str:
    """The view's word (``three-quarter``), given it or the panel's ``THREE_QUARTER``."""
    from ..core.errors import ArmsAnimationError

    if not isinstance(view, str) or view_word(view) not in VIEWS:
        raise ArmsAnimationError(f"unknown view {view!r} (expected {', '.join(VIEWS)})",
                                 option="view")
    return view_word(view)


def reframe(scene: bpy.types.Scene, view: str | None = None) -> None:
    """Frame the stage camera again (a new resolution, or ``view``), if there is one."""
    for obj in stage_objects(scene):
        if obj.get(STAGE_KEY) == "camera" and BOX_KEY in obj:
            if view is not None:
                obj[VIEW_KEY] = check_view(view)
            box = np.array(obj[BOX_KEY], dtype=float)
            frame_camera(scene, obj, box[:3], box[3:], obj.get(VIEW_KEY, DEFAULT_VIEW),
                         heading=float(obj.get(HEADING_KEY, 0.0)))


def _rotation(view: str, heading: float = 0.0) -> np.ndarray:
    """Camera axes (columns: right, up, backward) looking along -``VIEWS[view]``, the views
    turned by ``heading`` about Z (the figure's front from +Y)."""
    c, s = math.cos(heading), math.sin(heading)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    back = turn @ np.array(VIEWS[view]) / np.linalg.norm(VIEWS[view])
    up_hint = turn[:, 1] if view == "top" else np.array([0.0, 0.0, 1.0])
    right = np.cross(up_hint, back)
    right /= np.linalg.norm(right)
    return np.column_stack((right, np.cross(back, right), back))


def frame_camera(scene: bpy.types.Scene, camera: bpy.types.Object,
                 low: np.ndarray, high: np.ndarray, view: str = DEFAULT_VIEW,
                 margin: float = 1.08, heading: float = 0.0) -> None:
    """Aim ``camera`` from ``view`` (turned by ``heading``) so the box ``low``..``high`` fits
    the scene's frame."""
    render = scene.render
    width = render.resolution_x * render.pixel_aspect_x
    height = render.resolution_y * render.pixel_aspect_y
    camera.data.sensor_fit = "AUTO"  # the angle spans the larger dimension
    wide = math.tan(camera.data.angle / 2)
    narrow = wide * min(width, height) / max(width, height)
    tan_x, tan_y = (wide, narrow) if width >= height else (narrow, wide)
    axes = _rotation(view, heading)
    centre = (low + high) / 2
    corners = np.array([[x, y, z] for x in (low[0], high[0]) for y in (low[1], high[1])
                        for z in (low[2], high[2])]) - centre
    right, up, back = (corners @ axes).T  # back: how far a corner sits toward the camera
    distance = margin * float(np.max(np.maximum(np.abs(right) / tan_x, np.abs(up) / tan_y))
                              ) + float(back.max())
    camera.location = (centre + axes[:, 2] * distance).tolist()
    camera.rotation_mode = "QUATERNION"
    camera.rotation_quaternion = Matrix(axes.tolist()).to_quaternion()
    radius = float(np.linalg.norm(high - low)) / 2
    camera.data.clip_start = max(0.01, (distance - radius) / 10)
    camera.data.clip_end = distance + 10 * radius


def _plane_mesh(name: str) -> bpy.types.Mesh:
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([(-0.5, -0.5, 0), (0.5, -0.5, 0), (0.5, 0.5, 0), (-0.5, 0.5, 0)],
                     [], [(0, 1, 2, 3)])
    return mesh


def _world(scene: bpy.types.Scene) -> None:
    world = scene.world or bpy.data.worlds.new("Arms Animation World")
    scene.world = world
    world.color = BACKGROUND  # Workbench and the viewport
    background = compat.node_tree(world).nodes.get("Background")
    if background is not None:
        background.inputs["Color"].default_value = (*BACKGROUND, 1.0)
        background.inputs["Strength"].default_value = 1.0
