"""Something to render: joints, segments, a head with a nose, hands and feet, skinned rigidly.

One mesh; every vertex belongs fully to one vertex group named as a bone, and
an Armature modifier moves it. A joint's sphere follows its own bone; the
stick from a node to its child follows the node's bone (the child's offset is
fixed in that bone's frame); a hand, a foot or the nose follows the wrist,
ankle or head bone, so the rotations of those leaf joints show.

Colours tell the sides apart: the model's left (-X) is blue, its right (+X)
orange, the midline (trunk, neck, head) light grey, the nose yellow.
"""

from __future__ import annotations

import bpy
import numpy as np

from ..core.anthropometry import ANKLE_HEIGHT
from ..core.skeleton import INDEX, NODES, PARENT_INDEX, PARENTS, side
from . import compat
from .armature import rest_heads

FIGURE_NAME = "Arms Animation Figure"
FIGURE_KEY = "arms_animation_figure"
JOINT, STICK, HEAD = 0.022, 0.011, 0.065  # radii, fractions of stature
# Hand and foot lengths, fractions of stature (Winter 2009, Fig. 4.1: 0.108 and 0.152).
HAND, FOOT = 0.108, 0.152
# (name, colour) of the materials, in material-index order.
MATERIALS = (
    ("Arms Animation Midline", (0.80, 0.80, 0.78, 1.0)),
    ("Arms Animation Left", (0.10, 0.40, 1.00, 1.0)),
    ("Arms Animation Right", (1.00, 0.42, 0.04, 1.0)),
    ("Arms Animation Face", (1.00, 0.85, 0.10, 1.0)),
)
MIDLINE, LEFT, RIGHT, FACE = range(4)
_X, _Y, _Z = np.eye(3)


def _colour(node: str) -> int:
    return {1: RIGHT, -1: LEFT, 0: MIDLINE}[side(node)]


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


def stick(start: np.ndarray, end: np.ndarray, radius: float, segments: int = 10,
          end_radius: float | None = None):
    """Vertices and faces of an open cylinder (a cone if ``end_radius`` is 0) along a segment."""
    axis = end - start
    axis = axis / np.linalg.norm(axis)
    helper = _X if abs(axis[0]) < 0.9 else _Y
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    phi = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    circle = np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v
    far = radius if end_radius is None else end_radius
    verts = np.vstack((start + radius * circle, end + far * circle))
    faces = [(j, (j + 1) % segments, segments + (j + 1) % segments, segments + j)
             for j in range(segments)]
    return verts, faces


def box(low: np.ndarray, high: np.ndarray, origin: np.ndarray | None = None,
        axes: np.ndarray | None = None):
    """Vertices and outward quads of a box ``low``..``high`` in the frame ``origin``, ``axes``.

    ``axes``' columns are the frame's x, y, z (a right-handed rotation); by
    default the box is axis-aligned in world coordinates.
    """
    local = np.array([[(low, high)[i >> k & 1][k] for k in range(3)] for i in range(8)])
    verts = local if axes is None else local @ np.asarray(axes).T
    if origin is not None:
        verts = verts + origin
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    return verts, faces


def _hand(elbow: np.ndarray, wrist: np.ndarray, stature: float):
    """A flat hand continuing the forearm, thumb up and palm toward the midline.

    Its flat side shows wrist flexion and twist; the thumb (on top, toward the
    fingers) shows which way the hand has turned.
    """
    along = (wrist - elbow) / np.linalg.norm(wrist - elbow)
    up = _Z - along * along[2]
    up = up / np.linalg.norm(up) if np.linalg.norm(up) > 0.1 else _Y
    axes = np.column_stack((np.cross(along, up), along, up))  # x across the palm's thickness
    length, width, thick = HAND * stature, 0.05 * stature, 0.016 * stature
    palm = box(np.array([-thick / 2, 0.5 * JOINT * stature, -width / 2]),
               np.array([thick / 2, length, width / 2]), wrist, axes)
    midline = -float(np.sign(wrist[0]))
    base = wrist + axes @ [0.0, 0.35 * length, width / 2]
    tip = base + axes @ [midline * 0.1 * length, 0.35 * length, 0.25 * length]
    return palm, stick(base, tip, 0.007 * stature)


