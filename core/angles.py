"""Joint angles of the tree: Plug-in Gait's outputs, keys to articulations and back, the
shoulders' globe angles and the limits' swing and twist (docs/model.md, joint angles).

An angle under a Plug-in Gait label is Plug-in Gait's angle: the tree's
segments stand in for the markers' frames (:mod:`.plugin_gait.tree`) and go
through Plug-in Gait's own output table (sequence, signs and offsets per
side; Vicon, *Plug-in Gait Reference Guide*; Baker 2001; pyCGM, pyCGM2). A
joint's key in a motion file names the output its articulation decides (the
hip's is ``{L,R}HipAngles``, the neck's the spine's, the head's the neck's,
the root's the pelvis's against the model's progression frame, +Y), so a key
reads back as written while the sequence's middle angle stays within 90
degrees.

Beside them, for shoulders, the ISB globe angles (Wu et al. 2005, J Biomech
38:981, Y-X-Y humerus in thorax: plane of elevation, 0 = to the side, 90 =
forward; elevation; axial rotation, internal +), and for the limits the
swing of the segment by plane and elevation plus the twist about it: neither
locks where the Cardan angles do. Both are measured from the anatomical
position of the tree (arms hanging: the shoulder's articulation turned by
-90 degrees about X).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from . import quaternion as quat
from .plugin_gait.outputs import LABELS as PIG_LABELS
from .plugin_gait.tree import (
    MODEL_PROGRESSION,
    joint_angles,
    joint_articulation,
    pelvis_frame,
    tree_angles,
    tree_progression,
)
from .skeleton import KINDS, NODES, side
from .vertical import MODEL_UP, axis

if TYPE_CHECKING:
    from .pipeline import Animation

X, Y, Z = np.eye(3)
_ARM_DOWN = tuple(quat.from_axis_angle(X, np.radians(-90.0)))
_MIRROR = np.array([1.0, 1.0, -1.0, -1.0])  # q -> its mirror image in the X = 0 plane

# Plug-in Gait's 26 outputs: every one of them the tree gives (its DESCRIPTION in a file says so)
ANGLE_LABELS: tuple[str, ...] = PIG_LABELS

CARDAN = ("flexion", "abduction", "rotation")
GLOBE = ("plane", "elevation", "rotation")
HINGE = ("flexion",)
# Plug-in Gait's hip y is adduction (+): a hip key gives it as ``adduction``, or as
# ``abduction``, its negative, so that either word moves the thigh the way it says.
ADDUCTION = "adduction"


@dataclass(frozen=True)
class Anatomy:
    """A kind of joint: its anatomical reference and its segment, for the globe angles and the
    limits' swing and twist (its Plug-in Gait output is :mod:`.plugin_gait.tree`'s)."""

    rest: tuple[float, float, float]  # segment direction in the neutral pose (parent axes)
    front: tuple[float, float, float]  # where flexion moves the segment, anatomical position
    hinge: bool = False  # from the skeleton's kinds (below): flexion about X only
    reference: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)  # A


_CONVENTIONS: dict[str, Anatomy] = {
    "back": Anatomy((0, 0, 1), (0, 1, 0)),
    "neck": Anatomy((0, 0, 1), (0, 1, 0)),
    "head": Anatomy((0, 0, 1), (0, 1, 0)),
    "shoulder": Anatomy((0, 1, 0), (0, 1, 0), reference=_ARM_DOWN),
    "elbow": Anatomy((0, 1, 0), (0, 0, 1)),
    "wrist": Anatomy((0, 1, 0), (0, 0, 1)),
    "hip": Anatomy((0, 0, -1), (0, 1, 0)),
    "knee": Anatomy((0, 0, -1), (0, -1, 0)),
    "ankle": Anatomy((0, 0, -1), (0, 1, 0)),
}

_JOINT_KIND = {node.removeprefix("left_").removeprefix("right_"): kind
               for node, kind in zip(NODES, KINDS, strict=True)}
_KINDS: dict[str, Anatomy] = {name: replace(convention, hinge=_JOINT_KIND[name] == "hinge")
                              for name, convention in _CONVENTIONS.items()}


def anatomy(node: str) -> Anatomy:
    """The convention of ``left_elbow``, ``neck``, ``back`` ... (every node has one)."""
    return _KINDS[node.removeprefix("left_").removeprefix("right_")]


def components(node: str) -> tuple[str, ...]:
    """The anatomical key fields ``node`` accepts: a hinge flexes only; a shoulder also has globe
    angles."""
    if anatomy(node).hinge:
        return HINGE
    if node.endswith("hip"):
        return CARDAN[:2] + (ADDUCTION,) + CARDAN[2:]
    return CARDAN + GLOBE[:2] if node.endswith("shoulder") else CARDAN


# --- one joint: the mirror of a left joint (globe angles), its Plug-in Gait output ---------

def _relative(node: str, q: np.ndarray) -> np.ndarray:
    """R = q A^-1, mirrored for a left joint so that it reads as a right one."""
    reference = anatomy(node).reference
    r = q if reference == (1.0, 0.0, 0.0, 0.0) else quat.multiply(q, quat.conjugate(reference))
    return r * _MIRROR if side(node) < 0 else r


def _absolute(node: str, r: np.ndarray) -> np.ndarray:
    """The inverse of ``_relative``: q = R A, R mirrored back for a left joint."""
    if side(node) < 0:
        r = r * _MIRROR
    return quat.multiply(r, anatomy(node).reference)


def anatomical(node: str, q: ArrayLike) -> np.ndarray:
    """The Plug-in Gait output ``node``'s key names (degrees, (..., 3)), from articulations
    (..., 4): x, y, z as Nexus writes them (a hinge's y and z are 0)."""
    return joint_angles(node, np.asarray(q, dtype=float))


def articulation(node: str, angles: ArrayLike) -> np.ndarray:
    """The articulation (..., 4) that reads ``angles`` (degrees, (..., 3)) in ``node``'s
    output; a hinge uses the first (flexion) only."""
    angles = np.array(angles, dtype=float)
    if anatomy(node).hinge:
        angles[..., 1:] = 0.0
    return joint_articulation(node, angles)


# --- ISB globe angles of the shoulder ---------------------------------------------------------
# In our axes (right arm) the humerus' Y-X-Y of ISB is R = Rz(plane) Ry(-elevation) Rz(rotation):
# ISB's Y (up the humerus) is our Z, ISB's X (forward) our Y.

def globe(node: str, q: ArrayLike) -> np.ndarray:
    """Plane of elevation, elevation and axial rotation (degrees, (..., 3)) of a shoulder.

    At zero elevation (arm hanging) and at 180 (straight up) plane and rotation
    are one turn: the plane reads 0 and the rotation takes it all.
    """
    _shoulder(node)
    m = quat.to_matrix(_relative(node, np.asarray(q, dtype=float)))
    sine = np.hypot(m[..., 0, 2], m[..., 1, 2])
    elevation = np.arctan2(sine, m[..., 2, 2])
    pole = sine < 1e-9
    plane = np.where(pole, 0.0, np.arctan2(-m[..., 1, 2], -m[..., 0, 2]))
    at_pole = np.arctan2(m[..., 1, 0], m[..., 0, 0] * np.sign(m[..., 2, 2]))  # hanging or up
    rotation = np.where(pole, at_pole, np.arctan2(-m[..., 2, 1], m[..., 2, 0]))
    return np.degrees(np.stack((plane, elevation, rotation), axis=-1)) + 0.0  # no -0


def from_globe(node: str, angles: ArrayLike) -> np.ndarray:
    """The articulation (..., 4) of a shoulder's globe angles (degrees, (..., 3))."""
    _shoulder(node)
    plane, elevation, rotation = np.moveaxis(np.radians(np.asarray(angles, dtype=float)), -1, 0)
    r = quat.multiply(quat.multiply(quat.from_axis_angle(Z, plane),
                                    quat.from_axis_angle(Y, -elevation)),
                      quat.from_axis_angle(Z, rotation))
    return _absolute(node, r)


def _shoulder(node: str) -> None:
    if not node.endswith("shoulder"):
        raise ValueError(f"globe angles are a shoulder's, not {node!r}'s")


# --- every joint at once: what a C3D file carries ---------------------------------------------

def clinical_angles(articulations: ArrayLike, up: str = MODEL_UP,
                    positions: ArrayLike | None = None,
                    progression: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """``ANGLE_LABELS`` -> (frames, 3) degrees: Plug-in Gait's outputs of the tree.

    ``articulations`` (frames, 15, 4) in the lab's axes, upright along ``up``
    (the animation's ``screen[1]``: "+Z", "+Y" ...); ``positions`` (frames,
    15, 3) metres, for the progression frame's walk (without them the
    pelvis's facing decides it); ``progression``: the frame
    :func:`progression_frame` found on the whole motion, for a block of it.
    """
    return tree_angles(np.asarray(articulations, dtype=float), _vertical(up),
                       None if positions is None else np.asarray(positions, dtype=float),
                       progression)


def progression_frame(articulations: ArrayLike, up: str = MODEL_UP,
                      positions: ArrayLike | None = None) -> np.ndarray:
    """Plug-in Gait's progression frame (3, 3) of a whole motion (the pelvis, thorax, head
    and foot progression angles are measured in it)."""
    return tree_progression(pelvis_frame(articulations), _vertical(up),
                            None if positions is None else np.asarray(positions, dtype=float))


def animation_progression(animation: Animation) -> np.ndarray:
    """The progression frame of an animation: the model's own (+Y forward, Z up) for a motion
    of the model in its own axes; Plug-in Gait's rule for one placed in a lab (a fit, a
    fitted file read back), found on its whole length."""
    if animation.root is None and _vertical(animation.screen[1])[2] == 1.0:
        return MODEL_PROGRESSION
    return progression_frame(animation.articulations, animation.screen[1], animation.positions)


def animation_angles(animation: Animation, frames: slice = slice(None),
                     progression: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """``clinical_angles`` of an animation (of ``frames`` of it; ``progression``: its frame,
    where the caller already has it)."""
    g = animation_progression(animation) if progression is None else progression
    return clinical_angles(animation.articulations[frames], up=animation.screen[1],
                           progression=g)


def _vertical(up: str) -> np.ndarray:
    key = up.strip().upper()
    index, sign = axis(key if key[:1] in "+-" else "+" + key)  # refuses a bad one, in words
    return sign * np.eye(3)[index]


# --- the limits' decomposition (section 8): swing by plane and elevation, twist -------------

@dataclass(frozen=True)
class Axes:
    """A joint's anatomical axes in its parent's frame."""

    reference: np.ndarray  # A
    axis: np.ndarray  # the segment in the anatomical position
    front: np.ndarray  # where flexion moves it
    lateral: np.ndarray  # where abduction moves it (the body's outside; +X on the midline)
    sign: int  # +1 right or midline, -1 left


def axes(node: str) -> Axes:
    kind = anatomy(node)
    reference = np.array(kind.reference)
    sign = side(node) or 1
    return Axes(reference, quat.rotate(reference, np.array(kind.rest, dtype=float)),
                np.array(kind.front, dtype=float), sign * X, sign)


def swing_twist(node: str, q: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Where the segment points (unit (..., 3)) and the turn about it (degrees, internal +).

    The twist is the rotation about the segment's anatomical axis left after
    the swing (the rotation about an axis across it) that points the segment.
    """
    frame = axes(node)
    change = quat.multiply(np.asarray(q, dtype=float), quat.conjugate(frame.reference))
    direction = quat.rotate(change, frame.axis)
    along = change[..., 1:] @ frame.axis
    twist = np.degrees(2.0 * np.arctan2(along, change[..., 0]))
    twist = (twist + 180.0) % 360.0 - 180.0
    # a segment turned exactly against its axis has no defined twist: read it as none
    twist = np.where(np.hypot(along, change[..., 0]) < 1e-9, 0.0, twist)
    return direction, -twist * frame.sign


def elevation_plane(node: str, direction: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Elevation from the anatomical position and the plane it rises in (degrees; plane
    0 = abduction, 90 = flexion, +-180 = adduction, -90 = extension)."""
    frame = axes(node)
    direction = np.asarray(direction, dtype=float)
    elevation = np.degrees(np.arccos(np.clip(direction @ frame.axis, -1.0, 1.0)))
    plane = np.degrees(np.arctan2(direction @ frame.front, direction @ frame.lateral))
    return elevation, plane


def hinge_bend(node: str, direction: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """A hinge's flexion in its plane and its sideways deviation out of it (degrees)."""
    frame = axes(node)
    direction = np.asarray(direction, dtype=float)
    flexion = np.degrees(np.arctan2(direction @ frame.front, direction @ frame.axis))
    deviation = np.degrees(np.arcsin(np.clip(direction @ frame.lateral, -1, 1)))
    return flexion, deviation
