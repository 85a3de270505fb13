"""Plug-in Gait's angles from the tree: its segments standing in for the markers' frames.

Where only joint centres exist (other marker sets, the model's own motions)
the 15-node tree still has every segment Plug-in Gait measures: the root
turns the pelvis, each hip its femur, each knee its tibia, each ankle its
foot, the neck the thorax (the shoulder girdle), the head, each shoulder
its humerus, each elbow its radius, each wrist its hand. A segment's frame
is the node's global rotation times a fixed turn from the model's axes
(x right, y forward, z up) to the axes Plug-in Gait gives that segment in
the same pose (Davis et al. 1991; Vicon, *Plug-in Gait Reference Guide*),
and the frames go through the same output table as the markers' frames
(:mod:`.outputs`). The leaves' turns are those of :mod:`..leaves`, so a fit
whose leaves follow Plug-in Gait's feet, hands and head gives their frames back.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .. import quaternion as quat
from ..leaves import SOURCES as LEAF_SOURCES
from ..model import component_major, lab_turns
from ..skeleton import INDEX, PARENTS, side
from .outputs import (
    ABS_ANKLE,
    BODY_SEGMENTS,
    OUTPUTS,
    SIDES,
    Output,
    abs_ankle_of,
    entry_angles,
    output_angles,
)
from .rotations import Entries, about_x, about_y, about_z, decompose, relative_entries
from .segments import progression_axes

_E = np.eye(3)
X, Y, Z = _E


def _columns(x, y, z) -> np.ndarray:
    return np.stack((x, y, z), axis=-1).astype(float)


# A segment's Plug-in Gait axes (columns) in its node's axes, the node at the identity.
# Pelvis, femur, tibia, head: x forward, y to the body's left, z up (the leg's z runs up the
# segment). Thorax: x forward, y right, z down. Humerus and radius of the arm pointing
# forward (the tree's neutral), elbow flexed about the tree's x: z back up the arm, y the
# elbow's axis (x right), x down. Feet and hands: the leaves' alignments, inverted.
_UPRIGHT = _columns(Y, -X, Z)
_THORAX = _columns(Y, X, -Z)
_ARM = _columns(-Z, X, -Y)
AXES: dict[str, np.ndarray] = {
    "back": _UPRIGHT, "left_hip": _UPRIGHT, "right_hip": _UPRIGHT,
    "left_knee": _UPRIGHT, "right_knee": _UPRIGHT, "neck": _THORAX, "head": _UPRIGHT,
    "left_shoulder": _ARM, "right_shoulder": _ARM, "left_elbow": _ARM, "right_elbow": _ARM,
    **{leaf: alignment.T for leaf, (_, _, alignment) in LEAF_SOURCES.items()},
}

# Plug-in Gait's segment names -> the node that turns it ("{}": the side's)
SEGMENT_NODES = {"pelvis": "back", "thorax": "neck", "head": "head", "femur": "{}_hip",
                 "tibia": "{}_knee", "foot": "{}_ankle", "humerus": "{}_shoulder",
                 "radius": "{}_elbow", "hand": "{}_wrist"}

# The model's own progression frame: it faces +Y, z up (the pelvis's axes at rest).
MODEL_PROGRESSION = _UPRIGHT


def segment_node(segment: str, side_: str) -> str:
    return SEGMENT_NODES[segment].format(side_)


def pelvis_frame(articulations: np.ndarray) -> np.ndarray:
    """``(frames, 3, 3)``: the pelvis's frame alone, from the root's articulation (its turn
    in the lab): all the progression frame needs, without evaluating the tree."""
    q = np.asarray(articulations, dtype=float)[:, INDEX["back"]]
    return _frame_of(np.ascontiguousarray(q.T), AXES["back"])


def _frame_of(q: np.ndarray, axes: np.ndarray) -> np.ndarray:
    """``to_matrix(q) @ axes`` for unit quaternions given component-major ``(4, frames)``
    and a signed permutation ``axes``: each of its columns is one rotated model axis,
    built alone (a batched product of 3x3 matrices costs several times more). The frame
    is stored frames-last, so each entry the angles read is one contiguous row."""
    w, x, y, z = q
    store = np.empty((3, 3) + np.shape(w))
    for j in range(3):
        k = int(np.argmax(np.abs(axes[:, j])))
        s = axes[k, j]
        if k == 0:
            column = (1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y))
        elif k == 1:
            column = (2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x))
        else:
            column = (2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y))
        for i in range(3):
            np.multiply(column[i], s, out=store[i, j])
    return np.moveaxis(store, (0, 1), (-2, -1))


def tree_progression(pelvis: np.ndarray, up: np.ndarray,
                     positions: np.ndarray | None = None) -> np.ndarray:
    """The progression frame (3, 3) by Plug-in Gait's rule, the tree's hips for the ASIS.

    The walk is the left hip centre's travel (``positions``, metres); under
    0.8 m of it (or without positions) the tree pelvis's facing over the
    middle tenth of the frames decides, as :func:`.segments.progression_axes`.
    """
    forward, left = pelvis[..., 0], pelvis[..., 1]
    if positions is None:  # a point that never travels: the facing decides
        lasi, rasi = 1e-3 * left, -1e-3 * left
    else:
        lasi, rasi = positions[:, INDEX["left_hip"]], positions[:, INDEX["right_hip"]]
    sacr = (lasi + rasi) / 2.0 - 0.1 * forward
    with np.errstate(invalid="ignore"):
        return progression_axes(lasi, rasi, sacr, up)


def tree_angles(articulations: np.ndarray, up: np.ndarray,
                positions: np.ndarray | None = None,
                progression: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """Every Plug-in Gait output the tree gives, label -> ``(frames, 3)`` degrees.

    All 26: the tree has each segment the outputs name. ``up``: the lab's
    vertical (a unit vector); ``positions``: the tree's joint centres
    ``(frames, 15, 3)`` metres, for the progression frame's walk;
    ``progression``: that frame (3, 3) where it was found on the whole motion
    (these frames being a block of it).

    Two neighbouring segments' relative turn is one node's articulation between
    the two fixed turns of :data:`AXES`, so an output's entries are read off
    that articulation alone; the progression's outputs take the child's turn in
    the lab.
    """
    own = component_major(articulations)
    out: dict[str, np.ndarray] = {}
    with np.errstate(invalid="ignore"):
        turns = lab_turns(own)
        g = progression
        if g is None:
            g = tree_progression(_frame_of(turns(INDEX["back"]), AXES["back"]),
                                 np.asarray(up, dtype=float), positions)
        for output in OUTPUTS:
            body = {output.parent, output.child} <= set(BODY_SEGMENTS)
            raw = None  # a body output's two sides read the same two frames: one decomposition
            for side_, letter in SIDES:
                m = _entries(output, side_, own, turns, g)
                if body and raw is None:
                    raw = decompose(output.sequence, m)
                out[output.label(letter)] = entry_angles(output, side_, m, raw) + 0.0
        ankle = next(output for output in OUTPUTS if output.name == "Ankle")
        for side_, letter in SIDES:  # z_tibia . z_foot: the ankle's entry (2, 2)
            out[f"{letter}{ABS_ANKLE}"] = abs_ankle_of(_entries(ankle, side_, own, turns, g)(2, 2))
    return out


def _entries(output: Output, side_: str, own: np.ndarray,
             turns: Callable[[int], tuple[np.ndarray, ...]], g: np.ndarray) -> Entries:
    """The entries of parentᵀ · child of one output, from component-major articulations
    ``own`` (15, 4, frames) and the nodes' turns in the lab."""
    child = segment_node(output.child, side_)
    if output.parent == "progression":
        frame = _frame_of(turns(INDEX[child]), AXES[child])
        return relative_entries(np.broadcast_to(g, frame.shape), frame)
    parent = segment_node(output.parent, side_)
    if PARENTS[INDEX[child]] == parent:  # M = Aᵀ R(q_child) B
        return _turn_entries(own[INDEX[child]], AXES[parent], AXES[child], False)
    if PARENTS[INDEX[parent]] == child:  # M = Aᵀ R(q_parent)ᵀ B
        return _turn_entries(own[INDEX[parent]], AXES[parent], AXES[child], True)
    raise ValueError(f"{output.name}: {parent} and {child} are not neighbours in the tree")


