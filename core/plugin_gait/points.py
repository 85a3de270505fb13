"""The angle points a fitted file carries: Plug-in Gait's from markers, the tree's elsewhere.

Where the recording's markers give an output, it is Plug-in Gait's, computed
from them. Where they do not, and the fitted tree has an angle under that
label, the tree's angle is written instead and its point's DESCRIPTION says
so ("from the fitted tree"): Plug-in Gait's definitions and signs, the
tree's segments standing in for the markers' (``docs/plug-in-gait.md`` says
how far apart they are). The rest are left out, in one warning.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .outputs import LABELS
from .trial import TrialAngles

FROM_MARKERS = "Plug-in Gait, from markers"
FROM_TREE = "from the fitted tree"  # its segments for the markers' (32 characters at most)


@dataclass(frozen=True)
class AnglePoints:
    """Angle points for a C3D file: label -> (frames, 3) degrees, each with its DESCRIPTION;
    ``processing``: PROCESSING entries to write beside them (a calibration's offsets)."""

    values: dict[str, np.ndarray]
    descriptions: dict[str, str]
    processing: dict[str, float] = field(default_factory=dict)


def angle_points(pig: TrialAngles | None,
                 tree: Callable[[], dict[str, np.ndarray]] | None,
                 calibration: bool = False) -> tuple[AnglePoints, tuple[str, ...]]:
    """The points to write and the warnings: one naming the tree's, one the left out.

    ``tree`` makes the tree's angles, called only where markers leave an output out.
    """
    if tree is not None and (pig is None or len(pig.angles) < len(LABELS)):
        tree_angles = tree()
    else:
        tree_angles = None
    tree = tree_angles
    values: dict[str, np.ndarray] = {}
    descriptions: dict[str, str] = {}
    from_tree, left_out = [], []
    for label in LABELS:
        if pig is not None and label in pig.angles:
            values[label], descriptions[label] = pig.angles[label], FROM_MARKERS
        elif tree is not None and label in tree:
            values[label], descriptions[label] = tree[label], FROM_TREE
            from_tree.append(label)
        else:
            left_out.append(label)
    warnings = []
    if from_tree:
        warnings.append(f"{len(from_tree)} angle output(s) from the fitted tree, not Plug-in "
                        f"Gait's markers (its segments for theirs): {', '.join(from_tree)}")
    if left_out:
        why = pig.left_out if pig is not None else {}
        by_reason: dict[str, list[str]] = {}
        for label in left_out:
            by_reason.setdefault(why.get(label, "no Plug-in Gait markers"), []).append(label)
        warnings.append(f"{len(left_out)} Plug-in Gait angle output(s) left out: " + "; ".join(
            f"{', '.join(labels)} ({reason})" for reason, labels in by_reason.items()))
    processing = {}
    if calibration and pig is not None and pig.offsets is not None:
        processing = dict(pig.offsets.values())
    return AnglePoints(values, descriptions, processing), tuple(warnings)
