"""Level feet on the lab's floor for a take whose fit leaves an ankle unturned.

Without Plug-in Gait's foot markers the fit has no foot (the ankle is a leaf
of the tree, its articulation the identity), so drawn as it is the foot box
turns with the shank and its toe or heel digs into the floor at every step.
Where every articulation of an ankle is the identity, that ankle is keyed
instead to keep the foot level,
pointing where the shank faces, and the foot box reaches down to the floor
from the subject's own lowest ankle height; the joint positions (and a C3D
exported from Blender) do not change: the ankle moves no joint. An ankle the
fit turned with a measured foot is keyed as fitted.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..core import quaternion as quat
from ..core.model import evaluate
from ..core.pipeline import Animation
from ..core.skeleton import INDEX, PARENT_INDEX

ANKLES = ("left_ankle", "right_ankle")


def unturned(animation: Animation) -> tuple[str, ...]:
    """The ankles the fit left at the identity in every frame (no foot fitted)."""
    out = []
    for ankle in ANKLES:
        turns = animation.articulations[:, INDEX[ankle]]
        known = turns[np.isfinite(turns).all(axis=-1)]
        if len(known) and np.allclose(np.abs(known[:, 0]), 1.0, atol=1e-9):
            out.append(ankle)
    return tuple(out)


def level_feet(animation: Animation) -> Animation:
    """The animation with each unturned ankle turned so the foot stays level and faces the
    shank's way (the articulations only; positions and everything else as they were)."""
    level = unturned(animation)
    if not level or animation.root is None:
        return animation
    articulations = animation.articulations.copy()
    with np.errstate(invalid="ignore"):  # NaN where the fit left a joint above out
        _, turns = evaluate(articulations, animation.offsets)
    for ankle in level:
        shank = turns[:, PARENT_INDEX[INDEX[ankle]]]
        forward = quat.rotate(shank, (0.0, 1.0, 0.0))
        yaw = np.arctan2(-forward[:, 0], forward[:, 1])
        flat = quat.from_axis_angle((0.0, 0.0, 1.0), yaw)
        local = quat.multiply(quat.conjugate(shank), flat)
        keep = np.isfinite(local).all(axis=-1)  # elsewhere the foot goes with the held shank
        articulations[keep, INDEX[ankle]] = local[keep]
    return dataclasses.replace(animation, articulations=articulations)


def foot_height(animation: Animation) -> float | None:
    """The subject's lowest ankle height above the lab's floor (z = 0), or None."""
    if animation.root is None:
        return None
    z = animation.positions[:, [INDEX[a] for a in ANKLES], 2]
    z = z[np.isfinite(z)]
    return float(z.min()) if len(z) and z.min() > 0 else None
