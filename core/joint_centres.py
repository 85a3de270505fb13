"""Joint-centre rules: one small pure function per published rule (docs/marker-sets.md).

Every function takes and returns arrays of points of shape ``(..., 3)`` in
metres (frames first), works on all frames at once and gives NaN wherever an
input is NaN. Subject measurements (leg length, widths) are plain floats in
metres. numpy only: this also runs inside Blender, which ships no scipy.

Names follow pyCGM2, so a reader can hold each function against its source:
Plug-in Gait (Vicon's implementation of the Conventional Gait Model) and the
regressions named after their papers. Which markers feed which rule lives in
``marker_sets``; the rules' registry (inputs, measurements, text) in ``rules``.
"""

from __future__ import annotations

import numpy as np

from .vectors import midpoint, unit

# Davis et al. 1991's hip-regression angles (radians), as Plug-in Gait uses them.
DAVIS_THETA = 0.5
DAVIS_BETA = 0.314



def chord(a: np.ndarray, b: np.ndarray, c: np.ndarray, delta: float) -> np.ndarray:
    """Plug-in Gait's chord function: the joint centre J seen from a lateral marker ``c``.

    J lies in the plane of ``a``, ``b``, ``c`` with ``|J - c| = |delta|`` and
    ``(J - c) ⊥ (J - b)``: ``b`` is the proximal joint centre, ``a`` the wand
    marker that fixes the plane, ``delta`` the half joint width plus the marker
    radius; its sign picks the side of the plane. Source: Vicon, *Plug-in Gait
    Reference Guide* ("chord function"); pyCGM2 ``modelDecorator.chord``.
    NaN where ``|delta|`` exceeds ``|b - c|`` (no such point).
    """
    a, b, c = (np.asarray(p, dtype=float) for p in (a, b, c))
    d = np.linalg.norm(b - c, axis=-1, keepdims=True)
    u = unit(b - c)
    w = np.cross(unit(np.cross(a - c, b - c)), u)
    with np.errstate(invalid="ignore", divide="ignore"):
        theta = np.arccos(delta / d)
    return c + delta * (np.cos(theta) * u + np.sin(theta) * w)


