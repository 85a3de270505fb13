"""The 15 nodes of the paper's tree, in C3D point order, and each joint's kind.

Everything else that depends on the tree's shape (the fit's limbs and clusters,
the refinement's unknowns, the angles' hinges) is derived from this table, so a
joint that changes kind (a wrist fitted as a ball, say) is changed here only.
"""

from __future__ import annotations

# A joint's kind and the degrees of freedom the fit gives it: the root moves and turns
# freely, a ball joint turns about any axis, a hinge about its parent's X only; a leaf
# ends a chain: no joint centre says how it turns, so the closed form leaves it at the
# identity and only a segment frame from markers turns it (``leaves``).
DEGREES: dict[str, int] = {"root": 6, "ball": 3, "hinge": 1, "leaf": 0}

# (node, parent, kind, C3D label, description); the row order is the C3D point order.
_TABLE = (
    ("back", None, "root", "BACK", "Back (root)"),
    ("left_hip", "back", "ball", "LHJC", "Left hip joint centre"),
    ("left_knee", "left_hip", "hinge", "LKJC", "Left knee joint centre"),
    ("left_ankle", "left_knee", "leaf", "LAJC", "Left ankle joint centre"),
    ("right_hip", "back", "ball", "RHJC", "Right hip joint centre"),
    ("right_knee", "right_hip", "hinge", "RKJC", "Right knee joint centre"),
    ("right_ankle", "right_knee", "leaf", "RAJC", "Right ankle joint centre"),
    ("neck", "back", "ball", "NECK", "Neck"),
    ("head", "neck", "leaf", "HEAD", "Head"),
    ("left_shoulder", "neck", "ball", "LSJC", "Left shoulder joint centre"),
    ("left_elbow", "left_shoulder", "hinge", "LEJC", "Left elbow joint centre"),
    ("left_wrist", "left_elbow", "leaf", "LWJC", "Left wrist joint centre"),
    ("right_shoulder", "neck", "ball", "RSJC", "Right shoulder joint centre"),
    ("right_elbow", "right_shoulder", "hinge", "REJC", "Right elbow joint centre"),
    ("right_wrist", "right_elbow", "leaf", "RWJC", "Right wrist joint centre"),
)

NODES: tuple[str, ...] = tuple(row[0] for row in _TABLE)
PARENTS: tuple[str | None, ...] = tuple(row[1] for row in _TABLE)
KINDS: tuple[str, ...] = tuple(row[2] for row in _TABLE)
LABELS: tuple[str, ...] = tuple(row[3] for row in _TABLE)
DESCRIPTIONS: tuple[str, ...] = tuple(row[4] for row in _TABLE)
INDEX: dict[str, int] = {name: i for i, name in enumerate(NODES)}
PARENT_INDEX: tuple[int, ...] = tuple(-1 if p is None else INDEX[p] for p in PARENTS)
CHILDREN: dict[str, tuple[str, ...]] = {
    name: tuple(n for n, p in zip(NODES, PARENTS, strict=True) if p == name) for name in NODES
}

# The child a node's segment (and Blender bone) points at.
MAIN_CHILD: dict[str, str] = {
    "back": "neck",
    "neck": "head",
    "left_hip": "left_knee",
    "left_knee": "left_ankle",
    "right_hip": "right_knee",
    "right_knee": "right_ankle",
    "left_shoulder": "left_elbow",
    "left_elbow": "left_wrist",
    "right_shoulder": "right_elbow",
    "right_elbow": "right_wrist",
}


def side(node: str) -> int:
    """+1 for the model's right (+X), -1 for its left, 0 on the midline."""
    if node.startswith("right_"):
        return 1
    if node.startswith("left_"):
        return -1
    return 0


def kind(node: str) -> str:
    """``root``, ``ball``, ``hinge`` or ``leaf``."""
    return KINDS[INDEX[node]]


def of_kind(*kinds: str) -> tuple[str, ...]:
    """The nodes of these kinds, in skeleton order."""
    return tuple(n for n, k in zip(NODES, KINDS, strict=True) if k in kinds)


# The fit's unknowns per frame: the root's 6 (translation and turn), 3 per ball, 1 per hinge.
UNKNOWNS: int = sum(DEGREES[k] for k in KINDS)

# The rigid clusters the closed form fits first: a joint with a midline child and a left and
# right one, as ``(midline, left, right)`` (back: neck and hips; neck: head and shoulders).
CLUSTERS: dict[str, tuple[str, str, str]] = {
    name: (next(c for c in CHILDREN[name] if side(c) == 0),
           next(c for c in CHILDREN[name] if side(c) < 0),
           next(c for c in CHILDREN[name] if side(c) > 0))
    for name in NODES if len(CHILDREN[name]) == 3
}

# The limbs: a ball joint whose main child is a hinge, as ``(ball, hinge, the hinge's child)``.
LIMBS: tuple[tuple[str, str, str], ...] = tuple(
    (name, MAIN_CHILD[name], MAIN_CHILD.get(MAIN_CHILD[name], CHILDREN[MAIN_CHILD[name]][0]))
    for name in of_kind("ball")
    if name in MAIN_CHILD and kind(MAIN_CHILD[name]) == "hinge"
)