def _turn_entries(q: np.ndarray, a: np.ndarray, b: np.ndarray, transposed: bool) -> Entries:
    """The entries of ``aᵀ R(q) b`` (of ``aᵀ R(q)ᵀ b``), ``a`` and ``b`` signed
    permutations: each is one entry of R(q), signed, made from the four components."""
    def entry(i: int, j: int) -> np.ndarray:
        row, column = _one(a[:, i]), _one(b[:, j])
        sign = a[row, i] * b[column, j]
        value = _rotation_entry(q, column, row) if transposed else _rotation_entry(q, row, column)
        return value if sign > 0 else -value
    return entry


def _one(column: np.ndarray) -> int:
    return int(np.argmax(np.abs(column)))


def _rotation_entry(q: np.ndarray, row: int, column: int) -> np.ndarray:
    """``R(q)[row, column]`` of unit quaternions given component-major ``(4, frames)``."""
    w, v = q[0], q[1:]
    if row == column:
        a, b = (v[n] for n in range(3) if n != row)
        return 1.0 - 2.0 * (a * a + b * b)
    other = 3 - row - column
    if (row, column) in ((1, 0), (0, 2), (2, 1)):
        return 2.0 * (v[row] * v[column] + w * v[other])
    return 2.0 * (v[row] * v[column] - w * v[other])


