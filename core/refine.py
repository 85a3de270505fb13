"""Refine a fit: least-squares joint-centre error per frame, every frame at once.

Levenberg-Marquardt with the subject's offsets fixed and the root free (SPEC
section 11): per frame 25 unknowns (the root's translation, a rotation of
each of the six ball joints, the flexion of each of the four hinges) against
the 45 coordinates of the 15 measured centres. Each step turns a joint's
whole subtree about the joint, so the Jacobian is a cross product per
(joint, descendant) pair; the 25 x 25 normal equations of all frames are
solved in one batched call. No Python loop runs over frames.
"""

from __future__ import annotations

import numpy as np

from . import quaternion as quat
from .model import evaluate
from .skeleton import INDEX, NODES, PARENT_INDEX

BALLS = tuple(INDEX[n] for n in ("back", "neck", "left_hip", "right_hip", "left_shoulder",
                                 "right_shoulder"))
HINGES = tuple(INDEX[n] for n in ("left_knee", "right_knee", "left_elbow", "right_elbow"))
UNKNOWNS = 3 + 3 * len(BALLS) + len(HINGES)
ITERATIONS = 8  # from the closed form, a few steps settle the optimum (to < 1 um on the trial)
X = np.array([1.0, 0.0, 0.0])


def _descendants(i: int) -> list[int]:
    found = [j for j in range(len(NODES)) if PARENT_INDEX[j] == i]
    return found + [k for j in found for k in _descendants(j)]


DESCENDANTS = {i: np.array(sorted(_descendants(i))) for i in BALLS + HINGES}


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
        jacobian = _jacobian(place, turn)  # (n, 45, 25)
        weighted = jacobian * np.repeat(weight, 3, axis=1)[..., None]
        normal = np.einsum("nra,nrb->nab", weighted, jacobian)
        gradient = np.einsum("nra,nr->na", weighted, (place - target).reshape(len(t), -1))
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
    """d(positions)/d(unknowns) ``(n, 45, 25)`` at the current pose."""
    n = len(place)
    jac = np.zeros((n, len(NODES), 3, UNKNOWNS))
    jac[:, :, :, :3] = np.eye(3)
    for b, joint in enumerate(BALLS):
        below = DESCENDANTS[joint]
        v = place[:, below] - place[:, joint, None]  # d/d(omega) of (omega x v) = -[v]x
        block = np.zeros(v.shape + (3,))
        block[..., 0, 1], block[..., 0, 2] = v[..., 2], -v[..., 1]
        block[..., 1, 0], block[..., 1, 2] = -v[..., 2], v[..., 0]
        block[..., 2, 0], block[..., 2, 1] = v[..., 1], -v[..., 0]
        jac[:, below, :, 3 + 3 * b : 6 + 3 * b] = block
    for h, joint in enumerate(HINGES):
        below = DESCENDANTS[joint]
        axis = quat.rotate(turn[:, PARENT_INDEX[joint]], X)
        v = place[:, below] - place[:, joint, None]
        column = 3 + 3 * len(BALLS) + h
        jac[:, below, :, column : column + 1] = np.cross(axis[:, None], v)[..., None]
    return jac.reshape(n, 3 * len(NODES), UNKNOWNS)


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
