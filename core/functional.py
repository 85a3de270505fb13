"""Functional joint centres: the point two segments turn about, from their markers' motion.

Where a segment carries a cluster of markers rather than landmarks (OptiTrack's
baseline set, a femoral wand cluster), its joint centre is not placed by a
regression but measured: the point fixed in both segments as they move.

- **SCoRE** (Ehrig RM, Taylor WR, Duda GN, Heller MO (2006), "A survey of
  formal methods for determining the centre of rotation of ball joints",
  *J Biomech* 39:2798-2809): each cluster's rigid pose per frame (R, t), then
  the linear least squares ``R_p c_p + t_p = R_c c_c + t_c`` for the centre as
  the parent sees it (``c_p``) and as the child sees it (``c_c``).
- **Sphere fit** (the family SCoRE is compared with there): the child's
  markers, seen from the parent cluster, each move on a sphere about the
  centre; one centre, a radius per marker, solved linearly. It needs only one
  child marker, so it serves segments with two markers, which SCoRE cannot.

The residual is the mean distance between the centre as the parent places it
and as the child places it: near zero for a true ball joint with rigid
clusters, larger with skin motion and noise. Frames where a cluster has fewer
than three markers are left out (counted). A trial whose relative rotation
spans less than :data:`MIN_RANGE_DEG` about its most-moved axis, or less than
:data:`MIN_SECOND_RANGE_DEG` about the next (a hinge-like motion leaves the
centre free along the axis), is not enough: the result says so and the caller
falls back to its placement rule.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import quaternion as quat
from .fit import rigid_fit

METHODS = ("score", "sphere")
# Ehrig et al. 2006 found SCoRE's error grow fast below about 20 deg of motion range;
# a pure hinge (one axis) leaves the centre undetermined along it.
MIN_RANGE_DEG = 20.0
MIN_SECOND_RANGE_DEG = 5.0
_PERCENTILES = (2.5, 97.5)  # the range of the middle 95 % of frames: one glitch does not make it
_MIN_FRAMES = 10


@dataclass(frozen=True)
class ClusterPose:
    """A cluster's pose per frame: ``lab = rotate(turn, local) + shift``; NaN where < 3 markers."""

    turn: np.ndarray  # (frames, 4) unit quaternions
    shift: np.ndarray  # (frames, 3) metres
    template: np.ndarray  # (markers, 3) the cluster's shape in its own frame

    @property
    def seen(self) -> np.ndarray:
        return np.isfinite(self.turn).all(axis=1)

    def to_lab(self, local: np.ndarray) -> np.ndarray:
        """A point fixed in the cluster, ``local`` (3,), in the lab per frame."""
        return quat.rotate(self.turn, np.broadcast_to(local, self.shift.shape)) + self.shift

    def to_local(self, lab: np.ndarray) -> np.ndarray:
        """Lab points ``(frames, ..., 3)`` in the cluster's frame."""
        inverse = quat.conjugate(self.turn)
        extra = lab.ndim - 2
        turn = inverse.reshape(inverse.shape[:1] + (1,) * extra + (4,))
        shift = self.shift.reshape(self.shift.shape[:1] + (1,) * extra + (3,))
        return quat.rotate(np.broadcast_to(turn, lab.shape[:-1] + (4,)), lab - shift)


@dataclass(frozen=True)
class FunctionalCentre:
    """A joint centre measured from two clusters' relative motion."""

    method: str  # "score" or "sphere"
    centre: np.ndarray  # (frames, 3) lab metres: mean of both views, or the one seen; NaN else
    in_parent: np.ndarray  # (3,) metres in the parent cluster's frame
    in_child: np.ndarray  # (3,) metres in the child cluster's frame (NaN: no child frame)
    residual: float  # metres: mean |parent's view - child's view| over the frames used
    frames_used: int  # frames with both clusters whole enough
    frames_left_out: int  # frames with a cluster of fewer than three markers
    ranges_deg: tuple[float, float, float]  # relative rotation's range about its principal axes
    enough_motion: bool
    warnings: tuple[str, ...] = ()


