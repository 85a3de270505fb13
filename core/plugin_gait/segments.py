"""Plug-in Gait's segment frames from markers, one function per segment, all frames at once.

Each returns a :class:`Segment`: an origin ``(frames, 3)`` and a frame
``(frames, 3, 3)`` whose columns are the segment's x, y, z axes in the lab
(metres, NaN wherever a marker is missing). The definitions are the
Conventional Gait Model's as Vicon implements it: Davis et al. 1991 for the
pelvis and lower limb, Vicon's *Plug-in Gait Reference Guide* for the trunk,
head and arms; pyCGM (``pyCGM.py``, ``pycgmStatic.py``) and pyCGM2
(``cgm.py``) follow them line by line. ``side`` is "left" or "right".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..joint_centres import chord, pig_pelvis_frame, pig_thorax
from .fast import axes, cross, orthogonal, unit
from .rotations import about_x, about_y, turned


@dataclass(frozen=True)
class Segment:
    """A segment's origin (frames, 3) and frame (frames, 3, 3), columns x, y, z."""

    origin: np.ndarray
    frame: np.ndarray

    @property
    def x(self) -> np.ndarray:
        return self.frame[..., 0]

    @property
    def y(self) -> np.ndarray:
        return self.frame[..., 1]

    @property
    def z(self) -> np.ndarray:
        return self.frame[..., 2]


