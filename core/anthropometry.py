"""Segment lengths from stature, and the neutral pose built from them
(docs/model.md, the neutral pose).

Fractions of stature H from D. A. Winter, *Biomechanics and Motor Control of
Human Movement*, 4th ed., Wiley 2009, Fig. 4.1 (after Drillis and Contini):
shoulder height 0.818, eye 0.936, greater trochanter (hip) 0.530, knee 0.285,
ankle 0.039, shoulder width 0.259, hip width 0.191, upper arm 0.186,
forearm 0.146. The root ``back`` sits at the waist level of that figure, 0.630.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import ArmsAnimationError
from .skeleton import NODES

DEFAULT_STATURE = 1.75
MIN_STATURE, MAX_STATURE = 0.5, 2.75  # metres: a newborn to the tallest on record

# Heights (fractions of H) of Winter's landmarks used here.
_SHOULDER, _EYE, _WAIST, _HIP, _KNEE, _ANKLE = 0.818, 0.936, 0.630, 0.530, 0.285, 0.039
SHOULDER_WIDTH, HIP_WIDTH = 0.259, 0.191
UPPER_ARM, FOREARM = 0.186, 0.146
ANKLE_HEIGHT = _ANKLE  # ankle joint centre above the floor: where a renderer puts the ground


def check_stature(stature: float, where: str = "stature") -> float:
    """Return the stature as a float, or refuse a value no human has."""
    try:
        value = float(stature)
    except (TypeError, ValueError):
        raise ArmsAnimationError(f"{where}: {stature!r} is not a number") from None
    if not math.isfinite(value) or not MIN_STATURE <= value <= MAX_STATURE:
        raise ArmsAnimationError(
            f"{where}: {stature!r} m is not a plausible stature "
            f"(expected {MIN_STATURE}-{MAX_STATURE} m)"
        )
    return value


def offsets(stature: float = DEFAULT_STATURE) -> np.ndarray:
    """Each node's offset from its parent in metres, shape (15, 3); the root's is zero."""
    h = check_stature(stature)
    fraction = {
        "back": (0.0, 0.0, 0.0),
        "left_hip": (-HIP_WIDTH / 2, 0.0, _HIP - _WAIST),
        "left_knee": (0.0, 0.0, _KNEE - _HIP),
        "left_ankle": (0.0, 0.0, _ANKLE - _KNEE),
        "right_hip": (HIP_WIDTH / 2, 0.0, _HIP - _WAIST),
        "right_knee": (0.0, 0.0, _KNEE - _HIP),
        "right_ankle": (0.0, 0.0, _ANKLE - _KNEE),
        "neck": (0.0, 0.0, _SHOULDER - _WAIST),
        "head": (0.0, 0.0, _EYE - _SHOULDER),
        "left_shoulder": (-SHOULDER_WIDTH / 2, 0.0, 0.0),
        "left_elbow": (0.0, UPPER_ARM, 0.0),
        "left_wrist": (0.0, FOREARM, 0.0),
        "right_shoulder": (SHOULDER_WIDTH / 2, 0.0, 0.0),
        "right_elbow": (0.0, UPPER_ARM, 0.0),
        "right_wrist": (0.0, FOREARM, 0.0),
    }
    table = np.array([fraction[name] for name in NODES], dtype=float)
    return table * h
