"""Anatomical decompositions: articulations to clinical angles and back
(docs/model.md, joint angles).

Clinical angles are measured from the anatomical position (standing, arms
hanging, palms forward). For a joint with articulation q and anatomical
reference A (the articulation of that position: arm down for the shoulders,
the identity elsewhere), R = q A^-1 is split into Cardan angles (a, b, c),
R = R1(a) R2(b) R3(c): flexion about X first, then the axis across the
segment, the segment's own axis last. Each joint's signs turn them into
flexion (+) / extension, abduction (+) / adduction (spine and pelvis: lateral
tilt), internal (+) / external rotation (spine and pelvis: axial rotation).
A left joint is read as the mirror image of a right one (reflection in the
X = 0 plane), so both sides give the same numbers for mirrored poses.

The table below gives the hips, knees, shoulders, elbows, spine and
pelvis. The leaves follow the same rule: the head as the spine, the ankles as
the hips (x dorsiflexion, y eversion, z internal rotation), the wrists with
X-Z-Y (the forearm lies along Y: x flexion, y radial deviation, z pronation).

Beside the Cardan angles (which lock at 90 degrees of abduction), the
shoulders have the ISB globe angles (Wu et al. 2005, J Biomech 38:981, Y-X-Y
humerus in thorax: plane of elevation, 0 = to the side, 90 = forward;
elevation; axial rotation, internal +), and the limits (section 8) have the
swing of the segment by plane and elevation plus the twist about it: neither
locks where the Cardan angles do.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from . import quaternion as quat
from .skeleton import INDEX, KINDS, NODES, side
from .vertical import MODEL_UP, axis

X, Y, Z = np.eye(3)
_ARM_DOWN = tuple(quat.from_axis_angle(X, np.radians(-90.0)))
_MIRROR = np.array([1.0, 1.0, -1.0, -1.0])  # q -> its mirror image in the X = 0 plane

ANGLE_LABELS: tuple[str, ...] = (
    "LHipAngles", "RHipAngles", "LKneeAngles", "RKneeAngles",
    "LShoulderAngles", "RShoulderAngles", "LElbowAngles", "RElbowAngles",
    "LSpineAngles", "RSpineAngles", "LPelvisAngles", "RPelvisAngles",
)
# label -> (node, mirrored): spine and pelvis are written once per side, the left mirrored
ANGLE_SOURCES: dict[str, tuple[str, bool]] = {
    "LHipAngles": ("left_hip", False), "RHipAngles": ("right_hip", False),
    "LKneeAngles": ("left_knee", False), "RKneeAngles": ("right_knee", False),
    "LShoulderAngles": ("left_shoulder", False), "RShoulderAngles": ("right_shoulder", False),
    "LElbowAngles": ("left_elbow", False), "RElbowAngles": ("right_elbow", False),
    "LSpineAngles": ("neck", True), "RSpineAngles": ("neck", False),
    "LPelvisAngles": ("back", True), "RPelvisAngles": ("back", False),
}

CARDAN = ("flexion", "abduction", "rotation")
GLOBE = ("plane", "elevation", "rotation")
HINGE = ("flexion",)


@dataclass(frozen=True)
class Anatomy:
    """A kind of joint: its anatomical reference, its segment and its Cardan convention."""

    rest: tuple[float, float, float]  # segment direction in the neutral pose (parent axes)
    front: tuple[float, float, float]  # where flexion moves the segment, anatomical position
    order: str  # Cardan axes, e.g. "XYZ": R = Rx(a) Ry(b) Rz(c)
    signs: tuple[int, int, int]  # right side (or midline): clinical = signs * (a, b, c)
    hinge: bool = False  # from the skeleton's kinds (below): flexion about X only
    reference: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)  # A


_CONVENTIONS: dict[str, Anatomy] = {
    "back": Anatomy((0, 0, 1), (0, 1, 0), "XYZ", (-1, 1, 1)),
    "neck": Anatomy((0, 0, 1), (0, 1, 0), "XYZ", (-1, 1, 1)),
    "head": Anatomy((0, 0, 1), (0, 1, 0), "XYZ", (-1, 1, 1)),
    "shoulder": Anatomy((0, 1, 0), (0, 1, 0), "XYZ", (1, -1, 1), reference=_ARM_DOWN),
    "elbow": Anatomy((0, 1, 0), (0, 0, 1), "XYZ", (1, 0, 0)),
    "wrist": Anatomy((0, 1, 0), (0, 0, 1), "XZY", (1, -1, -1)),
    "hip": Anatomy((0, 0, -1), (0, 1, 0), "XYZ", (1, -1, 1)),
    "knee": Anatomy((0, 0, -1), (0, -1, 0), "XYZ", (-1, 0, 0)),
    "ankle": Anatomy((0, 0, -1), (0, 1, 0), "XYZ", (1, -1, 1)),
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
    return CARDAN + GLOBE[:2] if node.endswith("shoulder") else CARDAN


# --- Cardan angles --------------------------------------------------------------------------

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


def _cardan(r: np.ndarray, order: str) -> np.ndarray:
    """Intrinsic Tait-Bryan angles (radians, (..., 3)) with R = Ri(a) Rj(b) Rk(c)."""
    i, j, k = ("XYZ".index(axis) for axis in order)
    s = 1.0 if (j - i) % 3 == 1 else -1.0  # cyclic order, or not
    m = _elements(r)
    b = np.arcsin(np.clip(s * m(i, k), -1.0, 1.0))
    a = np.arctan2(-s * m(j, k), m(k, k))
    c = np.arctan2(-s * m(i, j), m(i, i))
    return np.stack((a, b, c), axis=-1)


def _elements(r: np.ndarray):
    """Entry (row, column) of the rotation matrices of ``r``, one at a time: the Cardan angles
    need five of the nine, and building only those keeps a long motion's angles fast."""
    w, *v = np.moveaxis(quat.normalize(r), -1, 0)

    def entry(row: int, column: int) -> np.ndarray:
        if row == column:
            return 1.0 - 2.0 * (v[0] ** 2 + v[1] ** 2 + v[2] ** 2 - v[row] ** 2)
        third = 3 - row - column
        sign = 1.0 if (column - row) % 3 == 1 else -1.0
        return 2.0 * (v[row] * v[column] - sign * w * v[third])

    return entry


