"""The joint centres (and, on request, other points) as an OpenSim ``.trc`` marker file.

The layout OpenSim's TRCFileAdapter reads: the ``PathFileType`` line, the
eight keys and their values, ``Frame#``/``Time`` and the labels (each over its
three columns), ``X1 Y1 Z1 ...``, a blank line, then one tab-separated row a
frame; a point missing from a frame is three empty fields. Coordinates are in
millimetres in the files' Y-up frame (``axes``), the same frame as the
``.osim`` model, so inverse kinematics needs no rotation of the data. Each
joint centre ``LKJC`` ... comes with its axis point ``LKJC_X``: what the
centres alone leave free (a thigh's twist over a straight knee), it fixes.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from itertools import chain
from pathlib import Path

import numpy as np

from .. import quaternion as quat
from ..model import component_major, lab_turns
from ..pipeline import Animation
from ..skeleton import LABELS
from . import text
from .axes import file_motion
from .coordinates import axis_markers
from .names import extra_markers
from .parallel import in_order
from .stream import write_blocks

DECIMALS = 4  # 0.1 micrometre in mm: far below any marker's noise


def write_trc(path: str | os.PathLike, animation: Animation,
              markers: Mapping[str, np.ndarray] | None = None) -> tuple[str, ...]:
    """Write the 15 joint centres, their axis points (``LABEL_X``, and ``LABEL_Y`` on the
    leaves: ``coordinates.axis_markers``), and
    ``markers`` (label -> (frames, 3) m in the lab) if given."""
    motion = file_motion(animation)
    warnings = list(motion.warnings)
    labels = list(LABELS) + [name for name, _, _ in axis_markers()]
    names, extra, warning = extra_markers(markers, taken=labels)
    warnings += [warning] if warning else []
    labels += names
    write_blocks(path, _chunks(Path(path).name, animation, motion, labels, extra))
    return tuple(warnings)


def axis_points(animation: Animation, start: int = 0, stop: int | None = None) -> np.ndarray:
    """``(n, markers, 3)`` metres in the lab for frames ``start:stop``: each axis point of
    ``axis_markers`` on its body; NaN where the fit left the joint out."""
    span = slice(start, stop)
    art = np.array(animation.articulations[span], dtype=float)
    art[~np.isfinite(art).all(axis=2)] = (1.0, 0.0, 0.0, 0.0)
    nodes = [node for _, node, _ in axis_markers()]
    places = np.array([place for _, _, place in axis_markers()]).T[..., None]  # (3, m, 1)
    turn = lab_turns(component_major(art))
    turns = np.array([turn(node) for node in nodes]).transpose(1, 0, 2)  # (4, markers, n)
    points = np.stack(quat.rotate_components(turns, places), axis=-1).transpose(1, 0, 2)
    points += animation.positions[span][:, nodes]
    if animation.valid is not None:
        points[~animation.valid[span][:, nodes]] = np.nan
    return points


def _chunks(name: str, animation: Animation, motion, labels: list[str], extra):
    frames, count = animation.frames, len(labels)
    rate = f"{animation.fps:g}"
    header = [
        f"PathFileType\t4\t(X/Y/Z)\t{name}",
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
        "OrigDataStartFrame\tOrigNumFrames",
        f"{rate}\t{rate}\t{frames}\t{count}\tmm\t{rate}\t{animation.first_frame}\t{frames}",
        "Frame#\tTime\t" + "\t".join(f"{label}\t\t" for label in labels).rstrip("\t"),
        "\t\t" + "\t".join(f"X{i}\tY{i}\tZ{i}" for i in range(1, count + 1)),
        "",
    ]
    yield ("\n".join(header) + "\n").encode("utf-8")
    decimals = [0, 6] + [DECIMALS] * (3 * count)
    lab = motion.lab

    tables = text.Tables(len(decimals))

    def block(start: int) -> list[bytes]:  # positions only: no Euler angles to make
        stop = min(start + text.BLOCK, frames)
        values = tables.take(stop - start)
        number = animation.first_frame + np.arange(start, stop)
        values[:, 0] = number
        values[:, 1] = (number - 1) / animation.fps  # the C3D's clock: frame 1 at 0 s
        points = values[:, 2:].reshape(stop - start, -1, 3)
        centres = np.array(animation.positions[start:stop], dtype=float)
        if animation.valid is not None:
            centres[~animation.valid[start:stop]] = np.nan
        parts = [centres, axis_points(animation, start, stop)]
        if extra is not None:
            parts.append(extra[start:stop])
        at = 0
        for part in parts:  # in the file's axes, in millimetres
            np.matmul(part, lab.T * 1000.0, out=points[:, at:at + part.shape[1]])
            at += part.shape[1]
        return tables.pieces(values, decimals, b"\t")

    yield from chain.from_iterable(in_order(block, range(0, frames, text.BLOCK)))
