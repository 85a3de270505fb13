"""The OpenSim model's coordinates: one list read by the ``.osim`` and the ``.mot`` writers.

``back`` is free: three translations (metres) and three rotations; knees and
elbows are pins about their X axis; every other joint is a ball, three
rotations in the files' one sequence (``axes.SEQUENCE``: Y, then Z, then X).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..skeleton import KINDS, LABELS, NODES

HINGES = ("left_knee", "right_knee", "left_elbow", "right_elbow")
_ANGLE = {"Y": 0, "Z": 1, "X": 2}  # where each axis sits in the (a, b, c) of the sequence


@dataclass(frozen=True)
class Coordinate:
    name: str  # the column in the .mot, the Coordinate in the .osim
    node: str
    kind: str  # "rotation" (degrees in the .mot) or "translation" (metres)
    axis: str  # "X", "Y" or "Z", in the joint's frame
    column: int  # 0-2: which of the joint's angles (a, b, c) or of the root's x, y, z


def coordinates() -> tuple[Coordinate, ...]:
    """Every coordinate in the model's order (the .mot's columns after ``time``)."""
    out = [Coordinate(f"back_t{axis.lower()}", "back", "translation", axis, i)
           for i, axis in enumerate("XYZ")]
    for node in NODES:
        axes = "X" if node in HINGES else "YZX"
        out += [Coordinate(f"{node}_r{axis.lower()}", node, "rotation", axis, _ANGLE[axis])
                for axis in axes]
    return tuple(out)


# Joint centres alone leave each body's turn about its own segment free (a straight knee
# says nothing of the thigh's twist; a leaf's centre nothing of its turn at all), so the
# .trc and the .osim also carry, per body, a point a little along the body's X axis.
AXIS_POINT = 0.1  # metres along X (the hinge axis at knees and elbows)


def axis_label(label: str) -> str:
    """The axis point's name: ``LKJC`` -> ``LKJC_X``."""
    return f"{label}_X"


def axis_markers() -> tuple[tuple[str, int, tuple[float, float, float]], ...]:
    """Every axis point as ``(name, node index, place in the node's frame)``: one along X
    on each body, and on a leaf (ankle, wrist, head: no child to fix its turn about X) one
    along Y too, ``LAJC_Y``."""
    along_x = [(axis_label(label), i, (AXIS_POINT, 0.0, 0.0)) for i, label in enumerate(LABELS)]
    along_y = [(f"{label}_Y", i, (0.0, AXIS_POINT, 0.0)) for i, label in enumerate(LABELS)
               if KINDS[i] == "leaf"]
    return tuple(along_x + along_y)
