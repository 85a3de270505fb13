"""Quaternions as numpy arrays of shape (..., 4), scalar first: ``[w, x, y, z]``.

Every function broadcasts over leading axes, so a whole animation (frames x
joints) is one call. Rotation follows the paper: ``v' = q v q^-1`` (eq. 2, 6);
composition ``(p q) v (p q)^-1`` applies ``q`` first (eq. 3, 7).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

# Above this |cos| (ends less than 3.6 degrees apart) SLERP's 1/sin grows large, and normalised
# LERP is within 6e-5 degrees of it (at t = 0.21, the worst): far inside the 0.01 degrees the
# angles are held to, so LERP stands in.
_PARALLEL = 0.9995
# SLERP's block in quaternions (512 KiB per (n, 4) temporary): in benchmarks/slerp_block.py
# 4,096 to 65,536 time alike, 1,024 and 262,144 are about 1.2x slower, one pass 1.5x.
_BLOCK = 16384


def identity(shape: tuple[int, ...] = ()) -> np.ndarray:
    """Identity quaternions of the given leading shape."""
    q = np.zeros(shape + (4,))
    q[..., 0] = 1.0
    return q


def multiply(p: ArrayLike, q: ArrayLike) -> np.ndarray:
    """Hamilton product ``p q`` (rotate by ``q``, then by ``p``)."""
    p, q = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
    return np.stack(multiply_components(np.moveaxis(p, -1, 0), np.moveaxis(q, -1, 0)), axis=-1)


def multiply_components(p, q) -> tuple:
    """The Hamilton product on component arrays ``(w, x, y, z)``: the one place it is written.

    The fast evaluator keeps each component a contiguous array; this form lets it
    skip the stacking that ``multiply`` does around it.
    """
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return (
        pw * qw - px * qx - py * qy - pz * qz,
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
    )


def conjugate(q: ArrayLike) -> np.ndarray:
    """``[w, -v]``: the inverse of a unit quaternion."""
    return np.asarray(q, dtype=float) * np.array([1.0, -1.0, -1.0, -1.0])


def norm(q: ArrayLike) -> np.ndarray:
    return np.linalg.norm(np.asarray(q, dtype=float), axis=-1)


def inverse(q: ArrayLike) -> np.ndarray:
    """``q^-1 = conj(q) / |q|^2`` (eq. 4), for any non-zero quaternion."""
    q = np.asarray(q, dtype=float)
    return conjugate(q) / np.sum(q * q, axis=-1, keepdims=True)


def normalize(q: ArrayLike) -> np.ndarray:
    """Scale to unit norm; callers refuse zero or non-finite input before this."""
    q = np.asarray(q, dtype=float)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def from_axis_angle(axis: ArrayLike, angle: ArrayLike) -> np.ndarray:
    """``[cos(a/2), sin(a/2) u]`` (eq. 5); ``angle`` in radians, ``axis`` any non-zero length."""
    axis = np.asarray(axis, dtype=float)
    unit = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    half = 0.5 * np.asarray(angle, dtype=float)[..., None]
    return np.concatenate((np.cos(half), np.sin(half) * unit), axis=-1)


def to_axis_angle(q: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Unit axis and angle in [0, pi] (the shorter way round); identity gives axis X."""
    q = normalize(q)
    q = np.where(q[..., :1] < 0, -q, q)
    vector = q[..., 1:]
    sine = np.linalg.norm(vector, axis=-1)
    angle = 2.0 * np.arctan2(sine, q[..., 0])
    safe = np.where(sine[..., None] > 1e-12, vector / np.maximum(sine, 1e-300)[..., None], 0.0)
    axis = np.where(sine[..., None] > 1e-12, safe, np.array([1.0, 0.0, 0.0]))
    return axis, angle


def rotate(q: ArrayLike, v: ArrayLike) -> np.ndarray:
    """``q [0, v] q^-1`` for unit ``q`` (eq. 2, 6), without building quaternion ``v``."""
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    return np.stack(rotate_components(np.moveaxis(q, -1, 0), np.moveaxis(v, -1, 0)), axis=-1)


def rotate_components(q, v) -> tuple:
    """``q v q^-1`` on component arrays: ``v + w t + u x t`` with ``t = 2 u x v``."""
    w, x, y, z = q
    vx, vy, vz = v
    tx, ty, tz = 2.0 * (y * vz - z * vy), 2.0 * (z * vx - x * vz), 2.0 * (x * vy - y * vx)
    return (vx + w * tx + (y * tz - z * ty), vy + w * ty + (z * tx - x * tz),
            vz + w * tz + (x * ty - y * tx))


def to_matrix(q: ArrayLike) -> np.ndarray:
    """3x3 rotation matrices (..., 3, 3) of unit quaternions."""
    w, x, y, z = np.moveaxis(normalize(q), -1, 0)
    return np.stack(
        (
            np.stack((1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)), -1),
            np.stack((2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)), -1),
            np.stack((2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)), -1),
        ),
        axis=-2,
    )


