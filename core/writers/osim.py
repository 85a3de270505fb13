"""The subject's own tree as an OpenSim model (``.osim``): what the ``.mot`` replays.

One body a node, at the fitted offsets, in the files' Y-up frame (``axes``);
``back`` hangs from the ground by a free joint (three rotations, then three
translations along the ground's axes); knees and elbows are pin joints about
their X axis (the pin's Z turned onto X); every other joint a CustomJoint of
three rotations in the files' one sequence (Y, then Z, then X, each about the
axis the previous ones turned). A marker named as our label sits at each joint
centre, and the axis points of ``coordinates.axis_markers`` (``LKJC_X`` ...), so
inverse kinematics on our ``.trc`` refits the whole motion. Masses and
inertias are placeholders (1 kg, 0.01 kg m^2): the model is for kinematics.
"""

from __future__ import annotations

import math
import os
from xml.sax.saxutils import escape, quoteattr

from ..limits import joint_range
from ..pipeline import Animation
from ..skeleton import INDEX, LABELS, NODES, PARENTS
from .axes import MODEL_TO_FILE, file_motion
from .coordinates import HINGES, Coordinate, axis_markers, coordinates
from .stream import write_blocks

_PIN_TURN = f"0 {math.pi / 2!r} 0"  # a frame whose Z is the body's X
_RANGE = {"rotation": f"{-2 * math.pi!r} {2 * math.pi!r}", "translation": "-100 100"}


def write_osim(path: str | os.PathLike, animation: Animation) -> tuple[str, ...]:
    """Write the model of ``animation``'s subject to ``path``; the warnings to show."""
    write_blocks(path, [model_xml(animation).encode("utf-8")])
    return ()


def model_xml(animation: Animation) -> str:
    offsets = animation.offsets @ MODEL_TO_FILE.T
    by_node: dict[str, list[Coordinate]] = {}
    for c in coordinates():
        by_node.setdefault(c.node, []).append(c)
    bodies = "".join(
        f"<Body name={quoteattr(node)}><mass>1</mass><mass_center>0 0 0</mass_center>"
        "<inertia>0.01 0.01 0.01 0 0 0</inertia></Body>\n" for node in NODES)
    first = first_pose(animation)
    joints = "".join(_joint(node, parent, offsets[INDEX[node]], by_node[node], first)
                     for node, parent in zip(NODES, PARENTS, strict=True))
    points = [(node, label, (0.0, 0.0, 0.0)) for node, label in zip(NODES, LABELS, strict=True)]
    points += [(NODES[i], name, tuple(float(v) for v in MODEL_TO_FILE @ place))
               for name, i, place in axis_markers()]  # in the files' Y-up frame, as the bodies
    markers = "".join(
        f"<Marker name={quoteattr(name)}><socket_parent_frame>/bodyset/{node}"
        f"</socket_parent_frame><location>{' '.join(map(repr, place))}</location></Marker>\n"
        for node, name, place in points)
    name = escape(os.path.basename(str(animation.name)) or "arms_animation")
    return ('<?xml version="1.0" encoding="UTF-8" ?>\n<OpenSimDocument Version="40000">\n'
            f"<Model name={quoteattr(name)}>\n"
            "<credits>Arms Animation: the 15-joint tree fitted to a recording</credits>\n"
            "<length_units>meters</length_units><force_units>N</force_units>\n"
            "<gravity>0 -9.80665 0</gravity>\n<Ground name=\"ground\" />\n"
            f'<BodySet name="bodyset"><objects>\n{bodies}</objects></BodySet>\n'
            f'<JointSet name="jointset"><objects>\n{joints}</objects></JointSet>\n'
            f'<MarkerSet name="markerset"><objects>\n{markers}</objects></MarkerSet>\n'
            "</Model>\n</OpenSimDocument>\n")


