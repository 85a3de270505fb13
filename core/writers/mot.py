"""The fitted coordinates as an OpenSim ``.mot`` motion: what the ``.osim`` model replays.

A header of ``key=value`` lines closed by ``endheader``, then ``time`` and one
column a coordinate of the model (``coordinates``), tab-separated: rotations
in degrees (``inDegrees=yes``), the root's translations in metres. A knee or
elbow is a pin in the model: a turn off its axis (none in a fit, whose hinges
are pure) cannot be written and is said in a warning.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..pipeline import Animation
from ..skeleton import INDEX, LABELS
from . import text
from .axes import file_motion
from .coordinates import HINGES, coordinates
from .stream import write_blocks

DECIMALS = 6
OFF_AXIS = 0.01  # degrees: a hinge turned further off its axis is worth a warning


def write_mot(path: str | os.PathLike, animation: Animation) -> tuple[str, ...]:
    """Write the coordinates of every frame to ``path``; the warnings to show."""
    motion = file_motion(animation)
    warnings = list(motion.warnings)
    off = [LABELS[INDEX[h]] for h in HINGES
           if np.abs(motion.angles[:, INDEX[h], :2]).max() > OFF_AXIS]
    if off:
        warnings.append(f"{', '.join(off)}: turned off the hinge axis; the .mot keeps only "
                        "the turn about it")
    columns = coordinates()
    values = np.empty((animation.frames, len(columns)))
    for k, c in enumerate(columns):
        source = motion.root[:, c.column] if c.kind == "translation" \
            else motion.angles[:, INDEX[c.node], c.column]
        values[:, k] = source
    time = (animation.first_frame - 1 + np.arange(animation.frames)) / animation.fps
    header = "\n".join((Path(path).name, "version=1", f"nRows={animation.frames}",
                        f"nColumns={len(columns) + 1}", "inDegrees=yes", "endheader",
                        "time\t" + "\t".join(c.name for c in columns))) + "\n"
    write_blocks(path, _chunks(header, np.column_stack((time, values))))
    return tuple(warnings)


def _chunks(header: str, table: np.ndarray):
    yield header.encode("ascii")
    for start in range(0, len(table), text.BLOCK):
        yield text.rows(table[start : start + text.BLOCK], DECIMALS, b"\t")