def from_matrix(m: ArrayLike) -> np.ndarray:
    """Unit quaternions (w >= 0) of rotation matrices; Shepperd's method, stable everywhere."""
    m = np.asarray(m, dtype=float)
    trace = m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2]
    # Four candidate solutions, each accurate where its pivot is largest.
    candidates = np.stack(
        (
            np.stack((1 + trace, m[..., 2, 1] - m[..., 1, 2],
                      m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]), -1),
            np.stack((m[..., 2, 1] - m[..., 1, 2], 1 + 2 * m[..., 0, 0] - trace,
                      m[..., 0, 1] + m[..., 1, 0], m[..., 0, 2] + m[..., 2, 0]), -1),
            np.stack((m[..., 0, 2] - m[..., 2, 0], m[..., 0, 1] + m[..., 1, 0],
                      1 + 2 * m[..., 1, 1] - trace, m[..., 1, 2] + m[..., 2, 1]), -1),
            np.stack((m[..., 1, 0] - m[..., 0, 1], m[..., 0, 2] + m[..., 2, 0],
                      m[..., 1, 2] + m[..., 2, 1], 1 + 2 * m[..., 2, 2] - trace), -1),
        ),
        axis=-2,
    )
    pivots = np.stack((trace, m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]), -1)
    best = np.take_along_axis(candidates, np.argmax(pivots, -1)[..., None, None], -2)[..., 0, :]
    q = normalize(best)
    return np.where(q[..., :1] < 0, -q, q)


def dot(p: ArrayLike, q: ArrayLike) -> np.ndarray:
    return np.sum(np.asarray(p, dtype=float) * np.asarray(q, dtype=float), axis=-1)


def slerp(q0: ArrayLike, q1: ArrayLike, t: ArrayLike) -> np.ndarray:
    """Spherical interpolation of unit quaternions on the shorter arc, ``t`` in [0, 1].

    ``q`` and ``-q`` are one rotation, so ``q1`` is flipped into ``q0``'s
    hemisphere; nearly parallel ends use normalised LERP, where ``sin`` would
    divide by almost zero. Long inputs go through in cache-sized blocks.
    """
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
    t = np.asarray(t, dtype=float)
    shape = np.broadcast_shapes(q0.shape[:-1], q1.shape[:-1], t.shape)
    q0 = np.broadcast_to(q0, shape + (4,)).reshape(-1, 4)
    q1 = np.broadcast_to(q1, shape + (4,)).reshape(-1, 4)
    t = np.broadcast_to(t, shape).reshape(-1)
    out = np.empty((len(t), 4))
    for start in range(0, len(t), _BLOCK):
        block = slice(start, start + _BLOCK)
        out[block] = _slerp(q0[block], q1[block], t[block])
    return out.reshape(shape + (4,))


def _slerp(q0: np.ndarray, q1: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``(n, 4)`` ends, ``(n,)`` fractions: Shoemake's formula with the LERP fallback."""
    cosine = np.einsum("ij,ij->i", q0, q1)
    sign = np.where(cosine < 0, -1.0, 1.0)  # the shorter arc
    cosine = np.minimum(np.abs(cosine), 1.0)
    theta = np.arccos(cosine)
    near = cosine > _PARALLEL
    inverse_sine = 1.0 / np.where(near, 1.0, np.sin(theta))
    w0 = np.where(near, 1.0 - t, np.sin((1.0 - t) * theta) * inverse_sine)
    w1 = np.where(near, t, np.sin(t * theta) * inverse_sine) * sign
    q = w0[:, None] * q0 + w1[:, None] * q1
    if near.any():  # only LERP leaves the unit sphere
        q[near] /= np.linalg.norm(q[near], axis=1, keepdims=True)
    return q


def same_hemisphere(q: ArrayLike, axis: int = 0) -> np.ndarray:
    """Flip signs along ``axis`` so each quaternion is within 90 degrees of the one before.

    Blender interpolates the four channels separately; a sign jump between
    neighbouring keys would spin the bone the long way round.
    """
    q = np.moveaxis(np.array(q, dtype=float), axis, 0)
    flips = np.sum(q[1:] * q[:-1], axis=-1) < 0
    signs = np.concatenate((np.ones((1,) + flips.shape[1:]), np.where(flips, -1.0, 1.0)))
    signs = np.cumprod(signs, axis=0)
    return np.moveaxis(q * signs[..., None], 0, axis)


def arc(a: ArrayLike, b: ArrayLike) -> np.ndarray:
    """The shortest rotation taking one unit vector ``a`` to each unit ``b`` (..., 3).

    Opposite vectors have no unique shortest arc: the half turn about an axis
    across ``a`` (across X where ``a`` is not close to X, else across Y) stands in.
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    half = a + b
    length = np.linalg.norm(half, axis=-1, keepdims=True)
    opposite = length[..., 0] < 1e-9
    half = np.where(opposite[..., None], 0.0, half / np.maximum(length, 1e-300))
    q = np.concatenate((np.sum(half * a, axis=-1)[..., None], np.cross(a, half)), axis=-1)
    pivot = np.cross(a, (1.0, 0.0, 0.0) if abs(a[0]) < 0.9 else (0.0, 1.0, 0.0))
    flip = np.concatenate(([0.0], pivot / np.linalg.norm(pivot)))
    return np.where(opposite[..., None], flip, q)