# --- one joint's key: the output its articulation alone decides -----------------------------

# node -> (output name, whether the node's articulation turns the output's parent): the
# spine is the thorax (neck) as parent of the pelvis, the neck the head as parent of the
# thorax, the pelvis the root against the model's progression frame.
KEY_OUTPUTS = {"back": "Pelvis", "neck": "Spine", "head": "Neck", "hip": "Hip",
               "knee": "Knee", "ankle": "Ankle", "shoulder": "Shoulder", "elbow": "Elbow",
               "wrist": "Wrist"}
_PARENT_TURNED = {"neck", "head"}


def key_output(node: str) -> tuple[Output, str]:
    """The output a node's key means, and the side it is read on (the right on the midline)."""
    name = KEY_OUTPUTS[node.removeprefix("left_").removeprefix("right_")]
    return next(o for o in OUTPUTS if o.name == name), "left" if side(node) < 0 else "right"


def _fixed_frames(node: str) -> tuple[np.ndarray, np.ndarray]:
    """(A, B): the output is ``sequence(Aᵀ · q · B)``, or ``Aᵀ · qᵀ · B`` where the node's
    articulation turns the output's parent."""
    if node == "back":
        return MODEL_PROGRESSION, AXES["back"]
    if node == "neck":
        return AXES["neck"], AXES["back"]
    if node == "head":
        return AXES["head"], AXES["neck"]
    parent = {"hip": "back", "shoulder": "neck"}.get(node.split("_", 1)[1])
    if parent is None:  # the side's previous segment
        chain = {"knee": "hip", "ankle": "knee", "elbow": "shoulder", "wrist": "elbow"}
        parent = f"{node.split('_', 1)[0]}_{chain[node.split('_', 1)[1]]}"
    return AXES[parent], AXES[node]


def joint_angles(node: str, q: np.ndarray) -> np.ndarray:
    """The output of ``node``'s key (degrees, (..., 3)) from its articulations (..., 4)."""
    output, side_ = key_output(node)
    a, b = _fixed_frames(node)
    turn = quat.to_matrix(np.asarray(q, dtype=float))
    shape = turn.shape[:-2]
    turn = turn.reshape(-1, 3, 3)
    if node in _PARENT_TURNED:
        parent, child = turn @ a, np.broadcast_to(b, turn.shape)
    else:
        parent, child = np.broadcast_to(a, turn.shape), turn @ b
    with np.errstate(invalid="ignore"):
        angles = output_angles(output, side_, parent, child)
    return angles.reshape(shape + (3,)) + 0.0


def joint_articulation(node: str, angles: np.ndarray) -> np.ndarray:
    """The articulation (..., 4) whose output reads ``angles`` (degrees, (..., 3)).

    Each written component ``sign · a[i] + offset`` is solved for ``a[i]``,
    the sequence's matrix built and the fixed frames taken off. Exact while
    the sequence's middle angle stays within +-90 degrees.
    """
    output, side_ = key_output(node)
    angles = np.asarray(angles, dtype=float)
    raw = [None, None, None]
    for k, c in enumerate(output.signs(side_)):
        raw[c.index] = np.radians((angles[..., k] - c.offset) * c.sign)
    m = _sequence(output.sequence, *raw)
    a, b = _fixed_frames(node)
    if node in _PARENT_TURNED:  # M = Aᵀ qᵀ B: q = B Mᵀ Aᵀ
        turn = b @ np.swapaxes(m, -1, -2) @ a.T
    else:  # M = Aᵀ q B: q = A M Bᵀ
        turn = a @ m @ b.T
    return quat.from_matrix(turn)


def _sequence(sequence: str, first, second, third) -> np.ndarray:
    about = {"X": about_x, "Y": about_y, "Z": about_z}
    i, j, k = (about[axis] for axis in sequence)
    return i(first) @ j(second) @ k(third)