def _from_cardan(angles: np.ndarray, order: str) -> np.ndarray:
    axes = [np.eye(3)["XYZ".index(axis)] for axis in order]
    r = quat.from_axis_angle(axes[0], angles[..., 0])
    for n in (1, 2):
        r = quat.multiply(r, quat.from_axis_angle(axes[n], angles[..., n]))
    return r


def anatomical(node: str, q: ArrayLike) -> np.ndarray:
    """Clinical angles (degrees, (..., 3): flexion, abduction, rotation) of articulations
    (..., 4); a hinge's abduction and rotation are 0."""
    kind = anatomy(node)
    q = np.asarray(q, dtype=float)
    return np.degrees(_cardan(_relative(node, q), kind.order)) * np.array(kind.signs) + 0.0


def articulation(node: str, angles: ArrayLike) -> np.ndarray:
    """The articulation (..., 4) of clinical angles (degrees, (..., 3)); a hinge uses flexion
    only."""
    kind = anatomy(node)
    angles = np.radians(np.asarray(angles, dtype=float)) * np.array(kind.signs)
    return _absolute(node, _from_cardan(angles, kind.order))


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

def clinical_angles(articulations: ArrayLike, up: str = MODEL_UP) -> dict[str, np.ndarray]:
    """``ANGLE_LABELS`` -> (frames, 3) degrees, from (frames, 15, 4) articulations.

    The pelvis is the root's orientation relative to the lab's axes, upright
    along the lab's vertical ``up`` (as the fit decided it, the animation's
    ``screen[1]``: "+Z", "+Y" ...).
    """
    articulations = np.asarray(articulations, dtype=float)
    key = up.strip().upper()
    key = key if key[:1] in "+-" else "+" + key
    index, sign = axis(key)
    upright = quat.arc(sign * np.eye(3)[index], Z)  # turns the lab's vertical onto the model's
    out = {}
    for label in ANGLE_LABELS:
        node, mirrored = ANGLE_SOURCES[label]
        q = articulations[:, INDEX[node]]
        if node == "back" and key != "+Z":
            q = quat.multiply(upright, q)
        angles = anatomical(node, q)
        out[label] = angles * np.array([1.0, -1.0, -1.0]) if mirrored else angles
    return out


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
