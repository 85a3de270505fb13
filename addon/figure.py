"""Something to render: joint spheres and segment sticks, skinned rigidly to the bones.

One mesh; every vertex belongs fully to one vertex group named as a bone, and
an Armature modifier moves it. A joint's sphere follows its own bone; the
stick from a node to its child follows the node's bone (the child's offset is
fixed in that bone's frame).
"""

from __future__ import annotations

import bpy
import numpy as np

from ..core.skeleton import INDEX, NODES, PARENTS
from .armature import rest_heads

FIGURE_NAME = "Arms Animation Figure"
FIGURE_KEY = "arms_animation_figure"
JOINT, STICK, HEAD = 0.022, 0.011, 0.065  # radii, fractions of stature
COLOUR = (1.0, 0.42, 0.04, 1.0)


def sphere(centre: np.ndarray, radius: float, rings: int = 8, segments: int = 12):
    """Vertices and quad/triangle faces of a UV sphere."""
    theta = np.linspace(0.0, np.pi, rings + 1)[1:-1]
    phi = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    ring = np.stack((np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)), -1).reshape(-1, 3)
    verts = np.vstack(([0.0, 0.0, 1.0], ring, [0.0, 0.0, -1.0])) * radius + centre
    bottom = len(verts) - 1
    faces = [(0, 1 + (j + 1) % segments, 1 + j) for j in range(segments)]
    for i in range(rings - 2):
        a, b = 1 + i * segments, 1 + (i + 1) * segments
        faces += [(a + j, a + (j + 1) % segments, b + (j + 1) % segments, b + j)
                  for j in range(segments)]
    last = 1 + (rings - 2) * segments
    faces += [(last + j, last + (j + 1) % segments, bottom) for j in range(segments)]
    return verts, faces


def stick(start: np.ndarray, end: np.ndarray, radius: float, segments: int = 10):
    """Vertices and faces of an open cylinder from ``start`` to ``end``."""
    axis = end - start
    axis = axis / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    phi = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    circle = radius * (np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v)
    verts = np.vstack((start + circle, end + circle))
    faces = [(j, (j + 1) % segments, segments + (j + 1) % segments, segments + j)
             for j in range(segments)]
    return verts, faces


def _pieces(heads: np.ndarray, stature: float):
    """(bone, vertices, faces) of every sphere and stick of the neutral figure at ``heads``."""
    for name in NODES:
        radius = HEAD if name == "head" else JOINT
        yield (name, *sphere(heads[INDEX[name]], radius * stature))
    for name, parent in zip(NODES, PARENTS, strict=True):
        if parent is not None:
            yield (parent, *stick(heads[INDEX[parent]], heads[INDEX[name]], STICK * stature))


def build_figure(armature: bpy.types.Object, stature: float) -> bpy.types.Object:
    """The figure mesh object, parented to and deformed by ``armature``."""
    verts, faces, groups = [], [], {name: [] for name in NODES}
    count = 0
    for bone, piece_verts, piece_faces in _pieces(rest_heads(armature), stature):
        verts.append(piece_verts)
        faces += [tuple(count + i for i in face) for face in piece_faces]
        groups[bone] += range(count, count + len(piece_verts))
        count += len(piece_verts)
    mesh = bpy.data.meshes.new(FIGURE_NAME)
    mesh.from_pydata(np.vstack(verts).tolist(), [], faces)
    mesh.polygons.foreach_set("use_smooth", np.ones(len(mesh.polygons), dtype=bool))
    mesh.materials.append(material(FIGURE_NAME, COLOUR))
    obj = bpy.data.objects.new(FIGURE_NAME, mesh)
    obj[FIGURE_KEY] = True
    for collection in armature.users_collection:
        collection.objects.link(obj)
    for name, indices in groups.items():
        obj.vertex_groups.new(name=name).add(indices, 1.0, "REPLACE")
    obj.parent = armature
    modifier = obj.modifiers.new("Armature", "ARMATURE")
    modifier.object = armature
    return obj


def material(name: str, colour: tuple[float, float, float, float]) -> bpy.types.Material:
    """A plain material of one colour, for Workbench (viewport colour) and the node engines."""
    mat = bpy.data.materials.get(name) or bpy.data.materials.new(name)
    mat.diffuse_color = colour
    if mat.node_tree is None:
        mat.use_nodes = True  # 4.x; 5.0 materials always have a node tree
    shader = mat.node_tree.nodes.get("Principled BSDF")
    if shader is not None:
        shader.inputs["Base Color"].default_value = colour
        shader.inputs["Roughness"].default_value = 0.6
    return mat


def find_figure(armature: bpy.types.Object) -> list[bpy.types.Object]:
    return [child for child in armature.children if FIGURE_KEY in child]