def pig_pelvis_frame(
    lasi: np.ndarray, rasi: np.ndarray, sacr: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Plug-in Gait's pelvis: origin mid-ASIS, x forward, y to the left, z up.

    ``sacr`` is the sacral marker or the mid-point of the two PSIS markers.
    Returns ``(origin, x, y, z)``. Source: Vicon, *Plug-in Gait Reference
    Guide*, pelvis segment; Davis et al. 1991.
    """
    lasi, rasi, sacr = (np.asarray(p, dtype=float) for p in (lasi, rasi, sacr))
    origin = midpoint(lasi, rasi)
    y = unit(lasi - rasi)
    back_to_front = origin - sacr
    x = unit(back_to_front - np.sum(back_to_front * y, axis=-1, keepdims=True) * y)
    z = np.cross(x, y)
    return origin, x, y, z


def davis_hip(
    lasi: np.ndarray,
    rasi: np.ndarray,
    sacr: np.ndarray,
    side: str,
    *,
    leg_length: float,
    asis_trochanter: float,
    inter_asis: float,
    marker_radius: float,
) -> np.ndarray:
    """The hip joint centre by Davis et al. 1991's regression, as Plug-in Gait computes it.

    Davis RB, Õunpuu S, Tyburski D, Gage JR (1991), "A gait analysis data
    collection and reduction technique", *Human Movement Science* 10:575-587;
    constants as in Vicon's *Plug-in Gait Reference Guide* and pyCGM2's
    ``davisRegression``. All lengths in metres; ``side`` is "left" or "right".
    C = 0.115 LL - 15.3 mm; X = -(ATD + r) cos β + C cos θ sin β;
    Y = ±(IAD/2 - C sin θ), + left; Z = -(ATD + r) sin β - C cos θ cos β.
    """
    origin, x, y, z = pig_pelvis_frame(lasi, rasi, sacr)
    c = 0.115 * leg_length - 0.0153
    reach = asis_trochanter + marker_radius
    hx = -reach * np.cos(DAVIS_BETA) + c * np.cos(DAVIS_THETA) * np.sin(DAVIS_BETA)
    hy = (1.0 if side == "left" else -1.0) * (inter_asis / 2.0 - c * np.sin(DAVIS_THETA))
    hz = -reach * np.sin(DAVIS_BETA) - c * np.cos(DAVIS_THETA) * np.cos(DAVIS_BETA)
    return origin + hx * x + hy * y + hz * z


def davis_asis_trochanter(leg_length: float) -> float:
    """The ASIS-to-trochanter distance from the leg length when it was not measured (metres).

    0.1288 LL - 48.56 mm: pyCGM2's fallback (``CGM`` model, after Davis 1991).
    """
    return 0.1288 * leg_length - 0.04856


def harrington_hip(
    lasi: np.ndarray,
    rasi: np.ndarray,
    sacr: np.ndarray,
    side: str,
    *,
    pelvis_width: float,
    pelvis_depth: float,
) -> np.ndarray:
    """The hip joint centre by Harrington et al. 2007's pelvic width-and-depth regression.

    Harrington ME, Zavatsky AB, Lawson SEM, Yuan Z, Theologis TN (2007),
    "Prediction of the hip joint centre in adults, children, and patients with
    cerebral palsy based on magnetic resonance imaging", *J Biomech* 40:595-602
    (12 mm against imaging; Davis 25 mm); pyCGM2 ``harringtonRegression``.
    From mid-ASIS: -0.24 PD - 9.9 mm forward, -0.30 PW - 10.9 mm up,
    0.33 PW + 7.3 mm to the side; PW = inter-ASIS width, PD = mid-ASIS to
    mid-PSIS (or sacrum) depth, both in metres here. No leg length needed.
    """
    origin, x, y, z = pig_pelvis_frame(lasi, rasi, sacr)
    hx = -0.24 * pelvis_depth - 0.0099
    hz = -0.30 * pelvis_width - 0.0109
    hy = (1.0 if side == "left" else -1.0) * (0.33 * pelvis_width + 0.0073)
    return origin + hx * x + hy * y + hz * z


def pig_knee(thi: np.ndarray, hjc: np.ndarray, kne: np.ndarray, *, knee_width: float,
             marker_radius: float) -> np.ndarray:
    """Plug-in Gait knee: ``chord(THI, HJC, KNE, KneeWidth/2 + r)`` (Plug-in Gait guide)."""
    return chord(thi, hjc, kne, knee_width / 2.0 + marker_radius)


def pig_ankle(tib: np.ndarray, kjc: np.ndarray, ank: np.ndarray, *, ankle_width: float,
              marker_radius: float) -> np.ndarray:
    """Plug-in Gait ankle: ``chord(TIB, KJC, ANK, AnkleWidth/2 + r)``, no tibial torsion.

    Source: Plug-in Gait Reference Guide. Plug-in Gait turns the chord's plane
    about the shank by a measured tibial torsion; that is not applied here (the
    one reference trial has none to check it against), and the caller warns.
    """
    return chord(tib, kjc, ank, ankle_width / 2.0 + marker_radius)


def pig_thorax(
    clav: np.ndarray, strn: np.ndarray, c7: np.ndarray, t10: np.ndarray, marker_radius: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Plug-in Gait's thorax: ``(origin, x, y, z)``, x forward, z up, origin behind CLAV.

    z = unit((STRN + T10)/2 - (CLAV + C7)/2) points down the trunk in the
    guide and is used as given; x = unit((CLAV + STRN)/2 - (C7 + T10)/2);
    y = unit(z × x); x = unit(y × z); origin = CLAV - r x. Source: Plug-in
    Gait Reference Guide, thorax segment.
    """
    clav, strn, c7, t10 = (np.asarray(p, dtype=float) for p in (clav, strn, c7, t10))
    z = unit(midpoint(strn, t10) - midpoint(clav, c7))
    x = unit(midpoint(clav, strn) - midpoint(c7, t10))
    y = unit(np.cross(z, x))
    x = unit(np.cross(y, z))
    return clav - marker_radius * x, x, y, z


def pig_shoulder(thorax_origin: np.ndarray, thorax_x: np.ndarray, sho: np.ndarray, side: str, *,
                 shoulder_offset: float, marker_radius: float) -> np.ndarray:
    """Plug-in Gait shoulder: ``chord(wand, T, SHO, ShoulderOffset + r)``.

    The virtual wand is T + unit(v × x) on the right, T + unit(x × v) on the
    left, v = unit(SHO - T), with T and x from :func:`pig_thorax`. Source:
    Plug-in Gait Reference Guide, clavicle / shoulder joint centre.
    """
    v = unit(np.asarray(sho, dtype=float) - thorax_origin)
    normal = np.cross(v, thorax_x) if side == "right" else np.cross(thorax_x, v)
    wand = thorax_origin + unit(normal)
    return chord(wand, thorax_origin, sho, shoulder_offset + marker_radius)


def pig_elbow(sjc: np.ndarray, elb: np.ndarray, wra: np.ndarray, wrb: np.ndarray, side: str, *,
              elbow_width: float, marker_radius: float) -> np.ndarray:
    """Plug-in Gait elbow: ``chord(a, SJC, ELB, ±(ElbowWidth/2 + r))``, + left, - right.

    a = ELB + 500 mm · unit(unit(SJC - ELB) × unit(WRI - ELB)), WRI the
    mid-point of the wrist bar. Source: Plug-in Gait Reference Guide, humerus.
    """
    elb = np.asarray(elb, dtype=float)
    wri = midpoint(wra, wrb)
    a = elb + 0.5 * unit(np.cross(unit(np.asarray(sjc) - elb), unit(wri - elb)))
    delta = (elbow_width / 2.0 + marker_radius) * (1.0 if side == "left" else -1.0)
    return chord(a, sjc, elb, delta)


def pig_wrist(ejc: np.ndarray, wra: np.ndarray, wrb: np.ndarray, side: str, *,
              wrist_width: float, marker_radius: float) -> np.ndarray:
    """Plug-in Gait wrist: WRI ± (WristWidth/2 + r) · unit(z × x), + right, - left.

    x = unit(WRA - WRB) along the wrist bar, z = unit(EJC - WRI) up the
    forearm, WRI the bar's mid-point. Source: Plug-in Gait Reference Guide, radius.
    """
    wra, wrb = np.asarray(wra, dtype=float), np.asarray(wrb, dtype=float)
    wri = midpoint(wra, wrb)
    x = unit(wra - wrb)
    z = unit(np.asarray(ejc, dtype=float) - wri)
    sign = 1.0 if side == "right" else -1.0
    return wri + sign * (wrist_width / 2.0 + marker_radius) * unit(np.cross(z, x))


def rab_shoulder(acromion: np.ndarray, other_acromion: np.ndarray, up: np.ndarray) -> np.ndarray:
    """The shoulder centre 17 % of the bi-acromial distance below the acromion marker.

    Rab G, Petuskey K, Bagley A (2002), "A method for determination of upper
    extremity kinematics", *Gait & Posture* 15:113-119. ``up`` is the thorax's
    unit vertical; an approximation (reported as one).
    """
    acromion = np.asarray(acromion, dtype=float)
    width = np.linalg.norm(acromion - np.asarray(other_acromion, dtype=float), axis=-1,
                           keepdims=True)
    return acromion - 0.17 * width * np.asarray(up, dtype=float)


def pelvis_back(lasi: np.ndarray, rasi: np.ndarray, sacr: np.ndarray) -> np.ndarray:
    """The model's ``back``: half-way between mid-ASIS and mid-PSIS (or the sacrum).

    Not Plug-in Gait's PELO, the mid-hip point 92 mm away on the sample.
    """
    return midpoint(midpoint(lasi, rasi), sacr)


def thorax_forward(front: np.ndarray, back: np.ndarray) -> np.ndarray:
    """The thorax's unit forward: from the back markers (C7/T10) to the front ones (CLAV/STRN)."""
    return unit(np.asarray(front, dtype=float) - np.asarray(back, dtype=float))
