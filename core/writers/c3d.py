"""An ``Animation`` as C3D: the 15 joint centres, and the clinical angles on request.

Everything the file needs comes from the animation: its rate, first frame,
screen axes (the lab's vertical), events, and the valid mask (a joint the fit
left out of a frame is written invalid, residual -1).
"""

from __future__ import annotations

import os

import numpy as np

from ..pipeline import Animation
from ..plugin_gait.points import AnglePoints


def write_animation(path: str | os.PathLike, animation: Animation, *,
                    angles: bool | AnglePoints | None = False) -> None:
    """Write ``animation`` to ``path`` atomically, with angle points (degrees) on request.

    ``angles``: True for Plug-in Gait's outputs from the tree (LHipAngles ...); the
    ``AnglePoints`` a fit made (Plug-in Gait's from markers, each with its
    DESCRIPTION, and any PROCESSING entries a calibration computed) to write those.
    """
    from ..c3d.writer import write_c3d

    points = animation.positions
    if animation.valid is not None:
        points = np.where(animation.valid[..., None], points, np.nan)
    values, descriptions, processing = None, None, None
    if isinstance(angles, AnglePoints):
        values = angles.values if angles.values else None
        descriptions, processing = angles.descriptions, angles.processing
    elif angles:  # Plug-in Gait's outputs, the tree's segments standing in for the markers'
        from ..angles import animation_angles
        from ..plugin_gait.points import FROM_TREE

        values = animation_angles(animation)
        descriptions = dict.fromkeys(values, FROM_TREE)
    write_c3d(path, points, animation.fps, first_frame=animation.first_frame,
              screen=animation.screen, angles=values, events=animation.events,
              angle_descriptions=descriptions, processing=processing)