def first_pose(animation: Animation) -> dict[str, float]:
    """Each coordinate's value in the first frame (radians, metres): the model's default pose,
    so the model opens where the motion starts and inverse kinematics starts on the right
    branch (a straight knee is matched as well by the thigh turned half about, knee reversed)."""
    first = next(file_motion(animation).blocks(1))
    out = {}
    for c in coordinates():
        if c.kind == "translation":
            out[c.name] = float(first.root[0, c.column])
        else:
            out[c.name] = math.radians(float(first.angles[0, INDEX[c.node], c.column]))
    return out


def _joint(node: str, parent: str | None, offset, coords: list[Coordinate],
           first: dict[str, float]) -> str:
    kind = "PinJoint" if node in HINGES else "CustomJoint"
    turn = _PIN_TURN if node in HINGES else "0 0 0"
    parent_path = "/ground" if parent is None else f"/bodyset/{parent}"
    where = " ".join(repr(float(v)) for v in offset)
    frames = (_frame(f"{node}_in_parent", parent_path, where, turn)
              + _frame(f"{node}_in_child", f"/bodyset/{node}", "0 0 0", turn))
    body = "".join(_coordinate(c, float(first[c.name])) for c in coords)
    xml = (f"<{kind} name={quoteattr(node)}>"
           f"<socket_parent_frame>{node}_in_parent</socket_parent_frame>"
           f"<socket_child_frame>{node}_in_child</socket_child_frame>"
           f"<coordinates>{body}</coordinates><frames>{frames}</frames>")
    if kind == "CustomJoint":
        xml += _spatial_transform(coords)
    return xml + f"</{kind}>\n"


def _frame(name: str, parent: str, translation: str, orientation: str) -> str:
    return (f'<PhysicalOffsetFrame name="{name}"><socket_parent>{parent}</socket_parent>'
            f"<translation>{translation}</translation><orientation>{orientation}</orientation>"
            "</PhysicalOffsetFrame>")


def _coordinate(c: Coordinate, default: float) -> str:
    """A coordinate at ``default`` (the first frame's value: radians or metres); a hinge's
    range is its anatomical one (plus play), shown by OpenSim, not enforced."""
    span = _RANGE[c.kind]
    if c.node in HINGES:
        low, high = hinge_range(c.node)
        span = f"{math.radians(low)!r} {math.radians(high)!r}"
    return (f'<Coordinate name="{c.name}"><default_value>{default!r}</default_value>'
            f"<range>{span}</range><clamped>false</clamped><locked>false</locked>"
            "</Coordinate>")


def hinge_range(node: str) -> tuple[float, float]:
    """The pin's range in degrees about +X: flexion is negative at the knee, positive at the
    elbow (the model's legs hang along -Z, its arms reach along +Y); the anatomical range
    (``limits``) widened by the hinge's play on either side."""
    spec = joint_range(node)
    low, high = spec.hinge
    play = spec.deviation
    if node.endswith("knee"):
        return -high - play, low + play
    return low - play, high + play


def _spatial_transform(coords: list[Coordinate]) -> str:
    """Rotations in the files' sequence; translations (the root's only) along X, Y, Z."""
    rotations = [c for c in coords if c.kind == "rotation"]
    moves = {c.axis: c for c in coords if c.kind == "translation"}
    unit = {"X": "1 0 0", "Y": "0 1 0", "Z": "0 0 1"}
    axes = [(f"rotation{i + 1}", c.name, unit[c.axis]) for i, c in enumerate(rotations)]
    axes += [(f"translation{i + 1}", moves[a].name if a in moves else "", unit[a])
             for i, a in enumerate("XYZ")]
    parts = []
    for name, coordinate, axis in axes:
        function = ('<LinearFunction name="function"><coefficients>1 0</coefficients>'
                    "</LinearFunction>") if coordinate else \
            '<Constant name="function"><value>0</value></Constant>'
        parts.append(f'<TransformAxis name="{name}"><coordinates>{coordinate}</coordinates>'
                     f"<axis>{axis}</axis>{function}</TransformAxis>")
    return "<SpatialTransform>" + "".join(parts) + "</SpatialTransform>"
