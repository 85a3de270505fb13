"""One tidy table for pandas: ``pd.read_csv(path)`` with no arguments reads it whole.

Columns: ``frame`` (the C3D frame number), ``time`` (seconds, frame 1 at 0),
the joint centres in millimetres in the lab's own axes as ``LABEL_x``,
``LABEL_y``, ``LABEL_z`` (``LKJC_x`` ...), then Plug-in Gait's angle outputs of
the tree in degrees as ``NAME_x`` ... (``LKneeAngles_x`` ...). A joint the fit left out of a frame
is an empty field, which pandas reads as NaN.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from itertools import chain

import numpy as np

from ..angles import animation_angles, animation_progression
from ..errors import ArmsAnimationError
from ..pipeline import Animation
from ..skeleton import LABELS
from . import text
from .names import extra_markers
from .parallel import in_order
from .stream import write_blocks

POSITION_DECIMALS = 4  # mm
ANGLE_DECIMALS = 4  # degrees


def write_csv(path: str | os.PathLike, animation: Animation,
              markers: Mapping[str, np.ndarray] | None = None) -> tuple[str, ...]:
    """Write the table; ``markers`` (label -> (frames, 3) m) are added after our joints."""
    if animation.frames == 0:
        raise ArmsAnimationError(f"{animation.name}: the motion has no frames to write")
    warnings = list(animation.warnings)
    labels = list(LABELS)
    names, extra, warning = extra_markers(markers, taken=LABELS)
    warnings += [warning] if warning else []
    labels += names
    progression = animation_progression(animation)
    angle_names = list(animation_angles(animation, slice(0, 1), progression))
    header = ["frame", "time"] + [f"{label}_{a}" for label in labels for a in "xyz"] \
        + [f"{name}_{a}" for name in angle_names for a in "xyz"]
    decimals = [0, 6] + [POSITION_DECIMALS] * (3 * len(labels)) \
        + [ANGLE_DECIMALS] * (3 * len(angle_names))
    write_blocks(path, _chunks(header, animation, extra, decimals, progression))
    return tuple(warnings)


def _chunks(header, animation, extra, decimals, progression):
    yield (",".join(header) + "\n").encode("ascii")

    columns = len(decimals)
    points = 3 * (len(LABELS) + (0 if extra is None else extra.shape[1]))
    tables = text.Tables(columns)

    def table(start: int) -> np.ndarray:
        stop = min(start + text.BLOCK, animation.frames)
        values = tables.take(stop - start)
        number = animation.first_frame + np.arange(start, stop)
        values[:, 0] = number
        values[:, 1] = (number - 1) / animation.fps
        centres = values[:, 2:2 + points].reshape(stop - start, -1, 3)
        np.multiply(animation.positions[start:stop], 1000.0, out=centres[:, :len(LABELS)])
        if extra is not None:
            np.multiply(extra[start:stop], 1000.0, out=centres[:, len(LABELS):])
        if animation.valid is not None:
            centres[:, :len(LABELS)][~animation.valid[start:stop]] = np.nan
        angles = animation_angles(animation, slice(start, stop), progression)
        for column, angle in enumerate(angles.values()):  # a component at a time: its rows
            for axis in range(3):                          # are contiguous, the table's not
                values[:, 2 + points + 3 * column + axis] = angle[:, axis]
        return values

    # the angles (many short numpy calls) in this thread, the text on the other cores
    filled = map(table, range(0, animation.frames, text.BLOCK))
    yield from chain.from_iterable(
        in_order(lambda values: tables.pieces(values, decimals, b","), filled))
