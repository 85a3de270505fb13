"""The tree's leaves turned by Plug-in Gait's foot, hand and head frames.

The closed form fits no ankle, wrist or head: those joints end a chain and no
joint centre beyond them says how they turn. Where the recording has
Plug-in Gait's foot, hand or head markers, the segment's frame does (Davis
et al. 1991 for the foot; Vicon's *Plug-in Gait Reference Guide* for the
hand and head): the leaf's global rotation is the segment's frame times a
fixed anatomical alignment (below), and its articulation is that relative to
its parent's fitted turn. A leaf moves no joint centre, so the fitted
positions are unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from . import quaternion as quat
from .model import evaluate
from .skeleton import INDEX, LABELS, PARENT_INDEX

if TYPE_CHECKING:
    from .c3d import Recording

# The model's axes (columns X right, Y forward, Z up of a leaf in the neutral pose) in the
# segment frame's axes. Foot: the toes along -z (z runs from the toe to the ankle), the
# body's left along y, so up is x. Head: forward x, left y, up z. Hand (the model's hand
# continues the forearm forward, thumb up): the fingers along -z (z runs up to the wrist),
# y across the wrist bar (from the thumb side), x = y z.
_FOOT = np.array([[0, 0, 1], [-1, 0, 0], [0, -1, 0]], dtype=float)
_HEAD = np.array([[0, 1, 0], [-1, 0, 0], [0, 0, 1]], dtype=float)
_LEFT_HAND = np.array([[-1, 0, 0], [0, 0, -1], [0, -1, 0]], dtype=float)
_RIGHT_HAND = np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]], dtype=float)

# leaf -> (the Plug-in Gait segment, its name in words, the alignment)
SOURCES = {
    "left_ankle": (("left", "foot"), "Plug-in Gait left foot", _FOOT),
    "right_ankle": (("right", "foot"), "Plug-in Gait right foot", _FOOT),
    "left_wrist": (("left", "hand"), "Plug-in Gait left hand", _LEFT_HAND),
    "right_wrist": (("right", "hand"), "Plug-in Gait right hand", _RIGHT_HAND),
    "head": ((None, "head"), "Plug-in Gait head", _HEAD),
}


@dataclass(frozen=True)
class LeafFit:
    """How a leaf of the tree was turned: the frame it follows (None: not turned, it stays
    at the identity), the frames that frame was measured, and why it was not turned."""

    source: str | None
    frames: int
    why: str | None = None


@dataclass(frozen=True)
class Leaves:
    """The articulations with the leaves turned, and per leaf label (LAJC ...) how."""

    articulations: np.ndarray
    fits: dict[str, LeafFit]


def leaf_frames(recording: Recording, explicit=None) -> tuple[dict[str, np.ndarray],
                                                               dict[str, str]]:
    """Per leaf, the lab's rotation matrices ``(frames, 3, 3)`` of the model's axes as its
    Plug-in Gait segment gives them (NaN where a marker is missing); the others' reasons."""
    from .errors import ArmsAnimationError
    from .plugin_gait.measurements import subject_measurements
    from .plugin_gait.model import PigOptions, pig_segments, recording_markers

    markers = recording_markers(recording)
    try:
        subject = subject_measurements(recording, explicit=explicit)
    except ArmsAnimationError as error:  # the angles' path says it; here no leaf turns
        return {}, {leaf: str(error) for leaf in SOURCES}
    # the leaves need no progression frame: any stands in, so none is looked for
    segments = pig_segments(markers, subject, PigOptions(), progression=np.eye(3))
    frames, why = {}, {}
    for leaf, ((side, name), _, alignment) in SOURCES.items():
        segment = segments.head if side is None else getattr(segments.side(side), name)
        if segment is None:
            key = name if side is None else f"{side} {name}"
            why[leaf] = segments.missing.get(key, f"no {key}")
        else:
            frames[leaf] = segment.frame @ alignment
    return frames, why


def turn_leaves(articulations: np.ndarray, offsets: np.ndarray,
                frames: dict[str, np.ndarray], why: dict[str, str]) -> Leaves:
    """``articulations`` with each leaf of ``frames`` turned to it: conj(G_parent) G_leaf.

    Frames where the segment or the parent is unknown hold the leaf's latest turned
    articulation (the first one before it); a leaf never measured stays at the identity.
    """
    out = articulations.copy()
    fits = {}
    with np.errstate(invalid="ignore"):
        _, turns = evaluate(articulations, offsets)
    for leaf, (_, words, _) in SOURCES.items():
        label = LABELS[INDEX[leaf]]
        if leaf not in frames:
            fits[label] = LeafFit(None, 0, why.get(leaf))
            continue
        matrices = frames[leaf]
        good = np.isfinite(matrices).all(axis=(1, 2))
        g_leaf = np.full((len(matrices), 4), np.nan)
        g_leaf[good] = quat.from_matrix(matrices[good])
        local = quat.multiply(quat.conjugate(turns[:, PARENT_INDEX[INDEX[leaf]]]), g_leaf)
        known = np.isfinite(local).all(axis=1)
        if not known.any():
            fits[label] = LeafFit(None, 0, f"{words}: no frame with it and its parent")
            continue
        local = quat.same_hemisphere(np.where(known[:, None], local, local[known][0]))
        index = np.maximum.accumulate(np.where(known, np.arange(len(known)), -1))
        index[index < 0] = np.argmax(known)
        keep = np.isfinite(out[:, INDEX[leaf]]).all(axis=1)
        out[keep, INDEX[leaf]] = local[index][keep]
        fits[label] = LeafFit(words, int(np.count_nonzero(known)))
    return Leaves(out, fits)
