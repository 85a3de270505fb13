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

_CHUNK = 8192  # frames per block in the fast path: keeps temporaries in cache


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
        out[start : start + _CHUNK] = _positions_block(block, node_offsets)
    return out


def _positions_block(articulations: np.ndarray, node_offsets: np.ndarray) -> np.ndarray:
    frames = articulations.shape[0]
    rotation = np.empty_like(articulations)  # global rotation of each node's frame
    place = np.empty((frames, len(NODES), 3))
    for i, parent in enumerate(PARENT_INDEX):  # parents come before their children
        if parent < 0:
            place[:, i] = node_offsets[i]
            rotation[:, i] = articulations[:, i]
            continue
        place[:, i] = place[:, parent] + quat.rotate(rotation[:, parent], node_offsets[i])
        rotation[:, i] = quat.multiply(rotation[:, parent], articulations[:, i])
    return place
