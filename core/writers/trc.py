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
from pathlib import Path

import numpy as np

from .. import quaternion as quat
from ..model import evaluate
from ..pipeline import Animation
from ..skeleton import LABELS
from . import text
from .axes import file_motion, lab_to_file
from .coordinates import AXIS_POINT, axis_label
from .names import safe_names
from .stream import write_blocks

DECIMALS = 4  # 0.1 micrometre in mm: far below any marker's noise


def write_trc(path: str | os.PathLike, animation: Animation,
              markers: Mapping[str, np.ndarray] | None = None) -> tuple[str, ...]:
    """Write the 15 joint centres, their axis points ``LABEL_X`` (``coordinates``), and
    ``markers`` (label -> (frames, 3) m in the lab) if given."""
    motion = file_motion(animation)
    warnings = list(motion.warnings)
    lab = lab_to_file(animation.screen)
    labels = list(LABELS) + [axis_label(label) for label in LABELS]
    points = [motion.positions, axis_points(animation) @ lab.T]
    if markers:
        names, warning = safe_names(list(markers), taken=labels)
        if warning:
            warnings.append(warning)
        labels += names
        points.append(np.stack([np.asarray(v, float) for v in markers.values()], 1) @ lab.T)
    everything = np.concatenate(points, axis=1) * 1000.0
    write_blocks(path, _chunks(Path(path).name, animation, labels, everything))
    return tuple(warnings)


def axis_points(animation: Animation) -> np.ndarray:
    """``(frames, 15, 3)`` metres in the lab: each joint centre moved ``AXIS_POINT`` along its
    body's X axis; NaN where the fit left the joint out."""
    root = None if animation.root is None else np.nan_to_num(animation.root)
    art = np.where(np.isfinite(animation.articulations), animation.articulations, 0.0)
    art[~np.isfinite(animation.articulations).all(axis=2)] = (1.0, 0.0, 0.0, 0.0)
    _, turns = evaluate(art, animation.offsets, root)
    points = animation.positions + quat.rotate(turns, np.array([AXIS_POINT, 0.0, 0.0]))
    if animation.valid is not None:
        points = np.where(animation.valid[..., None], points, np.nan)
    return points


def _chunks(name: str, animation: Animation, labels: list[str], points: np.ndarray):
    frames, count = points.shape[:2]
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
    for start in range(0, frames, text.BLOCK):
        block = points[start : start + text.BLOCK].reshape(-1, 3 * count)
        number = animation.first_frame + np.arange(start, start + len(block))
        time = (number - 1) / animation.fps  # the C3D's clock: frame 1 at 0 s
        yield text.rows(np.column_stack((number, time, block)), decimals, b"\t")
