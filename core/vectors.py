"""Tiny vector helpers over the last axis, every frame at once; NaN in, NaN out.

numpy only: this also runs inside Blender, which ships no scipy.
"""

from __future__ import annotations

import numpy as np


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a · b`` of 3-vectors along the last axis, written out per component.

    numpy's general reductions (``norm``, ``cross``, ``einsum``) pay a large
    overhead on such thin arrays; these forms are 2-4 times faster per call,
    which counts with some hundred calls per frame (Plug-in Gait's angles).
    """
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a × b`` of 3-vectors along the last axis (see :func:`dot` for why not ``np.cross``)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def unit(v: np.ndarray) -> np.ndarray:
    """``v / |v|`` along the last axis; NaN where ``v`` is zero or NaN."""
    v = np.asarray(v, dtype=float)
    squared = dot(v, v) if v.shape[-1] == 3 else np.einsum("...i,...i->...", v, v)
    with np.errstate(invalid="ignore", divide="ignore"):
        return v / np.sqrt(squared)[..., None]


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
