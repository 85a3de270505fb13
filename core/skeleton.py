"""The 15 nodes of the paper's tree (SPEC section 2), in C3D point order."""

from __future__ import annotations

# (node, parent, C3D label, description); the row order is the C3D point order.
_TABLE = (
    ("back", None, "BACK", "Back (root)"),
    ("left_hip", "back", "LHJC", "Left hip joint centre"),
    ("left_knee", "left_hip", "LKJC", "Left knee joint centre"),
    ("left_ankle", "left_knee", "LAJC", "Left ankle joint centre"),
    ("right_hip", "back", "RHJC", "Right hip joint centre"),
    ("right_knee", "right_hip", "RKJC", "Right knee joint centre"),
    ("right_ankle", "right_knee", "RAJC", "Right ankle joint centre"),
    ("neck", "back", "NECK", "Neck"),
    ("head", "neck", "HEAD", "Head"),
    ("left_shoulder", "neck", "LSJC", "Left shoulder joint centre"),
    ("left_elbow", "left_shoulder", "LEJC", "Left elbow joint centre"),
    ("left_wrist", "left_elbow", "LWJC", "Left wrist joint centre"),
    ("right_shoulder", "neck", "RSJC", "Right shoulder joint centre"),
    ("right_elbow", "right_shoulder", "REJC", "Right elbow joint centre"),
    ("right_wrist", "right_elbow", "RWJC", "Right wrist joint centre"),
)

NODES: tuple[str, ...] = tuple(row[0] for row in _TABLE)
PARENTS: tuple[str | None, ...] = tuple(row[1] for row in _TABLE)
LABELS: tuple[str, ...] = tuple(row[2] for row in _TABLE)
DESCRIPTIONS: tuple[str, ...] = tuple(row[3] for row in _TABLE)
INDEX: dict[str, int] = {name: i for i, name in enumerate(NODES)}
PARENT_INDEX: tuple[int, ...] = tuple(-1 if p is None else INDEX[p] for p in PARENTS)
CHILDREN: dict[str, tuple[str, ...]] = {
    name: tuple(n for n, p in zip(NODES, PARENTS, strict=True) if p == name) for name in NODES
}

# The child a node's segment (and Blender bone) points at (SPEC section 9).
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
