"""Plug-in Gait's 26 angle outputs as one table: parent, child, Cardan sequence, signs per side.

Each output is the child's frame seen in the parent's, decomposed in the
given sequence (α, β, γ = a0, a1, a2, degrees), then signed and offset per
side so that it reads as Nexus writes it: flexion, abduction and internal
rotation positive on both sides, the trunk's angles mirrored on the left.
Sources: Vicon, *Plug-in Gait Reference Guide* (output angles); Baker 2001,
"Pelvic angles: a mathematically rigorous definition"; pyCGM ``pyCGM.py``
(``getangle``, ``getHeadangle``, ``getPelangle``); pyCGM2 ``cgm.py`` (the
shoulder's X-Y-Z sequence, the spine measured with the thorax as parent).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from .fast import dot
from .rotations import Angles, Entries, about_x, about_y, decompose, relative_entries, wrap_once

SIDES = (("left", "L"), ("right", "R"))
_TERM = re.compile(r"^(?P<pre>-?\d+)?(?P<sign>[+-])?a(?P<index>[012])(?P<post>[+-]\d+)?$")


@dataclass(frozen=True)
class Component:
    """One written component: ``sign · a[index] + offset`` degrees."""

    index: int
    sign: float
    offset: float

    @classmethod
    def parse(cls, text: str) -> Component:
        """``"a0"``, ``"-a1"``, ``"-a0-90"``, ``"180-a2"``, ``"a2+180"`` as a Component."""
        m = _TERM.match(text.replace(" ", ""))
        if m is None or (m["pre"] and m["post"]):
            raise ValueError(f"not a component: {text!r}")
        offset = float(m["pre"] or m["post"] or 0.0)
        return cls(int(m["index"]), -1.0 if m["sign"] == "-" else 1.0, offset)


@dataclass(frozen=True)
class Output:
    """One row of the table: ``{L,R}{name}Angles`` = signs(sequence(parentᵀ · child))."""

    name: str
    parent: str
    child: str
    sequence: str
    left: tuple[Component, Component, Component]
    right: tuple[Component, Component, Component]

    def label(self, letter: str) -> str:
        return f"{letter}{self.name}Angles"

    def signs(self, side: str) -> tuple[Component, Component, Component]:
        return self.left if side == "left" else self.right


def _row(name: str, parent: str, child: str, sequence: str, left: str, right: str) -> Output:
    def parse(text: str) -> tuple[Component, Component, Component]:
        a, b, c = (Component.parse(t) for t in text.split(","))
        return a, b, c

    return Output(name, parent, child, sequence, parse(left), parse(right))


# "progression", "pelvis", "thorax", "head" are the body's; the others each side's own.
OUTPUTS: tuple[Output, ...] = (
    _row("Pelvis", "progression", "pelvis", "YXZ", "a0, a1, -a2", "a0, -a1, a2"),
    _row("Hip", "pelvis", "femur", "YXZ", "-a0, -a1, -a2", "-a0, a1, a2"),
    _row("Knee", "femur", "tibia", "YXZ", "a0, -a1, -a2", "a0, a1, a2"),
    _row("Ankle", "tibia", "foot", "YXZ", "-a0-90, -a2, -a1", "-a0-90, a2, a1"),
    _row("FootProgress", "progression", "foot", "YXZ", "a0, a2, -a1", "a0, -a2, a1"),
    _row("Shoulder", "thorax", "humerus", "XYZ", "-a1, a0+180, 180-a2", "-a1, -a0-180, a2+180"),
    _row("Elbow", "humerus", "radius", "YXZ", "a0, a2, a1", "a0, a2, a1"),
    _row("Wrist", "radius", "hand", "YXZ", "a0, -a1, -a2", "a0, a1, a2"),
    _row("Spine", "thorax", "pelvis", "YXZ", "a0+180, -a1, 180-a2", "a0+180, a1, a2+180"),
    _row("Thorax", "progression", "thorax", "YXZ", "a0+180, -a1, a2+180", "a0+180, a1, 180-a2"),
    _row("Neck", "head", "thorax", "YXZ", "180-a0, -a1, a2+180", "180-a0, a1, 180-a2"),
    _row("Head", "progression", "head", "YXZ", "-a0, a1, -a2", "-a0, -a1, a2"),
)
BODY_SEGMENTS = ("progression", "pelvis", "thorax", "head")

# The ankle's angle to the floor, not a joint's: asin(-z_tibia · z_foot), one component.
ABS_ANKLE = "AbsAnkleAngle"

LABELS: tuple[str, ...] = tuple(
    label for output in OUTPUTS for _, letter in SIDES for label in (output.label(letter),)
) + tuple(f"{letter}{ABS_ANKLE}" for _, letter in SIDES)


def output_angles(output: Output, side: str, parent: np.ndarray, child: np.ndarray
                  ) -> np.ndarray:
    """``(frames, 3)`` degrees of one output on one side, from the two segment frames."""
    return entry_angles(output, side, relative_entries(parent, child))


def entry_angles(output: Output, side: str, m: Entries, raw: Angles | None = None
                 ) -> np.ndarray:
    """``(frames, 3)`` degrees of one output on one side from the entries ``m`` of
    parentᵀ · child; ``raw``: their Cardan angles where the caller has them (both sides
    of a body output read the same two frames)."""
    if raw is None:
        raw = decompose(output.sequence, m)
    raw = _unlocked(output, side, m, raw)
    out = np.empty((3,) + np.shape(raw[0]))  # each component one contiguous row
    for k, c in enumerate(output.signs(side)):
        value = np.degrees(raw[c.index], out=out[k])
        if c.sign < 0:
            np.negative(value, out=value)
        if c.offset:
            out[k] = wrap_once(value + c.offset)
    # a negated angle of exactly 180 reads -180: Nexus's range is (-180, 180]
    out[out == -180.0] = 180.0
    return np.moveaxis(out, 0, -1)


# |sin| of the middle angle above this is the gimbal lock: within 0.001 degrees of +-90;
# the middle angle comes from arcsin, so the same test reads on the angle itself
_LOCK = 1.0 - 1e-10
_LOCK_ANGLE = float(np.arcsin(_LOCK))


def _unlocked(output: Output, side: str, m: Entries, raw: Angles) -> Angles:
    """The Cardan angles with a reading chosen where the middle one is at +-90 degrees.

    There the first and third axes coincide and only their sum (or difference)
    is defined: the first angle is set where its written component reads 0 and
    the third (about the child segment's own axis) takes the whole turn, as
    the shoulder's globe angles do at their pole. Markers never land exactly
    on it; the tree's neutral arm (shoulder flexion 90) does.
    """
    lock = np.abs(raw[1]) > _LOCK_ANGLE
    if not lock.any():
        return raw
    first = next(c for c in output.signs(side) if c.index == 0)
    a = np.radians(-first.offset * first.sign)
    whole = np.stack([np.stack([np.broadcast_to(m(i, j), lock.shape)[lock] for j in range(3)],
                               axis=-1) for i in range(3)], axis=-2)  # M where locked
    if output.sequence == "XYZ":  # Rx(-a) M = Ry(b) Rz(c)
        n = np.swapaxes(about_x(a), -1, -2) @ whole
        c = np.arctan2(n[..., 1, 0], n[..., 1, 1])
    else:  # YXZ: Ry(-a) M = Rx(b) Rz(c)
        n = np.swapaxes(about_y(a), -1, -2) @ whole
        c = np.arctan2(-n[..., 0, 1], n[..., 0, 0])
    first_angle, third = np.array(raw[0], dtype=float), np.array(raw[2], dtype=float)
    first_angle[lock], third[lock] = a, c
    return first_angle, raw[1], third


def abs_ankle_angle(tibia: np.ndarray, foot: np.ndarray) -> np.ndarray:
    """``(frames, 3)`` degrees: (asin(-z_tibia · z_foot), 0, 0), the foot's own frame as used."""
    return abs_ankle_of(dot(tibia[..., 2], foot[..., 2]))


def abs_ankle_of(along: np.ndarray) -> np.ndarray:
    """``abs_ankle_angle`` from ``z_tibia · z_foot``."""
    first = np.degrees(np.arcsin(-np.clip(along, -1.0, 1.0)))
    zeros = np.where(np.isnan(first), np.nan, 0.0)
    return np.moveaxis(np.stack((first, zeros, zeros)), 0, -1)
