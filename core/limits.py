"""Anatomical ranges of motion (docs/model.md, anatomical limits): check or clamp articulations.

Angles are anatomical, measured from the anatomical position (arms hanging,
palms forward), not from the neutral pose: an identity shoulder articulation
(arm forward) is already 90 degrees of flexion.

Ranges, in degrees: limbs from I. A. Kapandji, *The Physiology of the Joints*,
vol. 1 (upper limb) and vol. 2 (lower limb), 6th ed., Churchill Livingstone
2007-2010; the spine and neck from the American Academy of Orthopaedic
Surgeons, *Joint Motion: Method of Measuring and Recording* (1965), as
tabulated in C. C. Norkin and D. J. White, *Measurement of Joint Motion*.
The root (``back``) orients the whole body and has no limit.

Each joint's articulation is split into where its segment points (the swing:
flexion/extension, abduction/adduction) and the turn about the segment
(the twist: medial/lateral rotation, pronation/supination).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import angles
from . import quaternion as quat

_TOLERANCE = 1e-6  # degrees: round-off on a key exactly at a limit is not a violation
# A fit from millimetre positions has more round-off (a straight arm reads 1e-4 deg past 0):
# half the messages' 0.1 deg, so nothing reported as a violation ever prints as within.
FIT_TOLERANCE = 0.05


@dataclass(frozen=True)
class JointRange:
    """A joint's range; a ball joint's maximum elevation depends on the plane it rises in.

    Where the segment points and which way is front come from ``angles.axes``.
    """

    twist: tuple[float, float]  # lateral rotation / supination (-), medial / pronation (+)
    hinge: tuple[float, float] | None = None  # flexion range of a hinge joint
    deviation: float = 0.0  # a hinge's sideways play
    # A ball joint's limits by plane: abduction, flexion, adduction, extension.
    planes: tuple[float, float, float, float] | None = None


# A hinge bends in one plane, but measured and fitted elbows and knees leave it a little (the
# elbow's carrying angle, about 10 to 15 degrees of valgus; the knee's play when flexed, Kapandji
# vols. 1 and 2): 10 degrees is our tolerance for that, not a tabulated range.
_HINGE_PLAY = 10.0

RANGES: dict[str, JointRange] = {
    "neck": JointRange((-45, 45), planes=(35, 80, 35, 25)),
    "head": JointRange((-60, 60), planes=(45, 45, 45, 45)),
    "shoulder": JointRange((-80, 100), planes=(180, 180, 30, 50)),
    "elbow": JointRange((-90, 85), hinge=(0, 145), deviation=_HINGE_PLAY),
    # The tree's forearm does not turn about itself (the elbow is a hinge), so the hand's turn
    # about it carries the forearm's supination 90 and pronation 85 (Kapandji), measured from
    # the tree's hand, thumb up: Plug-in Gait's wrist rotation 90 (0 is the palm forward).
    "wrist": JointRange((-90, 85), planes=(15, 85, 45, 85)),
    "hip": JointRange((-60, 40), planes=(45, 120, 30, 20)),
    "knee": JointRange((-40, 30), hinge=(0, 140), deviation=_HINGE_PLAY),
    "ankle": JointRange((-20, 20), planes=(20, 30, 20, 50)),
}

NAMES = {
    "neck": ("lateral flexion", "flexion", "lateral flexion", "extension", "rotation", "rotation"),
    "head": ("lateral flexion", "flexion", "lateral flexion", "extension", "rotation", "rotation"),
    "shoulder": ("abduction", "flexion", "adduction", "extension",
                 "medial rotation", "lateral rotation"),
    "elbow": (None, "flexion", None, "hyperextension", "pronation", "supination"),
    "wrist": ("radial deviation", "flexion", "ulnar deviation", "extension",
              "rotation", "rotation"),
    "hip": ("abduction", "flexion", "adduction", "extension",
            "medial rotation", "lateral rotation"),
    "knee": (None, "flexion", None, "hyperextension", "medial rotation", "lateral rotation"),
    "ankle": ("eversion", "dorsiflexion", "inversion", "plantarflexion", "rotation", "rotation"),
}


def joint_range(node: str) -> JointRange | None:
    """The range of ``left_elbow``, ``neck`` ...; ``None`` for the unlimited root."""
    return RANGES.get(node.removeprefix("left_").removeprefix("right_"))


# Near a reachable pole (arm straight up) every plane is allowed. Within 15 degrees of the
# vertical the plane of elevation says little (at 165 degrees the hand of a 1.75 m person is
# 15 cm from the vertical through the shoulder: 5 cm sideways turn the plane by 20), while the
# table's planes there disagree by 150 degrees (adduction 30, abduction 180). 15 degrees is our
# choice, not a tabulated value.
_OVERHEAD = 15.0


def _plane_limit(plane: np.ndarray, elevation: np.ndarray, spec: JointRange) -> np.ndarray:
    """The highest elevation allowed in each plane, interpolated between the table's planes.

    All planes meet at the pole; where some plane reaches it (shoulder flexion
    and abduction, 180), a cap around it is allowed from any side, so "arm
    overhead, a little toward the head" is not read as 179 degrees of adduction.
    """
    abduction, flexion, adduction, extension = spec.planes
    limit = np.interp(plane, [-180, -90, 0, 90, 180],
                      [adduction, extension, abduction, flexion, adduction])
    if max(spec.planes) >= 180:
        limit = np.where(elevation >= 180 - _OVERHEAD, 180.0, limit)
    return limit


def violations(node: str, q: np.ndarray, tolerance: float = _TOLERANCE) -> dict[int, str]:
    """Which articulations of ``(n, 4)`` are out of range, and why; empty when all are within.

    ``tolerance`` (degrees) past a limit is not a violation: ``FIT_TOLERANCE`` for a fit.
    """
    found = _checks(node, np.atleast_2d(q), tolerance)
    if not found:
        return {}
    bad = np.flatnonzero(np.logical_or.reduce([mask for mask, _ in found]))
    return {int(i): "; ".join(say(i) for mask, say in found if mask[i]) for i in bad}


def outside(node: str, q: np.ndarray, tolerance: float = _TOLERANCE) -> np.ndarray:
    """``(n,)`` True where an articulation is out of range: ``violations`` without the words."""
    q = np.atleast_2d(q)
    found = _checks(node, q, tolerance)
    return np.logical_or.reduce([m for m, _ in found]) if found else np.zeros(len(q), bool)


def _checks(node: str, q: np.ndarray, tolerance: float = _TOLERANCE) -> list:
    """(mask, message for index i) for each way ``(n, 4)`` articulations leave the range."""
    spec = joint_range(node)
    if spec is None:
        return []
    names = NAMES[node.removeprefix("left_").removeprefix("right_")]
    direction, twist = angles.swing_twist(node, q)
    found: list[tuple[np.ndarray, object]] = []  # (mask, message for index i)
    if spec.hinge is not None:
        flexion, deviation = angles.hinge_bend(node, direction)
        low, high = spec.hinge
        found += [
            (flexion > high + tolerance,
             lambda i: f"{names[1]} {flexion[i]:.1f} deg exceeds {high:g}"),
            (flexion < low - tolerance,
             lambda i: f"{names[3]} {low - flexion[i]:.1f} deg (the joint does not bend "
                       f"backward; range {low:g} to {high:g})"),
            (np.abs(deviation) > spec.deviation + tolerance,
             lambda i: f"sideways bend {abs(deviation[i]):.1f} deg exceeds "
                       f"{spec.deviation:g} (a hinge bends in one plane)"),
        ]
    else:
        elevation, plane = angles.elevation_plane(node, direction)
        limit = _plane_limit(plane, elevation, spec)
        labels = np.array(names[:4])[np.round((plane % 360) / 90).astype(int) % 4]
        labels = np.where(np.abs(plane) > 135, names[2], labels)
        found.append((elevation > limit + tolerance,
                      lambda i: f"{labels[i]} {_exceeds(elevation[i], limit[i])}"))
    lateral, medial = spec.twist
    found += [
        (twist > medial + tolerance,
         lambda i: f"{names[4]} {twist[i]:.1f} deg exceeds {medial:g}"),
        (twist < lateral - tolerance,
         lambda i: f"{names[5]} {-twist[i]:.1f} deg exceeds {-lateral:g}"),
    ]
    return found


def _exceeds(value: float, limit: float) -> str:
    """``20.9 deg exceeds 20.8``: both alike, with the digits that tell them apart."""
    digits = 1
    while digits < 3 and f"{value:.{digits}f}" == f"{limit:.{digits}f}":
        digits += 1
    return f"{value:.{digits}f} deg exceeds {limit:.{digits}f}"


def clamp(node: str, q: np.ndarray) -> np.ndarray:
    """The nearest in-range articulation (same plane, limited angles) for each of ``(n, 4)``."""
    spec = joint_range(node)
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if spec is None:
        return q
    frame = angles.axes(node)
    direction, twist = angles.swing_twist(node, q)
    turn = quat.from_axis_angle(frame.axis, np.radians(-twist * frame.sign))
    if spec.hinge is not None:
        flexion = np.arctan2(direction @ frame.front, direction @ frame.axis)
        flexion = np.clip(flexion, *np.radians(spec.hinge))
        deviation = np.arcsin(np.clip(direction @ frame.lateral, -1, 1))
        deviation = np.clip(deviation, -np.radians(spec.deviation), np.radians(spec.deviation))
        target = np.cos(deviation)[:, None] * (
            np.cos(flexion)[:, None] * frame.axis + np.sin(flexion)[:, None] * frame.front
        ) + np.sin(deviation)[:, None] * frame.lateral
        swing = quat.arc(frame.axis, target)
    else:
        swing = _limit_swing(quat.multiply(quat.multiply(q, quat.conjugate(frame.reference)),
                                           quat.conjugate(turn)), frame, spec)
    turn = quat.from_axis_angle(frame.axis, np.radians(-np.clip(twist, *spec.twist) * frame.sign))
    limited = quat.multiply(quat.multiply(swing, turn), frame.reference)
    outside = np.zeros(len(q), dtype=bool)
    outside[list(violations(node, q))] = True
    return np.where(outside[:, None], limited, q)


def _limit_swing(swing: np.ndarray, frame: angles.Axes, spec: JointRange) -> np.ndarray:
    """Cut a swing (a rotation about an axis across the segment) to the plane's elevation limit.

    The plane comes from the swing's own axis, which stays defined even when the
    segment points straight against its anatomical direction.
    """
    swing = np.where(swing[:, :1] < 0, -swing, swing)
    sine = np.linalg.norm(swing[:, 1:], axis=1)
    fallback = np.cross(frame.axis, frame.front)
    pivot = np.where(sine[:, None] > 1e-12, swing[:, 1:] / np.maximum(sine, 1e-300)[:, None],
                     fallback)
    rise = np.cross(pivot, frame.axis)  # where the swing carries the segment
    plane = np.degrees(np.arctan2(rise @ frame.front, rise @ frame.lateral))
    elevation = np.degrees(2.0 * np.arctan2(sine, swing[:, 0]))
    limit = _plane_limit(plane, elevation, spec)
    return quat.from_axis_angle(pivot, np.radians(np.minimum(elevation, limit)))