def _foot(ankle: np.ndarray, stature: float, height: float | None = None):
    """A box from the heel to the toes, from the floor (``height`` below the ankle joint,
    else Winter's ankle height) up to the ankle joint."""
    length, width = FOOT * stature, 0.055 * stature
    height = ANKLE_HEIGHT * stature if height is None else height
    return box(np.array([-width / 2, -0.22 * length, -height]),
               np.array([width / 2, 0.78 * length, -0.2 * height]), ankle)


def _pieces(heads: np.ndarray, stature: float, leave_out: frozenset[str] = frozenset(),
            foot_height: float | None = None):
    """(bone, vertices, faces, material index, smooth) of every piece of the neutral figure
    whose joints are at ``heads`` (the armature's rest heads); nothing of a joint in
    ``leave_out`` (its sphere, the stick to it, its hand, foot or nose)."""
    for name in NODES:
        radius = HEAD if name == "head" else JOINT
        if name not in leave_out:
            yield (name, *sphere(heads[INDEX[name]], radius * stature), _colour(name), True)
    for name, parent in zip(NODES, PARENTS, strict=True):
        if parent is not None and name not in leave_out and parent not in leave_out:
            yield (parent, *stick(heads[INDEX[parent]], heads[INDEX[name]], STICK * stature),
                   _colour(name), True)
    head = heads[INDEX["head"]]
    nose = head + _Y * 0.75 * HEAD * stature
    if "head" not in leave_out:
        yield ("head", *stick(nose, nose + _Y * 0.9 * HEAD * stature, 0.45 * HEAD * stature,
                              end_radius=0.0), FACE, False)
    for name in ("left_wrist", "right_wrist"):
        elbow = heads[PARENT_INDEX[INDEX[name]]]
        if name not in leave_out:
            for piece in _hand(elbow, heads[INDEX[name]], stature):
                yield (name, *piece, _colour(name), False)
    for name in ("left_ankle", "right_ankle"):
        if name not in leave_out:
            yield (name, *_foot(heads[INDEX[name]], stature, foot_height), _colour(name),
                   False)


def build_figure(armature: bpy.types.Object, stature: float,
                 leave_out: frozenset[str] = frozenset(),
                 foot_height: float | None = None) -> bpy.types.Object:
    """The figure mesh object, parented to and deformed by ``armature``; ``leave_out``: the
    joints a recording never measured, not drawn (rather than drawn in the neutral pose);
    ``foot_height``: the ankle's height above the floor the feet reach down to."""
    verts, faces, groups = [], [], {name: [] for name in NODES}
    colours, smooth = [], []
    count = 0
    for bone, piece_verts, piece_faces, colour, is_smooth in _pieces(
            rest_heads(armature), stature, frozenset(leave_out), foot_height):
        verts.append(piece_verts)
        faces += [tuple(count + i for i in face) for face in piece_faces]
        colours += [colour] * len(piece_faces)
        smooth += [is_smooth] * len(piece_faces)
        groups[bone] += range(count, count + len(piece_verts))
        count += len(piece_verts)
    mesh = bpy.data.meshes.new(FIGURE_NAME)
    mesh.from_pydata(np.vstack(verts).tolist(), [], faces)
    mesh.polygons.foreach_set("use_smooth", np.array(smooth, dtype=bool))
    mesh.polygons.foreach_set("material_index", np.array(colours, dtype=np.int32))
    for name, colour in MATERIALS:
        mesh.materials.append(material(name, colour))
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
    shader = compat.node_tree(mat).nodes.get("Principled BSDF")
    if shader is not None:
        shader.inputs["Base Color"].default_value = colour
        shader.inputs["Roughness"].default_value = 0.6
    return mat


def find_figure(armature: bpy.types.Object) -> list[bpy.types.Object]:
    return [child for child in armature.children if FIGURE_KEY in child]