def mid(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The point half-way between two markers."""
    return (a + b) / 2.0


def _lateral_sign(side: str) -> float:
    if side not in ("left", "right"):
        raise ValueError(f"side must be 'left' or 'right', not {side!r}")
    return 1.0 if side == "left" else -1.0


def progression_axes(lasi: np.ndarray, rasi: np.ndarray, sacr: np.ndarray,
                     up: np.ndarray) -> np.ndarray:
    """The progression frame (3, 3): x the lab axis the subject walks (or faces) along, z up.

    Plug-in Gait measures the pelvis, thorax, head and foot progression in it,
    not in the lab (Vicon, *Plug-in Gait Reference Guide*, "progression
    frame"; pyCGM2 ``progressionFrame``). The walk is the left ASIS marker's
    travel between its first and last valid frames; under 0.8 m of horizontal
    travel the pelvis's facing (mid-ASIS minus sacrum) over the middle tenth
    of the frames decides. Either is snapped to the horizontal lab axis it is
    closest to. One frame for the whole trial; NaN where no frame has LASI.
    """
    up = np.asarray(up, dtype=float)
    valid = np.flatnonzero(np.isfinite(lasi).all(axis=-1))
    if valid.size == 0:
        return np.full((3, 3), np.nan)
    horizontal = orthogonal(lasi[valid[-1]] - lasi[valid[0]], up)
    if np.linalg.norm(horizontal) < 0.8:
        frames = lasi.shape[0]
        middle = slice(int(frames * 0.45), max(int(frames * 0.55), int(frames * 0.45) + 1))
        facing = mid(lasi, rasi)[middle] - sacr[middle]
        with np.errstate(invalid="ignore"):
            horizontal = orthogonal(np.nanmean(facing, axis=0), up)
    lab = np.eye(3)[np.abs(up) < 0.5]  # the two horizontal lab axes
    components = lab @ horizontal
    if not np.isfinite(components).all():
        return np.full((3, 3), np.nan)
    best = int(np.argmax(np.abs(components)))
    x = lab[best] * np.sign(components[best])
    return axes(x, cross(up, x), up)


def progression(axes_: np.ndarray, frames: int) -> Segment:
    """The progression frame as a segment of ``frames`` frames (at the lab's origin)."""
    return Segment(np.zeros((frames, 3)), np.broadcast_to(axes_, (frames, 3, 3)))


def pelvis(lasi: np.ndarray, rasi: np.ndarray, sacr: np.ndarray) -> Segment:
    """Pelvis: origin mid-ASIS, y toward the left ASIS, x forward from the sacrum, z up.

    ``sacr``: the sacral marker or mid(LPSI, RPSI). Davis et al. 1991.
    """
    origin, x, y, z = pig_pelvis_frame(lasi, rasi, sacr)
    return Segment(origin, axes(x, y, z))


def femur(hjc: np.ndarray, kjc: np.ndarray, kne: np.ndarray, side: str) -> Segment:
    """Femur (thigh): z up from the knee centre to the hip centre, y to the body's left.

    y is from the knee centre toward the knee marker on the left, away from it
    on the right, made orthogonal to z; x = y × z points forward. Davis 1991.
    """
    z = unit(hjc - kjc)
    lateral = _lateral_sign(side) * (kne - kjc)
    y = unit(orthogonal(lateral, z))
    return Segment(kjc, axes(cross(y, z), y, z))


def tibia(kjc: np.ndarray, ajc: np.ndarray, ank: np.ndarray, side: str) -> Segment:
    """Tibia (shank): z up from the ankle centre to the knee centre, y to the body's left.

    As :func:`femur`, with the ankle marker. No tibial torsion is applied.
    """
    z = unit(kjc - ajc)
    lateral = _lateral_sign(side) * (ank - ajc)
    y = unit(orthogonal(lateral, z))
    return Segment(ajc, axes(cross(y, z), y, z))


def foot_uncorrected(ajc: np.ndarray, toe: np.ndarray, tibia_y: np.ndarray) -> Segment:
    """The uncorrected foot: z from the toe marker back to the ankle centre, y the tibia's.

    x = unit(y_tibia × z) (down the sole's normal), y = z × x. The foot's long
    axis is the ankle centre-toe line, so it is corrected by the static
    offsets below (Davis 1991; pyCGM ``footJointCenter``, ``uncorrect_footaxis``).
    """
    z = unit(ajc - toe)
    x = unit(cross(tibia_y, z))
    return Segment(toe, axes(x, cross(z, x), z))


def foot_corrected(uncorrected: Segment, plantar_flexion: float, rotation_offset: float,
                   side: str) -> Segment:
    """The foot of a walking trial: the uncorrected foot turned by the static offsets.

    ``R_u · Ry(-StaticPlantFlex) · Rx(k · StaticRotOff)``, k = -1 left, +1
    right (radians, from a static trial). Vicon, *Plug-in Gait Reference
    Guide*, foot; pyCGM ``footJointCenter``.
    """
    k = -_lateral_sign(side)
    turn = about_y(-plantar_flexion) @ about_x(k * rotation_offset)
    return Segment(uncorrected.origin, turned(uncorrected.frame, turn))


def foot_static(ajc: np.ndarray, hee: np.ndarray, toe: np.ndarray, tibia_y: np.ndarray,
                up: np.ndarray, flat: bool) -> Segment:
    """The foot of a static calibration trial: z from the toe to the heel marker.

    With ``flat`` (the subject's foot-flat option: the sole lies on the floor)
    z is made horizontal. x = unit(y_tibia × z), y = z × x. Vicon, *Plug-in
    Gait Reference Guide*, static foot; pyCGM ``pycgmStatic.staticCalculation``.
    """
    del ajc  # the heel-toe line alone sets the static foot's long axis
    z = hee - toe
    if flat:
        z = orthogonal(z, np.asarray(up, dtype=float))
    z = unit(z)
    x = unit(cross(tibia_y, z))
    return Segment(toe, axes(x, cross(z, x), z))


def thorax(clav: np.ndarray, strn: np.ndarray, c7: np.ndarray, t10: np.ndarray,
           marker_radius: float) -> Segment:
    """Thorax: z down the trunk, x forward, y to the right; origin a marker radius behind CLAV.

    Vicon, *Plug-in Gait Reference Guide*, thorax.
    """
    origin, x, y, z = pig_thorax(clav, strn, c7, t10, marker_radius)
    return Segment(origin, axes(x, y, z))


def head_uncorrected(lfhd: np.ndarray, rfhd: np.ndarray, lbhd: np.ndarray,
                     rbhd: np.ndarray) -> Segment:
    """The head as its four markers give it: x back to front, z up, y to the left.

    Vicon, *Plug-in Gait Reference Guide*, head; origin the mid-front point.
    """
    front, back = mid(lfhd, rfhd), mid(lbhd, rbhd)
    x = unit(front - back)
    z = unit(cross(x, unit(mid(lfhd, lbhd) - mid(rfhd, rbhd))))
    return Segment(front, axes(x, cross(z, x), z))


def head(uncorrected: Segment, head_offset: float) -> Segment:
    """The head turned about its y by HeadOffset (radians, from a static trial).

    The head markers are not level with the Frankfort plane; the static
    trial's mean tilt is taken out. Vicon, *Plug-in Gait Reference Guide*.
    """
    return Segment(uncorrected.origin, turned(uncorrected.frame, about_y(head_offset)))


def humerus(sjc: np.ndarray, ejc: np.ndarray, wjc: np.ndarray) -> Segment:
    """Humerus: z up from the elbow to the shoulder centre, y normal to the arm's plane.

    y = unit(unit(WJC - EJC) × z), x = y × z. Vicon, *Plug-in Gait Reference Guide*.
    """
    z = unit(sjc - ejc)
    y = unit(cross(unit(wjc - ejc), z))
    return Segment(ejc, axes(cross(y, z), y, z))


def radius(humerus_y: np.ndarray, ejc: np.ndarray, wjc: np.ndarray) -> Segment:
    """Radius (forearm): z up from the wrist to the elbow centre, y the humerus's.

    x = unit(y × z′), z = x × y. Vicon, *Plug-in Gait Reference Guide*.
    """
    x = unit(cross(humerus_y, unit(ejc - wjc)))
    return Segment(wjc, axes(x, humerus_y, cross(x, humerus_y)))


def hand(wra: np.ndarray, wrb: np.ndarray, wjc: np.ndarray, fin: np.ndarray, side: str, *,
         hand_thickness: float, marker_radius: float) -> Segment:
    """Hand: z from the hand centre up to the wrist centre, y across the wrist bar.

    HND = chord(WRI, WJC, FIN, HandThickness/2 + r), WRI = mid(WRA, WRB);
    y′ from the thumb-side marker WRA across the bar (to the body's left on
    either side); x = unit(y′ × z), y = z × x. Vicon, *Plug-in Gait
    Reference Guide*, hand.
    """
    wri = mid(wra, wrb)
    hnd = chord(wri, wjc, fin, hand_thickness / 2.0 + marker_radius)
    z = unit(wjc - hnd)
    across = unit(_lateral_sign(side) * (wri - wra))
    x = unit(cross(across, z))
    return Segment(hnd, axes(x, cross(z, x), z))
