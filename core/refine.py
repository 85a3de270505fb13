"""Refine a fit: least-squares joint-centre error per frame, every frame at once.

Levenberg-Marquardt with the subject's offsets fixed and the root free: per
frame 25 unknowns (the root's translation, a rotation of the root and of each
ball joint, the flexion of each hinge; the skeleton's kinds say which) against
the 45 coordinates of the 15 measured centres. Each step turns a joint's
whole subtree about the joint, so the Jacobian is a cross product per
(joint, descendant) pair; the 25 x 25 normal equations of all frames are
solved in one batched call. No Python loop runs over frames.
"""

from __future__ import annotations

import numpy as np

from . import quaternion as quat
from .model import evaluate
from .skeleton import INDEX, NODES, PARENT_INDEX, UNKNOWNS, of_kind

BALLS = tuple(INDEX[n] for n in of_kind("root", "ball"))  # the root turns as a ball
HINGES = tuple(INDEX[n] for n in of_kind("hinge"))
assert UNKNOWNS == 3 + 3 * len(BALLS) + len(HINGES)  # the layout of the steps below
ITERATIONS = 4  # from the closed form: within 0.003 mm RMSE of 12 steps on the Plug-in Gait trial
X = np.array([1.0, 0.0, 0.0])


def _descendants(i: int) -> list[int]:
    found = [j for j in range(len(NODES)) if PARENT_INDEX[j] == i]
    return found + [k for j in found for k in _descendants(j)]


_BELOW = {i: np.isin(np.arange(len(NODES)), _descendants(i)).astype(float)
          for i in BALLS + HINGES}  # 1 for the nodes a joint's turn moves


def refine(articulations: np.ndarray, root: np.ndarray, measured: np.ndarray,
           node_offsets: np.ndarray, iterations: int = ITERATIONS):
    """Better articulations and root for the frames the closed form fitted; NaN stays NaN."""
    art_out, root_out = articulations.copy(), root.copy()
    rows = np.flatnonzero(np.isfinite(root).all(axis=1))
    if not len(rows):
        return art_out, root_out
    art, t = articulations[rows].copy(), root[rows].copy()
    target = measured[rows]
    unknown = ~np.isfinite(art).all(axis=2)
    art[unknown] = (1.0, 0.0, 0.0, 0.0)
    start, _ = evaluate(articulations[rows], node_offsets, root[rows])
    weight = (np.isfinite(target).all(axis=2) & np.isfinite(start).all(axis=2)).astype(float)
    target = np.where(weight[..., None] > 0, target, 0.0)
    damping = np.full(len(rows), 1e-3)
    place, turn = evaluate(art, node_offsets, t)
    cost = _cost(place, target, weight)
    for _ in range(iterations):
        jt = _jacobian(place, turn)  # (n, 25, 45)
        weighted = jt * np.repeat(weight, 3, axis=1)[:, None, :]
        normal = weighted @ jt.transpose(0, 2, 1)  # batched matmul: far faster than einsum
        gradient = (weighted @ (place - target).reshape(len(t), -1, 1))[..., 0]
        diagonal = np.einsum("naa->na", normal)
        lifted = normal + (damping[:, None] * diagonal + 1e-12)[:, :, None] * np.eye(UNKNOWNS)
        step = -np.linalg.solve(lifted, gradient[..., None])[..., 0]
        new_art, new_t = _apply(art, t, turn, step)
        new_place, new_turn = evaluate(new_art, node_offsets, new_t)
        new_cost = _cost(new_place, target, weight)
        better = new_cost < cost
        art[better], t[better] = new_art[better], new_t[better]
        place[better], turn[better], cost[better] = (new_place[better], new_turn[better],
                                                     new_cost[better])
        damping = np.where(better, damping / 3.0, damping * 4.0)
    art[unknown] = np.nan
    art_out[rows], root_out[rows] = art, t
    return art_out, root_out


def _cost(place, target, weight):
    return np.einsum("nk,nk->n", weight, np.sum((place - target) ** 2, axis=2))


def _jacobian(place: np.ndarray, turn: np.ndarray) -> np.ndarray:
    """d(positions)/d(unknowns), transposed: ``(n, 25, 45)`` at the current pose.

    Turning joint j's subtree about axis e moves a descendant k by e x (p_k - p_j);
    a hinge turns about its parent's X axis. Each unknown's row is written over
    all 15 nodes at once, zero off the subtree (rows are contiguous: fast writes).
    """
    n = len(place)
    rows = np.zeros((n, UNKNOWNS, len(NODES), 3))
    for a in range(3):
        rows[:, a, :, a] = 1.0
    for b, joint in enumerate(BALLS):
        x, y, z = np.moveaxis((place - place[:, joint, None]) * _BELOW[joint][:, None], -1, 0)
        zero = np.zeros_like(x)
        rows[:, 3 + 3 * b : 6 + 3 * b] = np.stack((
            np.stack((zero, -z, y), -1), np.stack((z, zero, -x), -1),
            np.stack((-y, x, zero), -1)), axis=1)
    for h, joint in enumerate(HINGES):
        axis = quat.rotate(turn[:, PARENT_INDEX[joint]], X)
        v = (place - place[:, joint, None]) * _BELOW[joint][:, None]
        rows[:, 3 + 3 * len(BALLS) + h] = np.cross(axis[:, None], v)
    return rows.reshape(n, UNKNOWNS, 3 * len(NODES))


def _apply(art, t, turn, step):
    """Move each ball joint's subtree by its global rotation step, each hinge by its angle."""
    art = art.copy()
    for b, joint in enumerate(BALLS):
        omega = step[:, 3 + 3 * b : 6 + 3 * b]
        parent = PARENT_INDEX[joint]
        if parent >= 0:  # the step is global: in the parent's axes it is R^T omega
            omega = quat.rotate(quat.conjugate(turn[:, parent]), omega)
        art[:, joint] = quat.multiply(_exp(omega), art[:, joint])
    for h, joint in enumerate(HINGES):
        angle = 2.0 * np.arctan2(art[:, joint, 1], art[:, joint, 0])
        angle += step[:, 3 + 3 * len(BALLS) + h]
        art[:, joint] = quat.from_axis_angle(X, angle)
    return art, t + step[:, :3]


def _exp(omega: np.ndarray) -> np.ndarray:
    """The unit quaternion of rotation vector ``omega`` (safe at zero)."""
    angle = np.linalg.norm(omega, axis=-1, keepdims=True)
    half = 0.5 * angle
    scale = np.where(angle > 1e-12, np.sin(half) / np.maximum(angle, 1e-300), 0.5)
    return np.concatenate((np.cos(half), scale * omega), axis=-1)
