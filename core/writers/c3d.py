"""An ``Animation`` as C3D: the 15 joint centres, and the clinical angles on request.

Everything the file needs comes from the animation: its rate, first frame,
screen axes (the lab's vertical), events, and the valid mask (a joint the fit
left out of a frame is written invalid, residual -1).
"""

from __future__ import annotations

import os

import numpy as np

from ..pipeline import Animation


def write_animation(path: str | os.PathLike, animation: Animation, *,
                    angles: bool = False) -> None:
    """Write ``animation`` to ``path`` atomically; ``angles``: also LHipAngles ... (degrees)."""
    from ..c3d.writer import write_c3d

    points = animation.positions
    if animation.valid is not None:
        points = np.where(animation.valid[..., None], points, np.nan)
    clinical = None
    if angles:
        from ..angles import clinical_angles

        clinical = clinical_angles(animation.articulations, up=animation.screen[1])
    write_c3d(path, points, animation.fps, first_frame=animation.first_frame,
              screen=animation.screen, angles=clinical, events=animation.events)
