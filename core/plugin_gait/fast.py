"""Vector operations on ``(frames, 3)`` arrays for the segment frames.

``dot``, ``cross`` and ``unit`` are the core's (:mod:`..vectors`, written out
per component for speed); here the two the frames need besides. NaN in, NaN out.
"""

from __future__ import annotations

import numpy as np

from ..vectors import cross, dot, unit

__all__ = ["axes", "cross", "dot", "orthogonal", "unit"]


def orthogonal(v: np.ndarray, to: np.ndarray) -> np.ndarray:
    """``v`` without its part along the unit vector ``to``."""
    return v - dot(v, to)[..., None] * to


def axes(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """The frame ``(..., 3, 3)`` whose columns are ``x``, ``y``, ``z``."""
    out = np.empty(np.broadcast_shapes(np.shape(x), np.shape(y), np.shape(z)) + (3,))
    out[..., 0], out[..., 1], out[..., 2] = x, y, z
    return out
