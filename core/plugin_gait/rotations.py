"""Rotation matrices over frames: segment frames, their relative rotation, Cardan angles.

A segment frame is a ``(frames, 3, 3)`` array whose columns are the segment's
x, y, z axes in lab coordinates. Plug-in Gait reports a joint as the Cardan
angles of the child's frame seen in the parent's: mostly in the order
Y-X-Z (flexion about y first), the shoulder in X-Y-Z (Vicon, *Plug-in Gait
Reference Guide*; Baker 2001; pyCGM2's ``cgm.py`` chooses the sequences).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..vectors import dot


def relative(parent: np.ndarray, child: np.ndarray) -> np.ndarray:
    """``parentᵀ · child``: the child's axes in the parent's coordinates, frame by frame."""
    return np.matmul(np.swapaxes(parent, -1, -2), child)


def turned(frame: np.ndarray, turn: np.ndarray) -> np.ndarray:
    """``frame · turn`` for every frame, ``turn`` one constant rotation (3, 3)."""
    return (frame.reshape(-1, 3) @ turn).reshape(frame.shape)


def about_y(angle: np.ndarray | float) -> np.ndarray:
    """Ry(angle), frame by frame where ``angle`` is an array (radians)."""
    c, s = np.cos(angle), np.sin(angle)
    zero, one = np.zeros_like(c), np.ones_like(c)
    return np.stack((np.stack((c, zero, s), -1), np.stack((zero, one, zero), -1),
                     np.stack((-s, zero, c), -1)), -2)


def about_x(angle: np.ndarray | float) -> np.ndarray:
    """Rx(angle), frame by frame where ``angle`` is an array (radians)."""
    c, s = np.cos(angle), np.sin(angle)
    zero, one = np.zeros_like(c), np.ones_like(c)
    return np.stack((np.stack((one, zero, zero), -1), np.stack((zero, c, -s), -1),
                     np.stack((zero, s, c), -1)), -2)


def about_z(angle: np.ndarray | float) -> np.ndarray:
    """Rz(angle), frame by frame where ``angle`` is an array (radians)."""
    c, s = np.cos(angle), np.sin(angle)
    zero, one = np.zeros_like(c), np.ones_like(c)
    return np.stack((np.stack((c, -s, zero), -1), np.stack((s, c, zero), -1),
                     np.stack((zero, zero, one), -1)), -2)


Angles = tuple[np.ndarray, np.ndarray, np.ndarray]


def _yxz(m: Callable[[int, int], np.ndarray]) -> Angles:
    beta = np.arcsin(np.clip(-m(1, 2), -1.0, 1.0))  # NaN stays NaN, quietly
    return np.arctan2(m(0, 2), m(2, 2)), beta, np.arctan2(m(1, 0), m(1, 1))


def _xyz(m: Callable[[int, int], np.ndarray]) -> Angles:
    b = np.arcsin(np.clip(m(0, 2), -1.0, 1.0))
    return np.arctan2(-m(1, 2), m(2, 2)), b, np.arctan2(-m(0, 1), m(0, 0))


def yxz(m: np.ndarray) -> np.ndarray:
    """``(α, β, γ)`` radians with ``m = Ry(α)·Rx(β)·Rz(γ)``, shape ``(..., 3)``."""
    return np.stack(_yxz(lambda i, j: m[..., i, j]), axis=-1)


def xyz(m: np.ndarray) -> np.ndarray:
    """``(a, b, c)`` radians with ``m = Rx(a)·Ry(b)·Rz(c)``, shape ``(..., 3)``."""
    return np.stack(_xyz(lambda i, j: m[..., i, j]), axis=-1)


Entries = Callable[[int, int], np.ndarray]  # (i, j) -> that entry of a rotation, every frame


def relative_entries(parent: np.ndarray, child: np.ndarray) -> Entries:
    """The entries of ``parentᵀ · child`` one at a time: (i, j) is the parent's axis i
    dotted with the child's axis j (a copy into a frames-last layout costs more than the
    strided reads it would save)."""
    return lambda i, j: dot(parent[..., :, i], child[..., :, j])


def decompose(sequence: str, m: Entries) -> Angles:
    """The Cardan angles (radians, three arrays) in ``sequence`` ("YXZ" or "XYZ") of the
    rotation whose entries ``m`` gives: only the five entries each sequence reads are made
    (the whole product would cost more than the angles)."""
    return {"YXZ": _yxz, "XYZ": _xyz}[sequence](m)


SEQUENCES = ("YXZ", "XYZ")


def wrap_once(angles: np.ndarray) -> np.ndarray:
    """Angles within (-540, 540] degrees brought to (-180, 180] (one turn at most)."""
    return np.where(angles > 180.0, angles - 360.0,
                    np.where(angles <= -180.0, angles + 360.0, angles))