def cluster_pose(markers: np.ndarray) -> ClusterPose:
    """The rigid pose per frame of a cluster ``(frames, k, 3)`` (NaN = missing marker).

    The template is the cluster as one frame with every marker shows it,
    then refined once to the median of every frame's markers in the fitted
    frames, so no single frame's noise sets the shape.
    """
    markers = np.asarray(markers, dtype=float)
    whole = np.flatnonzero(np.isfinite(markers).all(axis=(1, 2)))
    frames = len(markers)
    if not len(whole):
        nan = np.full((frames, 4), np.nan)
        return ClusterPose(nan, np.full((frames, 3), np.nan),
                           np.full(markers.shape[1:], np.nan))
    template = markers[whole[0]] - markers[whole[0]].mean(axis=0)
    for _ in range(2):
        turn, shift = rigid_fit(template, markers, centred=True)
        pose = ClusterPose(turn, shift, template)
        local = pose.to_local(markers)
        template = np.nanmedian(local[whole], axis=0)
        template = template - template.mean(axis=0)
    turn, shift = rigid_fit(template, markers, centred=True)
    return ClusterPose(turn, shift, template)


def rotation_ranges(parent: ClusterPose, child: ClusterPose) -> tuple[float, float, float]:
    """The child's rotation relative to the parent: its range (degrees) about each principal
    axis, largest first, over the middle 95 % of the frames where both are seen."""
    both = parent.seen & child.seen
    if np.count_nonzero(both) < 3:
        return (0.0, 0.0, 0.0)
    relative = quat.same_hemisphere(quat.multiply(quat.conjugate(parent.turn[both]),
                                                  child.turn[both]))
    # the average orientation: the principal eigenvector of sum q q^T (Markley et al. 2007)
    mean = np.linalg.eigh(relative.T @ relative)[1][:, -1]
    deviation = quat.multiply(quat.conjugate(np.broadcast_to(mean, relative.shape)), relative)
    axis, angle = quat.to_axis_angle(deviation)
    angle = np.angle(np.exp(1j * angle))  # (-pi, pi]: the short way round
    vectors = np.nan_to_num(axis * angle[:, None])
    directions = np.linalg.svd(vectors - vectors.mean(axis=0), full_matrices=False)[2]
    spans = []
    for direction in directions:
        low, high = np.percentile(vectors @ direction, _PERCENTILES)
        spans.append(float(np.degrees(high - low)))
    spans += [0.0] * (3 - len(spans))
    return tuple(sorted(spans, reverse=True))


def functional_centre(parent_markers: np.ndarray, child_markers: np.ndarray, *,
                      method: str = "score", name: str = "joint") -> FunctionalCentre:
    """The centre of rotation between a parent cluster and a child's markers.

    ``parent_markers`` ``(frames, k, 3)`` (k >= 3) and ``child_markers``
    ``(frames, m, 3)`` (m >= 3 for SCoRE, >= 1 for the sphere fit), metres, NaN
    where missing. ``name`` only words the warnings ("left hip").
    """
    if method not in METHODS:
        raise ValueError(f"unknown functional method {method!r} (one of {', '.join(METHODS)})")
    parent_markers = np.asarray(parent_markers, dtype=float)
    child_markers = np.asarray(child_markers, dtype=float)
    parent = cluster_pose(parent_markers)
    rigid_child = child_markers.shape[1] >= 3
    child = cluster_pose(child_markers) if rigid_child else None
    if method == "score" and not rigid_child:
        raise ValueError(f"{name}: SCoRE needs three or more child markers; the sphere fit"
                         " works with fewer")
    warnings: list[str] = []
    if rigid_child:
        child_seen = child.seen
    else:
        child_seen = np.isfinite(child_markers).all(axis=2).any(axis=1)
    both = parent.seen & child_seen
    either = np.isfinite(parent_markers).all(axis=2).any(axis=1) | np.isfinite(
        child_markers).all(axis=2).any(axis=1)
    left_out = int(np.count_nonzero(either & ~both))
    if left_out:
        why = ("a cluster had fewer than three markers" if rigid_child else
               "the parent cluster had fewer than three markers, or the child none")
        warnings.append(f"{name}: {left_out} frames left out of the functional fit ({why}"
                        " in them)")
    frames = len(parent_markers)
    nan3 = np.full(3, np.nan)
    in_parent = in_child = nan3
    if np.count_nonzero(both) >= _MIN_FRAMES:
        if method == "score":
            in_parent, in_child = _score(parent, child, both)
        else:
            in_parent = _sphere(parent, child_markers, both)
            if rigid_child:
                seen_by_child = child.to_local(parent.to_lab(in_parent)[:, None])[both, 0]
                in_child = np.nanmedian(seen_by_child, axis=0)
    if rigid_child:
        ranges = rotation_ranges(parent, child)
    else:
        ranges = _swing_ranges(parent, child_markers, in_parent, both)
    enough = (ranges[0] >= MIN_RANGE_DEG and ranges[1] >= MIN_SECOND_RANGE_DEG
              and np.isfinite(in_parent).all())
    if not enough:
        warnings.append(
            f"{name}: the trial moves too little for a functional centre (relative rotation"
            f" {ranges[0]:.0f} deg about its most-moved axis, {ranges[1]:.0f} about the next;"
            f" at least {MIN_RANGE_DEG:.0f} and {MIN_SECOND_RANGE_DEG:.0f} needed)")
        return FunctionalCentre(method, np.full((frames, 3), np.nan), nan3, nan3, float("nan"),
                                int(np.count_nonzero(both)), left_out, ranges, False,
                                tuple(warnings))
    from_parent = parent.to_lab(in_parent)
    if rigid_child:
        from_child = child.to_lab(in_child)
        gap = np.linalg.norm(from_parent - from_child, axis=1)
        residual = float(np.mean(gap[both]))
        stack = np.stack((from_parent, from_child))
        seen = np.isfinite(stack).all(axis=2)
        with np.errstate(invalid="ignore"):
            centre = np.nansum(np.where(seen[..., None], stack, 0.0), axis=0) / seen.sum(
                axis=0)[:, None]
        centre[~seen.any(axis=0)] = np.nan
    else:
        residual = _sphere_residual(from_parent, child_markers, both)
        centre = from_parent
    return FunctionalCentre(method, centre, in_parent, in_child, residual,
                            int(np.count_nonzero(both)), left_out, ranges, True, tuple(warnings))


