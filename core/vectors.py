"""Tiny vector helpers over the last axis, every frame at once; NaN in, NaN out.

numpy only: this also runs inside Blender, which ships no scipy.
"""

from __future__ import annotations

import numpy as np


def unit(v: np.ndarray) -> np.ndarray:
    """``v / |v|`` along the last axis; NaN where ``v`` is zero or NaN."""
    v = np.asarray(v, dtype=float)
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 0, v / n, np.nan)


def midpoint(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The point halfway between two markers: a medial/lateral pair straddles the joint's axis.

    Used for the knee (femoral epicondyles), ankle (malleoli), elbow (humeral
    epicondyles) and wrist (radial and ulnar styloids), as in CAST (Cappozzo et
    al. 1995) and the ISB recommendations (Wu et al. 2002, 2005).
    """
    return (np.asarray(a, dtype=float) + np.asarray(b, dtype=float)) / 2.0


def mean_point(*points: np.ndarray) -> np.ndarray:
    """The mean of several markers; NaN in a frame where any of them is missing.

    A mean of fewer markers would move the point (the head from four head
    markers), so none is taken.
    """
    return np.mean(np.stack([np.asarray(p, dtype=float) for p in points]), axis=0)


def median_distance(a: np.ndarray, b: np.ndarray) -> float:
    """The median over frames of ``|a - b|``; NaN when no frame has both."""
    d = np.linalg.norm(np.asarray(a) - np.asarray(b), axis=-1)
    return float(np.nanmedian(d)) if np.isfinite(d).any() else float("nan")
