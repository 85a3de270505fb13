"""The paper's hierarchical model: nodes with an offset and an articulation.

``G(node) = G(parent) . Translate(offset) . Rotate(articulation)`` (SPEC section 2);
a node's position is the translation part of ``G(node)``.

Two evaluators share that rule. ``Node.update`` is the paper's recursion
(its Fig. 4) with 4x4 matrices, one frame at a time: the readable reference.
``positions`` evaluates every frame at once with quaternion arrays and is
what everything else calls; the tests hold the two to 1e-9 m.
"""

from __future__ import annotations

import numpy as np

from . import quaternion as quat
from .anthropometry import DEFAULT_STATURE, offsets
from .skeleton import CHILDREN, INDEX, NODES, PARENT_INDEX

_CHUNK = 4096  # frames per block in the fast path: keeps temporaries in cache


def translate(offset: np.ndarray) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, 3] = offset
    return matrix


def rotate(articulation: np.ndarray) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, :3] = quat.to_matrix(articulation)
    return matrix


class Node:
    """One joint: its offset from the parent, its articulation per frame, its children."""

    def __init__(self, name: str, offset: np.ndarray, frames: int) -> None:
        self.name = name
        self.initial_transformation = translate(offset)
        self.articulation = quat.identity((frames,))
        self.children: list[Node] = []
        self.position = np.zeros((frames, 3))

    def update(self, parent_transform: np.ndarray, frame: int) -> None:
        """Place this node at ``frame`` (0-based), then its children, recursively."""
        new_transform = (
            parent_transform @ self.initial_transformation @ rotate(self.articulation[frame])
        )
        self.position[frame] = new_transform[:3, 3]
        for child in self.children:
            child.update(new_transform, frame)


class HierarchicalModel:
    """The 15 nodes built into the paper's tree, rooted at ``back``."""

    def __init__(self, stature: float = DEFAULT_STATURE, frames: int = 1) -> None:
        table = offsets(stature)
        self.nodes = {name: Node(name, table[INDEX[name]], frames) for name in NODES}
        for name, node in self.nodes.items():
            node.children = [self.nodes[child] for child in CHILDREN[name]]
        self.back = self.nodes["back"]
        self.frames = frames

    def animate(self, articulations: np.ndarray) -> np.ndarray:
        """Run ``(frames, 15, 4)`` articulations frame by frame; ``(frames, 15, 3)`` positions."""
        for name, node in self.nodes.items():
            node.articulation = articulations[:, INDEX[name]]
        for frame in range(self.frames):
            self.back.update(np.eye(4), frame)
        return np.stack([self.nodes[name].position for name in NODES], axis=1)


def positions(articulations: np.ndarray, node_offsets: np.ndarray) -> np.ndarray:
    """All frames at once: ``(frames, 15, 4)`` unit articulations to ``(frames, 15, 3)`` metres."""
    articulations = np.asarray(articulations, dtype=float)
    frames = articulations.shape[0]
    out = np.empty((frames, len(NODES), 3))
    for start in range(0, frames, _CHUNK):
        block = articulations[start : start + _CHUNK]
        # (15, 4, frames): each quaternion component a contiguous row, so every
        # operation below runs over plain 1-D arrays that fit in cache.
        components = np.ascontiguousarray(block.transpose(1, 2, 0))
        out[start : start + _CHUNK] = _positions_block(components, node_offsets).transpose(2, 0, 1)
    return out


def _positions_block(art: np.ndarray, node_offsets: np.ndarray) -> np.ndarray:
    """The transform rule node by node (parents first), over the frames of one block."""
    place = np.empty((len(NODES), 3, art.shape[2]))
    rotation: dict[int, tuple[np.ndarray, ...]] = {}  # global rotation of nodes with children
    for i, parent in enumerate(PARENT_INDEX):
        if parent < 0:
            place[i] = node_offsets[i][:, None]
            rotation[i] = tuple(art[i])
            continue
        _rotate_offset(rotation[parent], node_offsets[i], out=place[i])
        place[i] += place[parent]
        if _HAS_CHILDREN[i]:
            rotation[i] = _multiply(rotation[parent], tuple(art[i]))
    return place


_HAS_CHILDREN = tuple(bool(CHILDREN[name]) for name in NODES)


def _multiply(p: tuple[np.ndarray, ...], q: tuple[np.ndarray, ...]) -> tuple[np.ndarray, ...]:
    """Hamilton product on component arrays (the same formula as ``quaternion.multiply``)."""
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return (
        pw * qw - px * qx - py * qy - pz * qz,
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
    )


def _rotate_offset(q: tuple[np.ndarray, ...], v: np.ndarray, out: np.ndarray) -> None:
    """``q v q^-1`` for one fixed offset ``v``: ``v + w t + u x t`` with ``t = 2 u x v``."""
    w, x, y, z = q
    vx, vy, vz = (float(c) for c in v)
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    out[0] = vx + w * tx + (y * tz - z * ty)
    out[1] = vy + w * ty + (z * tx - x * tz)
    out[2] = vz + w * tz + (x * ty - y * tx)
