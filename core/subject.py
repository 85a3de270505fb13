"""A subject's own offsets from measured joint centres (docs/fitting.md).

Limb segments get a robust length (the median over frames of the distance
between the two centres); the two rigid clusters (``back`` -> hips and neck,
``neck`` -> head and shoulders) get full 3-D offsets in their body frame, a
median over frames. Each segment's per-frame spread is reported: no fit of a
rigid tree can do better than it. The same function serves a static trial.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .anthropometry import DEFAULT_STATURE, MAX_STATURE, MIN_STATURE, offsets
from .skeleton import CLUSTERS, INDEX, LABELS, NODES, PARENT_INDEX
from .vectors import unit


@dataclass(frozen=True)
class Subject:
    offsets: np.ndarray  # (15, 3) metres: the neutral pose of this subject
    lengths: np.ndarray  # (15,) metres: |offset| of each node (the root's 0)
    spread: np.ndarray  # (15,) metres: RMS of the per-frame length about ``lengths``; NaN unknown
    warnings: tuple[str, ...] = ()

    def segments(self) -> dict[str, dict[str, float]]:
        """``{"LHJC-LKJC": {"length_mm": ..., "spread_mm": ...}, ...}`` for the report."""
        out = {}
        for i, parent in enumerate(PARENT_INDEX):
            if parent >= 0:
                spread = float(self.spread[i])
                out[f"{LABELS[parent]}-{LABELS[i]}"] = {
                    "length_mm": round(float(self.lengths[i]) * 1000, 2),
                    "spread_mm": None if np.isnan(spread) else round(spread * 1000, 2)}
        return out


def body_frame(origin: np.ndarray, up: np.ndarray, left: np.ndarray,
               right: np.ndarray) -> np.ndarray:
    """Per-frame rotation ``(..., 3, 3)`` (columns x, y, z): z exact toward ``up``,
    x from ``left`` to ``right`` made orthogonal, y = z x x (forward)."""
    z = unit(up - origin)
    x = right - left
    x = unit(x - np.sum(x * z, axis=-1, keepdims=True) * z)
    return np.stack((x, np.cross(z, x), z), axis=-1)


def from_centres(centres: np.ndarray) -> Subject:
    """The subject of ``(frames, 15, 3)`` joint centres (metres, NaN = missing)."""
    centres = np.asarray(centres, dtype=float)
    table = np.full((len(NODES), 3), np.nan)
    table[0] = 0.0
    for root, (up, left, right) in CLUSTERS.items():
        members = [root, up, left, right]
        points = centres[:, [INDEX[n] for n in members]]
        whole = np.all(np.isfinite(points), axis=(1, 2))
        if whole.any():
            p = points[whole]
            frame = body_frame(p[:, 0], p[:, 1], p[:, 2], p[:, 3])
        else:  # no ``up`` (a legs-only set): z from the mid-point of the sides toward the root
            whole = np.all(np.isfinite(points[:, [0, 2, 3]]), axis=(1, 2))
            if not whole.any() or root != "back":
                continue
            p = points[whole]
            frame = body_frame((p[:, 2] + p[:, 3]) / 2, p[:, 0], p[:, 2], p[:, 3])
        local = (p[:, 1:] - p[:, :1]) @ frame  # rows R^T (p - root)
        template = np.median(local, axis=0)
        template[0, :2] = 0.0  # z aims exactly at ``up``: its offset is straight along z
        for k, node in enumerate(members[1:]):
            if np.isfinite(template[k]).all():
                table[INDEX[node]] = template[k]
    rest = offsets()
    for i, parent in enumerate(PARENT_INDEX):
        if parent >= 0 and np.isnan(table[i]).any():  # a limb: rest direction, measured length
            distance = np.linalg.norm(centres[:, i] - centres[:, parent], axis=1)
            distance = distance[np.isfinite(distance)]
            if distance.size:
                table[i] = rest[i] / np.linalg.norm(rest[i]) * np.median(distance)
    warnings = []
    missing = [NODES[i] for i in range(len(NODES)) if np.isnan(table[i]).any()]
    if missing:
        height = stature(table)
        table[np.isnan(table)] = offsets(height)[np.isnan(table)]
        warnings.append(f"no measurement of {', '.join(missing)}: offset from a stature of "
                        f"{height:.2f} m")
    lengths = np.linalg.norm(table, axis=1)
    return Subject(table, lengths, spread(centres, lengths), tuple(warnings))


def spread(centres: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """RMS over frames of each segment's measured length about ``lengths`` ``(15,)``."""
    parents = np.maximum(np.array(PARENT_INDEX), 0)
    distance = np.linalg.norm(centres - centres[:, parents], axis=2)  # (frames, 15)
    counted = np.isfinite(distance)
    total = np.where(counted, (distance - lengths) ** 2, 0.0).sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.sqrt(total / counted.sum(axis=0))
    out[np.array(PARENT_INDEX) < 0] = np.nan
    return out


def stature(table: np.ndarray) -> float:
    """A stature whose table best matches the measured offsets (the median ratio)."""
    reference = np.linalg.norm(offsets(), axis=1)
    measured = np.linalg.norm(table, axis=1)
    usable = np.isfinite(measured) & (reference > 0)
    if not usable.any():
        return DEFAULT_STATURE
    return float(np.clip(np.median(measured[usable] / reference[usable]) * DEFAULT_STATURE,
                         MIN_STATURE, MAX_STATURE))
