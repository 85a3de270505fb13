"""Rotation matrices over frames: segment frames, their relative rotation, Cardan angles.

A segment frame is a ``(frames, 3, 3)`` array whose columns are the segment's
x, y, z axes in lab coordinates. Plug-in Gait reports a joint as the Cardan
angles of the child's frame seen in the parent's: mostly in the order
Y-X-Z (flexion about y first), the shoulder in X-Y-Z (Vicon, *Plug-in Gait
Reference Guide*; Baker 2001; pyCGM2's ``cgm.py`` chooses the sequences).
"""

from __future__ import annotations

import numpy as np


def axes(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """The frame whose columns are ``x``, ``y``, ``z`` (each ``(..., 3)``)."""
    return np.stack((x, y, z), axis=-1)


def relative(parent: np.ndarray, child: np.ndarray) -> np.ndarray:
    """``parentᵀ · child``: the child's axes in the parent's coordinates, frame by frame."""
    return np.einsum("...ji,...jk->...ik", parent, child)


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


def yxz(m: np.ndarray) -> np.ndarray:
    """``(α, β, γ)`` radians with ``m = Ry(α)·Rx(β)·Rz(γ)``, shape ``(..., 3)``."""
    with np.errstate(invalid="ignore"):
        beta = np.arcsin(np.clip(-m[..., 1, 2], -1.0, 1.0))
    return np.stack((np.arctan2(m[..., 0, 2], m[..., 2, 2]), beta,
                     np.arctan2(m[..., 1, 0], m[..., 1, 1])), axis=-1)


def xyz(m: np.ndarray) -> np.ndarray:
    """``(a, b, c)`` radians with ``m = Rx(a)·Ry(b)·Rz(c)``, shape ``(..., 3)``."""
    with np.errstate(invalid="ignore"):
        b = np.arcsin(np.clip(m[..., 0, 2], -1.0, 1.0))
    return np.stack((np.arctan2(-m[..., 1, 2], m[..., 2, 2]), b,
                     np.arctan2(-m[..., 0, 1], m[..., 0, 0])), axis=-1)


SEQUENCES = {"YXZ": yxz, "XYZ": xyz}


def wrap_degrees(angles: np.ndarray) -> np.ndarray:
    """Angles in degrees brought to (-180, 180]."""
    wrapped = np.mod(angles + 180.0, 360.0) - 180.0
    return np.where(wrapped == -180.0, 180.0, wrapped)
