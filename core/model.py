"""The paper's hierarchical model: nodes with an offset and an articulation.

``G(node) = G(parent) . Translate(offset) . Rotate(articulation)`` (docs/model.md, the tree);
a node's position is the translation part of ``G(node)``.

Two evaluators share that rule. ``Node.update`` is the paper's recursion
(its Fig. 4) with 4x4 matrices, one frame at a time: the readable reference.
``positions`` evaluates every frame at once with quaternion arrays and is
what everything else calls; the tests hold the two to 1e-9 m.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from . import quaternion as quat
from .anthropometry import DEFAULT_STATURE, offsets
from .skeleton import CHILDREN, INDEX, NODES, PARENT_INDEX

_CHUNK = 4096  # frames per block in the fast path (the sweep in docs/benchmarks.md)


def translation(offset: np.ndarray) -> np.ndarray:
    """The 4x4 matrix ``Translate(offset)``."""
    matrix = np.eye(4)
    matrix[:3, 3] = offset
    return matrix


def rotation(articulation: np.ndarray) -> np.ndarray:
    """The 4x4 matrix ``Rotate(articulation)``."""
    matrix = np.eye(4)
    matrix[:3, :3] = quat.to_matrix(articulation)
    return matrix


class Node:
    """One joint: its offset from the parent, its articulation per frame, its children."""

    def __init__(self, name: str, offset: np.ndarray, frames: int) -> None:
        self.name = name
        self.initial_transformation = translation(offset)
        self.articulation = quat.identity((frames,))
        self.children: list[Node] = []
        self.position = np.zeros((frames, 3))

    def update(self, parent_transform: np.ndarray, frame: int) -> None:
        """Place this node at ``frame`` (0-based), then its children, recursively."""
        new_transform = (
            parent_transform @ self.initial_transformation @ rotation(self.articulation[frame])
        )
        self.position[frame] = new_transform[:3, 3]
        for child in self.children:
            child.update(new_transform, frame)


class HierarchicalModel:
    """The 15 nodes built into the paper's tree, rooted at ``back``.

    The offsets are a stature's (docs/model.md, the neutral pose) or a subject's own ``(15, 3)``
    (docs/fitting.md).
    """

    def __init__(self, stature: float = DEFAULT_STATURE, frames: int = 1,
                 node_offsets: np.ndarray | None = None) -> None:
        table = offsets(stature) if node_offsets is None else np.asarray(node_offsets, float)
        self.nodes = {name: Node(name, table[INDEX[name]], frames) for name in NODES}
        for name, node in self.nodes.items():
            node.children = [self.nodes[child] for child in CHILDREN[name]]
        self.back = self.nodes["back"]
        self.frames = frames

    def animate(self, articulations: np.ndarray, root: np.ndarray | None = None) -> np.ndarray:
        """Run ``(frames, 15, 4)`` articulations frame by frame; ``(frames, 15, 3)`` positions.

        ``root``: ``back``'s position per frame ``(frames, 3)``; the origin when omitted.
        """
        for name, node in self.nodes.items():
            node.articulation = articulations[:, INDEX[name]]
        for frame in range(self.frames):
            start = np.eye(4) if root is None else translation(root[frame])
            self.back.update(start, frame)
        return np.stack([self.nodes[name].position for name in NODES], axis=1)


def positions(articulations: np.ndarray, node_offsets: np.ndarray,
              root: np.ndarray | None = None) -> np.ndarray:
    """All frames at once: ``(frames, 15, 4)`` unit articulations to ``(frames, 15, 3)`` metres.

    ``root`` (``(frames, 3)``, metres) translates the whole tree per frame: a
    fitted recording's ``back``; without it ``back`` stays at the origin.
    """
    return _evaluate(articulations, node_offsets, root, False)[0]


def evaluate(articulations: np.ndarray, node_offsets: np.ndarray,
             root: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Positions ``(frames, 15, 3)`` and each node's global rotation ``(frames, 15, 4)``."""
    return _evaluate(articulations, node_offsets, root, True)


