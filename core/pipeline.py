"""The one path for the data: motion -> articulations -> positions.

The CLI, the add-on and the headless scripts all call ``build``; only what
they do with the result (a C3D file, Blender bones, frames) differs.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import motion as motions
from .anthropometry import DEFAULT_STATURE, check_stature, offsets
from .errors import ArmsAnimationError
from .model import positions
from .vertical import MODEL_SCREEN


@dataclass(frozen=True)
class Animation:
    name: str
    fps: float
    stature: float
    articulations: np.ndarray  # (frames, 15, 4), unit quaternions [w, x, y, z]
    positions: np.ndarray  # (frames, 15, 3), metres
    offsets: np.ndarray  # (15, 3), metres: the neutral pose (a stature's, or a subject's)
    warnings: tuple[str, ...] = ()
    # A fitted recording also carries where it came from (docs/fitting.md):
    root: np.ndarray | None = None  # (frames, 3) metres, lab frame; None: at the origin
    valid: np.ndarray | None = None  # (frames, 15) bool; None: every sample valid
    first_frame: int = 1  # the number of the first frame in a C3D file
    screen: tuple[str, str] = MODEL_SCREEN  # POINT:X_SCREEN, Y_SCREEN: the lab's vertical second
    events: tuple[tuple[str, str, float], ...] = ()  # (context, label, seconds): foot strikes ...
    source: str | None = None  # the recording's file, where a fit read one: its C3D keeps it

    @property
    def frames(self) -> int:
        return self.articulations.shape[0]


def build(
    source: str | Path | motions.Motion,
    stature: float | None = None,
    fps: float | None = None,
    frames: int | None = None,
    clamp: bool = False,
) -> Animation:
    """Load (a built-in name, a path or a parsed Motion), retime, limit, evaluate.

    Stature: the argument, else the motion file's, else the default 1.75 m; a
    fitted motion's own offsets and root translation stand instead.
    """
    motion = source if isinstance(source, motions.Motion) else motions.load(source)
    if fps is not None or frames is not None:
        motion = motions.retime(motion, fps, frames)
    if stature is not None and motion.offsets is not None:
        raise ArmsAnimationError(f"{motion.source}: has the subject's own offsets; a stature "
                                 "does not apply to it", option="stature")
    if stature is not None:
        try:
            height = check_stature(stature)
        except ArmsAnimationError as error:
            raise ArmsAnimationError(str(error), option="stature") from None
    else:
        height = motion.stature or DEFAULT_STATURE
    node_offsets = offsets(height) if motion.offsets is None else motion.offsets
    articulations, warnings = motions.articulations(motion, clamp)
    root = motions.root_positions(motion)
    return Animation(motion.name, motion.fps, height, articulations,
                     positions(articulations, node_offsets, root), node_offsets,
                     tuple(warnings), root=root, first_frame=motion.first_frame,
                     screen=motion.screen)
