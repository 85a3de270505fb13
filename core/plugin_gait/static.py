"""A static calibration trial's offsets: how the foot and head markers sit on their segments.

On a walking trial the foot's long axis is the ankle centre-toe line, which
is not the foot's (the toe marker sits on the forefoot, above the sole); the
static trial measures the angle between that line and the heel-toe foot
(horizontal under the subject's foot-flat option): StaticPlantFlex and
StaticRotOff per side. Likewise HeadOffset: the head markers' mean tilt
while standing. The walking trials' feet and heads are then turned by them.
Vicon, *Plug-in Gait Reference Guide* (static trial, foot and head offsets);
pyCGM ``pycgmStatic.staticCalculation``, ``staticCalculationHead``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import ArmsAnimationError
from .measurements import Measurements
from .model import PigOptions, pig_segments, up_vector
from .outputs import SIDES
from .rotations import relative


@dataclass(frozen=True)
class StaticOffsets:
    """The offsets a static trial yields (radians); None where its markers did not allow one."""

    path: str
    left_plant_flex: float | None
    left_rot_off: float | None
    right_plant_flex: float | None
    right_rot_off: float | None
    head_offset: float | None
    foot_flat: bool

    def values(self) -> dict[str, float]:
        """PROCESSING's names (LStaticPlantFlex ... HeadOffset) -> radians, the known ones."""
        named = {"LStaticPlantFlex": self.left_plant_flex, "LStaticRotOff": self.left_rot_off,
                 "RStaticPlantFlex": self.right_plant_flex, "RStaticRotOff": self.right_rot_off,
                 "HeadOffset": self.head_offset}
        return {k: v for k, v in named.items() if v is not None}


def _mean(values: np.ndarray) -> float | None:
    values = values[np.isfinite(values)]
    return float(np.mean(values)) if values.size else None


def foot_offsets(uncorrected: np.ndarray, heel_toe: np.ndarray,
                 side: str) -> tuple[float | None, float | None]:
    """(StaticPlantFlex, StaticRotOff) of one foot from its two frames over the static frames.

    M = R_uᵀ · R_c; the mean over frames of its Y-X-Z first two angles
    (atan2(M13, M33), asin(-M23)) are the turn from the uncorrected foot to
    the heel-toe one; the offsets undo it (the rotation's sign mirrored on the left).
    """
    m = relative(uncorrected, heel_toe)
    alpha = _mean(np.arctan2(m[..., 0, 2], m[..., 2, 2]))
    with np.errstate(invalid="ignore"):
        beta = _mean(np.arcsin(np.clip(-m[..., 1, 2], -1.0, 1.0)))
    if alpha is None or beta is None:
        return None, None
    return -alpha, (-beta if side == "left" else beta)


def head_offset(uncorrected_head: np.ndarray, up: np.ndarray) -> float | None:
    """HeadOffset: the mean over frames of atan(x_up / z_up) of the uncorrected head's axes."""
    x_up = np.einsum("...i,i->...", uncorrected_head[..., :, 0], up)
    z_up = np.einsum("...i,i->...", uncorrected_head[..., :, 2], up)
    with np.errstate(invalid="ignore", divide="ignore"):
        return _mean(np.arctan(x_up / z_up))


def static_offsets(path: str, markers: Mapping[str, np.ndarray], measurements: Measurements,
                   *, up: str = "+Z", foot_flat: bool = False) -> StaticOffsets:
    """The static offsets and HeadOffset of a static trial (its markers, its subject).

    ArmsAnimationError where the trial gives none of them (no foot, no head markers).
    """
    options = PigOptions(up=up, static_trial=True, foot_flat=foot_flat)
    segments = pig_segments(markers, measurements, options)
    feet: dict[str, tuple[float | None, float | None]] = {}
    for side, _ in SIDES:
        s = segments.side(side)
        if s.foot_uncorrected is None or s.foot_static is None:
            feet[side] = (None, None)
        else:
            feet[side] = foot_offsets(s.foot_uncorrected.frame, s.foot_static.frame, side)
    head = (None if segments.head_uncorrected is None
            else head_offset(segments.head_uncorrected.frame, up_vector(up)))
    offsets = StaticOffsets(path, *feet["left"], *feet["right"], head, foot_flat)
    if not offsets.values():
        raise ArmsAnimationError(f"{path}: a static trial needs the foot markers (TOE, HEE) or"
                                 " the four head markers; it has neither", option="static")
    return offsets


# A standing trial's pelvis travels a few centimetres; a walk, metres.
STANDING_TRAVEL = 0.25  # metres of horizontal travel of mid-ASIS, first to last frame
SAME_SUBJECT = 0.10  # a segment may differ by a tenth between trials of one subject


def travel(markers: Mapping[str, np.ndarray], up: str = "+Z") -> float | None:
    """Horizontal distance (metres) mid-ASIS moved between its first and last valid frames."""
    if "LASI" not in markers or "RASI" not in markers:
        return None
    pelvis = (markers["LASI"] + markers["RASI"]) / 2.0
    valid = np.flatnonzero(np.isfinite(pelvis).all(axis=-1))
    if valid.size < 2:
        return None
    d = pelvis[valid[-1]] - pelvis[valid[0]]
    vertical = up_vector(up)
    return float(np.linalg.norm(d - (d @ vertical) * vertical))


def looks_static(markers: Mapping[str, np.ndarray], up: str = "+Z") -> bool:
    """True where the pelvis hardly travels: a standing (calibration) trial, not a walk."""
    moved = travel(markers, up)
    return moved is not None and moved < STANDING_TRAVEL


# segment -> (side's proximal centre, distal centre) in SideSegments.
LIMBS = {"thigh": ("hip", "knee"), "shank": ("knee", "ankle"),
         "upper arm": ("shoulder", "elbow"), "forearm": ("elbow", "wrist")}


def segment_lengths(segments) -> dict[str, float]:
    """``"left thigh"`` ... -> median length (metres) over frames, for the segments present."""
    out = {}
    for side, _ in SIDES:
        s = segments.side(side)
        for name, (a, b) in LIMBS.items():
            pa, pb = getattr(s, a), getattr(s, b)
            if pa is None or pb is None:
                continue
            d = np.linalg.norm(pa - pb, axis=-1)
            if np.isfinite(d).any():
                out[f"{side} {name}"] = float(np.nanmedian(d))
    return out


def check_same_subject(static_path: str, static_lengths: dict[str, float], motion_path: str,
                       motion_lengths: dict[str, float]) -> None:
    """ArmsAnimationError where a segment differs by more than a tenth between the two trials.

    Another subject's (or another marker set's) static offsets would be
    applied silently otherwise.
    """
    for name, length in static_lengths.items():
        other = motion_lengths.get(name)
        if other is None or not other:
            continue
        if abs(length - other) > SAME_SUBJECT * other:
            raise ArmsAnimationError(
                f"{static_path} is not a static trial of the subject of {motion_path}: its "
                f"{name} is {length * 1000:.0f} mm, the motion trial's {other * 1000:.0f} mm "
                f"(more than {SAME_SUBJECT:.0%} apart)", option="static")