def _evaluate(articulations, node_offsets, root, with_turns: bool):
    articulations = np.asarray(articulations, dtype=float)
    node_offsets = np.asarray(node_offsets, dtype=float)
    frames = articulations.shape[0]
    out = np.empty((frames, len(NODES), 3))
    turns = np.empty((frames, len(NODES), 4)) if with_turns else None
    # Blocks of equal size, none above _CHUNK: each block pays the walk's Python overhead
    # (a few hundred numpy calls), so a short last block (10,000 = 4,096 + 4,096 + 1,808)
    # would cost nearly a whole one; three of 3,334 cost 10 % less per frame.
    size = -(-frames // max(1, -(-frames // _CHUNK))) if frames else 1
    for start in range(0, frames, size):
        block = articulations[start : start + size]
        # (15, 4, frames): each quaternion component a contiguous row, so every
        # operation below runs over plain 1-D arrays.
        components = np.ascontiguousarray(block.transpose(1, 2, 0))
        place, turn = _block(components, node_offsets, with_turns)
        out[start : start + size] = place.transpose(2, 0, 1)
        if with_turns:
            turns[start : start + size] = turn.transpose(2, 0, 1)
    if root is not None:
        out += np.asarray(root, dtype=float)[:, None, :]
    return out, turns


def component_major(articulations: np.ndarray) -> np.ndarray:
    """``(frames, 15, 4)`` articulations as ``(15, 4, frames)``: each component one
    contiguous row, the layout in which every operation runs over plain 1-D arrays."""
    return np.ascontiguousarray(np.asarray(articulations, dtype=float).transpose(1, 2, 0))


def lab_turns(own: np.ndarray) -> Callable[[int], tuple[np.ndarray, ...]]:
    """Node index -> its turn in the lab (w, x, y, z), from the articulations given
    component-major (:func:`component_major`), composed down the tree on first use and
    kept: no positions are made, and a caller that needs five nodes composes five."""
    memo: dict[int, tuple[np.ndarray, ...]] = {}

    def turn(node: int) -> tuple[np.ndarray, ...]:
        # up to the nearest node composed already, then down (a loop, not a recursion: a
        # function calling itself through its closure is a cycle, which would keep every
        # block's turns in memory until the garbage collector ran)
        path, i = [], node
        while i >= 0 and i not in memo:
            path.append(i)
            i = PARENT_INDEX[i]
        for j in reversed(path):
            mine = tuple(own[j])
            memo[j] = mine if PARENT_INDEX[j] < 0 else \
                quat.multiply_components(memo[PARENT_INDEX[j]], mine)
        return memo[node]
    return turn


def neutral_positions(node_offsets: np.ndarray) -> np.ndarray:
    """``(15, 3)`` positions of the neutral pose (all articulations identity, root at origin)."""
    return positions(quat.identity((1, len(NODES))), node_offsets)[0]


def _block(art: np.ndarray, node_offsets: np.ndarray, all_turns: bool):
    """The transform rule node by node (parents first), over the frames of one block.

    Global rotations are composed only where needed: for nodes with children,
    and for the leaves too when ``all_turns``.
    """
    place = np.empty((len(NODES), 3, art.shape[2]))
    turn: dict[int, tuple[np.ndarray, ...]] = {}
    for i, parent in enumerate(PARENT_INDEX):
        if parent < 0:
            place[i] = node_offsets[i][:, None]
            turn[i] = tuple(art[i])
            continue
        offset = tuple(float(c) for c in node_offsets[i])  # Python floats: cheaper products
        for axis, moved in enumerate(quat.rotate_components(turn[parent], offset)):
            np.add(moved, place[parent, axis], out=place[i, axis])
        if all_turns or _HAS_CHILDREN[i]:
            turn[i] = quat.multiply_components(turn[parent], tuple(art[i]))
    if not all_turns:
        return place, None
    return place, np.array([turn[i] for i in range(len(NODES))])


_HAS_CHILDREN = tuple(bool(CHILDREN[name]) for name in NODES)
