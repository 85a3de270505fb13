"""The fitted coordinates as an OpenSim ``.mot`` motion: what the ``.osim`` model replays.

A header of ``key=value`` lines closed by ``endheader``, then ``time`` and one
column a coordinate of the model (``coordinates``), tab-separated: rotations
in degrees (``inDegrees=yes``), the root's translations in metres. A knee or
elbow is a pin in the model: a turn off its axis (none in a fit, whose hinges
are pure) cannot be written and is said in a warning.
"""

from __future__ import annotations

import os
from itertools import chain
from pathlib import Path

import numpy as np

from ..pipeline import Animation
from ..skeleton import INDEX, LABELS
from . import text
from .axes import file_motion
from .coordinates import HINGES, coordinates
from .parallel import in_order
from .stream import write_blocks

DECIMALS = 6
OFF_AXIS = 0.01  # degrees: a hinge turned further off its axis is worth a warning


def write_mot(path: str | os.PathLike, animation: Animation) -> tuple[str, ...]:
    """Write the coordinates of every frame to ``path``; the warnings to show."""
    motion = file_motion(animation)
    warnings = list(motion.warnings)
    columns = coordinates()
    header = "\n".join((Path(path).name, "version=1", f"nRows={animation.frames}",
                        f"nColumns={len(columns) + 1}", "inDegrees=yes", "endheader",
                        "time\t" + "\t".join(c.name for c in columns))) + "\n"
    off: set[str] = set()
    write_blocks(path, _chunks(header, animation, motion, columns, off))
    if off:
        warnings.append(f"{', '.join(sorted(off))}: turned off the hinge axis; the .mot keeps "
                        "only the turn about it")
    return tuple(warnings)


def _chunks(header: str, animation: Animation, motion, columns, off: set[str]):
    yield header.encode("ascii")
    hinges = [INDEX[h] for h in HINGES]

    def block_text(block) -> list[bytes]:
        for h in hinges:
            if np.abs(block.angles[:, h, :2]).max() > OFF_AXIS:
                off.add(LABELS[h])
        values = np.empty((len(block.root), len(columns) + 1))
        values[:, 0] = (animation.first_frame - 1 + block.start
                        + np.arange(len(block.root))) / animation.fps
        for k, c in enumerate(columns, start=1):
            values[:, k] = block.root[:, c.column] if c.kind == "translation" \
                else block.angles[:, INDEX[c.node], c.column]
        return text.pieces(values, DECIMALS, b"\t")

    yield from chain.from_iterable(in_order(block_text, motion.blocks()))
