"""Which joints a recording's clusters let the functional method measure, and measuring them.

A ball joint between a parent cluster (three or more markers on the pelvis or
the thorax) and markers on the child segment (the thigh, the upper arm) gets
its centre from their relative motion (``functional``): SCoRE where the child
has three markers or more, the sphere fit where it has one or two (OptiTrack's
two-marker thigh). Computed over the trial itself, or over a functional
calibration trial of the same subject and carried to the trial by the parent
cluster's markers. The centre is where the parent cluster carries it, so it
moves rigidly with the pelvis (or thorax) as the fit's tree does. A side whose
motion is too small (``functional.MIN_RANGE_DEG``) keeps its placement rule,
with a warning; the other side stays functional.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .fit import rigid_fit
from .functional import FunctionalCentre, cluster_pose, functional_centre
from .quaternion import rotate
from .skeleton import INDEX, LABELS

Find = Callable[[str], "tuple[np.ndarray, str] | None"]  # a marker role -> (points, label)


@dataclass(frozen=True)
class ClusterJoint:
    """A ball joint the functional method may measure: the roles of the markers on the parent
    segment and on the child segment, tried as aliases are ("{S}" = L or R)."""

    joint: str  # "hip" or "shoulder"
    parent: tuple[str, ...]
    child: tuple[str, ...]


_PELVIS = ("LASI", "RASI", "LPSI", "RPSI", "SACR", "HIP1", "HIP2", "HIP3", "HIP4",
           "L ASIS", "R ASIS", "SACRUM")  # Plug-in Gait's (and aliases), OptiTrack's, BTS's
_THORAX = ("C7", "T10", "CLAV", "STRN", "T1", "CHEST1", "CHEST2", "CHEST3")
JOINTS = (
    ClusterJoint("hip", _PELVIS, ("{S}THI", "{S}KNE", "{S}KNM", "{S}F01", "{S}F02", "{S}F03",
                                  "{S}F04", "{S}F05", "{S}THIGH1", "{S}THIGH2", "{S}THIGH3",
                                  "{S} BAR 1", "{S} KNEE 1")),
    ClusterJoint("shoulder", _THORAX, ("{S}UPA", "{S}ELB", "{S}ELM", "{S}UARM1", "{S}UARM2",
                                       "{S}UARM3")),
)


@dataclass(frozen=True)
class Measured:
    """One functional joint centre as the fit uses it, with the words of the report."""

    node: str
    centre: np.ndarray  # (frames, 3) lab metres, NaN where the clusters are not seen
    rule: str
    found: FunctionalCentre
    # a sphere fit of one or two markers over the trial itself: a walking trial passes the
    # motion threshold yet leaves the centre loose (BTS.c3d: 12 cm from the regression's)
    approximate: bool = False


def _markers(find: Find, roles: tuple[str, ...], side: str) -> tuple[np.ndarray, list[str]]:
    """The points ``(frames, k, 3)`` of the roles that exist (each label once), and labels."""
    points, labels = [], []
    for role in roles:
        hit = find(role.format(S=side))
        if hit is not None and hit[1] not in labels and "mid-point" not in hit[1]:
            points.append(hit[0])
            labels.append(hit[1])
    if not points:
        return np.empty((0, 0, 3)), []
    return np.stack(points, axis=1), labels


def measure(find: Find, joints: tuple[str, ...] = ("hip",), *,
            trial: Find | None = None) -> tuple[list[Measured], list[str]]:
    """The functional centres of ``joints`` ("hip", "shoulder") on both sides, where the
    clusters allow; ``trial`` finds the markers of a functional calibration trial."""
    measured: list[Measured] = []
    warnings: list[str] = []
    for cluster in (c for c in JOINTS if c.joint in joints):
        for side, s in (("left", "L"), ("right", "R")):
            node = f"{side}_{cluster.joint}"
            label = LABELS[INDEX[node]]
            parent, parent_labels = _markers(find, cluster.parent, s)
            child, child_labels = _markers(find if trial is None else trial, cluster.child, s)
            source = parent
            if trial is not None:
                source, source_labels = _markers(trial, cluster.parent, s)
                common = [x for x in parent_labels if x in source_labels]
                parent = parent[:, [parent_labels.index(x) for x in common]] if common else parent
                source = source[:, [source_labels.index(x) for x in common]] if common else source
                parent_labels = common
            if len(parent_labels) < 3 or not child_labels:
                warnings.append(f"{label}: no functional centre: it needs three markers on the"
                                f" parent segment and one on the child (found"
                                f" {' '.join(parent_labels) or 'none'};"
                                f" {' '.join(child_labels) or 'none'})")
                continue
            method = "score" if len(child_labels) >= 3 else "sphere"
            found = functional_centre(source, child, method=method, name=label)
            warnings += found.warnings
            if not found.enough_motion:
                continue
            local = found.in_parent
            if trial is not None:
                local = _carry(cluster_pose(source).template, cluster_pose(parent).template,
                               local)
            pose = cluster_pose(parent)
            centre = pose.to_lab(local)
            if trial is None and np.isfinite(found.in_child).all():
                from_child = found.centre  # where the parent is not seen, the child's view
                centre = np.where(np.isfinite(centre), centre, from_child)
            words = "SCoRE (Ehrig 2006)" if method == "score" else "sphere fit"
            where = "a functional trial" if trial is not None else "the trial"
            rule = (f"functional, {words} over {where}: {' '.join(parent_labels)} and"
                    f" {' '.join(child_labels)}; residual {found.residual * 1000:.1f} mm")
            measured.append(Measured(node, centre, rule, found,
                                     approximate=method == "sphere" and trial is None))
    return measured, warnings


def _carry(template_from: np.ndarray, template_to: np.ndarray, point: np.ndarray) -> np.ndarray:
    """A point fixed in a cluster, from one trial's cluster frame into another's (the same
    markers in both: the rigid fit of one template onto the other)."""
    turn, shift = rigid_fit(template_from[None], template_to[None], centred=True)
    return rotate(turn[0], point) + shift[0]
