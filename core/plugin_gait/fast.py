"""Small vector operations on ``(frames, 3)`` arrays, written out per component.

numpy's general ``cross``, ``norm`` and ``einsum`` pay a large overhead per
call on such thin arrays; with 100,000 frames and some hundred operations per
frame these hand-written forms are several times faster (see
``docs/benchmarks.md``). NaN in, NaN out; a zero vector has no direction (NaN).
"""

from __future__ import annotations

import numpy as np


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise ``a · b``: ``(...)``."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise ``a × b``."""
    a, b = np.broadcast_arrays(a, b)
    out = np.empty(a.shape)
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def unit(v: np.ndarray) -> np.ndarray:
    """``v / |v|`` row-wise; NaN where ``v`` is zero or NaN.

    Quiet about 0/0 only inside ``np.errstate``: the model's entry points set
    it once for all frames (a context per call costs more than the division).
    """
    return v / np.sqrt(dot(v, v))[..., None]


def orthogonal(v: np.ndarray, to: np.ndarray) -> np.ndarray:
    """``v`` without its part along the unit vector ``to``."""
    return v - dot(v, to)[..., None] * to


def axes(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """The frame ``(..., 3, 3)`` whose columns are ``x``, ``y``, ``z``."""
    x, y, z = np.broadcast_arrays(x, y, z)
    out = np.empty(x.shape + (3,))
    out[..., 0], out[..., 1], out[..., 2] = x, y, z
    return out