def _score(parent: ClusterPose, child: ClusterPose, rows: np.ndarray):
    """SCoRE's least squares over the frames ``rows``: (centre in parent, centre in child)."""
    rp = quat.to_matrix(parent.turn[rows])
    rc = quat.to_matrix(child.turn[rows])
    a = np.concatenate((rp, -rc), axis=2)  # (frames, 3, 6)
    b = child.shift[rows] - parent.shift[rows]
    normal = np.einsum("fki,fkj->ij", a, a)
    right = np.einsum("fki,fk->i", a, b)
    solution = np.linalg.lstsq(normal, right, rcond=None)[0]
    return solution[:3], solution[3:]


def _sphere(parent: ClusterPose, child_markers: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """One centre, a radius per child marker, in the parent's frame: linear least squares.

    |p - c|^2 = r^2 per marker is 2 p.c + k_m = |p|^2 with k_m = r_m^2 - |c|^2.
    Each marker's points are centred on their mean first, which removes k_m.
    """
    local = parent.to_local(child_markers)[rows]  # (frames, m, 3)
    lhs, rhs = [], []
    for m in range(local.shape[1]):
        p = local[:, m]
        p = p[np.isfinite(p).all(axis=1)]
        if len(p) < 4:
            continue
        square = np.sum(p * p, axis=1)
        lhs.append(2.0 * (p - p.mean(axis=0)))
        rhs.append(square - square.mean())
    return np.linalg.lstsq(np.concatenate(lhs), np.concatenate(rhs), rcond=None)[0]


def _sphere_residual(centre: np.ndarray, child_markers: np.ndarray, rows: np.ndarray) -> float:
    """Without a child frame: the mean deviation of each child marker's distance from its
    median distance to the centre (how far off the sphere)."""
    distance = np.linalg.norm(child_markers[rows] - centre[rows, None], axis=2)
    return float(np.nanmean(np.abs(distance - np.nanmedian(distance, axis=0))))


def _swing_ranges(parent: ClusterPose, child_markers: np.ndarray, centre: np.ndarray,
                 rows: np.ndarray) -> tuple[float, float, float]:
    """Without a child frame: the range (degrees) of the child markers' direction from the
    centre, seen from the parent, about the two principal axes of its swing (twist unseen)."""
    if not np.isfinite(centre).all():
        return (0.0, 0.0, 0.0)
    local = parent.to_local(child_markers)[rows]
    with np.errstate(invalid="ignore"):
        pointing = np.nanmean(local, axis=1) - centre
        pointing = pointing / np.linalg.norm(pointing, axis=1, keepdims=True)
    pointing = pointing[np.isfinite(pointing).all(axis=1)]
    if len(pointing) < 3:
        return (0.0, 0.0, 0.0)
    axes = np.linalg.svd(pointing - pointing.mean(axis=0), full_matrices=False)[2]
    spans = []
    for axis in axes[:2]:
        low, high = np.percentile(pointing @ axis, _PERCENTILES)
        spans.append(float(np.degrees(high - low)))
    return (*sorted(spans, reverse=True), 0.0)
