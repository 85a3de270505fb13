"""Camera, light, ground and world, so a headless render shows the figure with no manual step."""

from __future__ import annotations

import math

import bpy
import numpy as np
from mathutils import Vector

from ..core.anthropometry import ANKLE_HEIGHT
from .figure import HEAD, material

STAGE_KEY = "arms_animation_stage"  # custom property: camera, light or ground
BACKGROUND = (0.01, 0.012, 0.02)
GROUND_COLOUR = (0.35, 0.36, 0.38, 1.0)
BOX_KEY = "arms_animation_box"  # on the camera: the box it frames, low then high
VIEW = Vector((1.0, 0.9, 0.35)).normalized()  # from the figure's front right, a little above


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


def build_stage(scene: bpy.types.Scene, positions: np.ndarray, stature: float) -> None:
    """Frame the camera on every frame of ``positions`` (F, 15, 3) metres; light, ground, world."""
    low = positions.reshape(-1, 3).min(axis=0) - HEAD * stature
    high = positions.reshape(-1, 3).max(axis=0) + HEAD * stature
    camera = _stage_object(scene, "camera", lambda: bpy.data.cameras.new("Arms Animation Camera"))
    scene.camera = camera
    camera[BOX_KEY] = [*low.tolist(), *high.tolist()]
    frame_camera(scene, camera, low, high)
    sun = _stage_object(scene, "light", lambda: bpy.data.lights.new("Arms Animation Light", "SUN"))
    sun.data.energy = 3.0
    sun.rotation_euler = (math.radians(40), math.radians(10), math.radians(30))
    ground = _stage_object(scene, "ground", lambda: _plane_mesh("Arms Animation Ground"))
    size = 2.5 * float(np.max(high - low))
    centre = (low + high) / 2
    # the floor under the lowest ankle, at Winter's ankle height below it
    floor = float(positions[..., 2].min()) - ANKLE_HEIGHT * stature
    ground.location = (centre[0], centre[1], floor)
    ground.scale = (size, size, 1.0)
    if not ground.data.materials:
        ground.data.materials.append(material("Arms Animation Ground", GROUND_COLOUR))
    _world(scene)
    shading = scene.display.shading
    shading.light, shading.color_type = "STUDIO", "MATERIAL"
    scene.view_settings.view_transform = "Standard"  # plain colours, not AgX/Filmic's


def reframe(scene: bpy.types.Scene) -> None:
    """Frame the stage camera again (after a change of resolution), if there is one."""
    for obj in stage_objects(scene):
        if obj.get(STAGE_KEY) == "camera" and BOX_KEY in obj:
            box = np.array(obj[BOX_KEY], dtype=float)
            frame_camera(scene, obj, box[:3], box[3:])


def frame_camera(scene: bpy.types.Scene, camera: bpy.types.Object,
                 low: np.ndarray, high: np.ndarray, margin: float = 1.08) -> None:
    """Aim ``camera`` along VIEW so the box ``low``..``high`` fits the scene's frame."""
    render = scene.render
    width = render.resolution_x * render.pixel_aspect_x
    height = render.resolution_y * render.pixel_aspect_y
    camera.data.sensor_fit = "AUTO"  # the angle spans the larger dimension
    wide = math.tan(camera.data.angle / 2)
    narrow = wide * min(width, height) / max(width, height)
    tan_x, tan_y = (wide, narrow) if width >= height else (narrow, wide)
    rotation = (-VIEW).to_track_quat("-Z", "Y")
    axes = np.array(rotation.to_matrix())  # columns: camera right, up, backward
    centre = (low + high) / 2
    corners = np.array([[x, y, z] for x in (low[0], high[0]) for y in (low[1], high[1])
                        for z in (low[2], high[2])]) - centre
    right, up, back = (corners @ axes).T  # back: how far a corner sits toward the camera
    distance = margin * float(np.max(np.maximum(np.abs(right) / tan_x, np.abs(up) / tan_y))
                              ) + float(back.max())
    camera.location = Vector(centre.tolist()) + VIEW * distance
    camera.rotation_mode = "QUATERNION"
    camera.rotation_quaternion = rotation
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
    if world.node_tree is None:
        world.use_nodes = True  # 4.x; 5.0 worlds always have a node tree
    background = world.node_tree.nodes.get("Background")
    if background is not None:
        background.inputs["Color"].default_value = (*BACKGROUND, 1.0)
        background.inputs["Strength"].default_value = 1.0
