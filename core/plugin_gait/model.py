"""The Plug-in Gait model run on one recording: markers -> segment frames -> the 26 angles.

Which segments the markers allow is decided here, once: a segment whose
markers or measurements are missing is left out, with the reason, and so is
every output that needs it. The segment rules are in :mod:`.segments`, the
outputs in :mod:`.outputs`, the subject in :mod:`.measurements`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..joint_centres import davis_hip, pig_ankle, pig_elbow, pig_knee, pig_shoulder, pig_wrist
from . import segments as seg
from .measurements import Measurements
from .outputs import ABS_ANKLE, OUTPUTS, SIDES, abs_ankle_angle, output_angles
from .segments import Segment

UP_AXES = {"+X": (1, 0, 0), "-X": (-1, 0, 0), "+Y": (0, 1, 0), "-Y": (0, -1, 0),
           "+Z": (0, 0, 1), "-Z": (0, 0, -1)}

# The markers Plug-in Gait reads (L/R prefixed where sided). SACR or both PSIS.
BODY_MARKERS = ("LASI", "RASI", "SACR", "LPSI", "RPSI", "C7", "T10", "CLAV", "STRN",
                "LFHD", "RFHD", "LBHD", "RBHD")
SIDE_MARKERS = ("THI", "KNE", "TIB", "ANK", "HEE", "TOE", "SHO", "ELB", "WRA", "WRB", "FIN")


@dataclass(frozen=True)
class PigOptions:
    """How the recording is to be read: its vertical, and whether it is a static calibration.

    ``static_trial``: the foot is the heel-toe foot (a standing calibration);
    ``foot_flat``: the subject's foot-flat option (the static foot made
    horizontal), used only where the heel-toe foot is.
    """

    up: str = "+Z"
    static_trial: bool = False
    foot_flat: bool = False


@dataclass(frozen=True)
class SideSegments:
    """One side's joint centres (frames, 3) and segments; None where not allowed."""

    hip: np.ndarray | None = None
    knee: np.ndarray | None = None
    ankle: np.ndarray | None = None
    shoulder: np.ndarray | None = None
    elbow: np.ndarray | None = None
    wrist: np.ndarray | None = None
    femur: Segment | None = None
    tibia: Segment | None = None
    foot_uncorrected: Segment | None = None
    foot_static: Segment | None = None
    foot: Segment | None = None
    humerus: Segment | None = None
    radius: Segment | None = None
    hand: Segment | None = None


@dataclass(frozen=True)
class Segments:
    """All segments the recording allows; ``missing`` segment name -> why it is not here."""

    progression: Segment | None
    pelvis: Segment | None
    thorax: Segment | None
    head_uncorrected: Segment | None
    head: Segment | None
    left: SideSegments
    right: SideSegments
    missing: dict[str, str] = field(default_factory=dict)

    def side(self, side: str) -> SideSegments:
        return self.left if side == "left" else self.right

    def get(self, name: str, side: str) -> Segment | None:
        """A segment by the name the outputs table uses (a body segment or that side's)."""
        if name in ("progression", "pelvis", "thorax", "head"):
            return getattr(self, name)
        return getattr(self.side(side), name)


@dataclass(frozen=True)
class PigAngles:
    """The outputs the recording allows (label -> (frames, 3) degrees) and the others' reasons."""

    angles: dict[str, np.ndarray]
    left_out: dict[str, str]
    warnings: tuple[str, ...]


def recording_markers(recording) -> dict[str, np.ndarray]:
    """The Plug-in Gait markers ``recording`` has, by label, (frames, 3) metres."""
    out = {}
    names = BODY_MARKERS + tuple(s + m for _, s in SIDES for m in SIDE_MARKERS)
    for name in names:
        try:
            out[name] = np.asarray(recording.point(name), dtype=float)
        except KeyError:
            continue
    return out


def up_vector(up: str) -> np.ndarray:
    key = up.strip().upper()
    key = key if key[:1] in "+-" else "+" + key
    return np.array(UP_AXES[key], dtype=float)


class _Build:
    """Makes each segment once; a missing input leaves it None with its reason."""

    def __init__(self, markers: Mapping[str, np.ndarray], m: Measurements,
                 options: PigOptions, progression: np.ndarray | None) -> None:
        self.p, self.m, self.o = markers, m, options
        self.progression = progression
        self.up = up_vector(options.up)
        self.missing: dict[str, str] = {}

    def need(self, segment: str, *labels: str) -> list[np.ndarray] | None:
        absent = [label for label in labels if label not in self.p]
        if absent:
            self.missing[segment] = f"no marker {', '.join(absent)}"
            return None
        return [self.p[label] for label in labels]

    def measured(self, segment: str, *values) -> bool:
        unknown = [v.name for v in values if v.value is None]
        if unknown:
            self.missing[segment] = f"no {', '.join(unknown)} measured"
        return not unknown

    def sacrum(self) -> np.ndarray | None:
        if "SACR" in self.p:
            return self.p["SACR"]
        if "LPSI" in self.p and "RPSI" in self.p:
            return seg.mid(self.p["LPSI"], self.p["RPSI"])
        return None

    def pelvis_markers(self, segment: str):
        sacr = self.sacrum()
        asis = self.need(segment, "LASI", "RASI")
        if asis is None or sacr is None:
            self.missing.setdefault(segment, "no marker SACR (or LPSI and RPSI)")
            return None
        return asis[0], asis[1], sacr

    def body(self) -> tuple[Segment | None, ...]:
        pm = self.pelvis_markers("pelvis")
        progression = pelvis = thorax = head_u = head = None
        if pm is not None:
            g = self.progression
            g = seg.progression_axes(*pm, self.up) if g is None else g
            progression = seg.progression(g, pm[0].shape[0])
            pelvis = seg.pelvis(*pm)
        else:
            self.missing["progression"] = self.missing["pelvis"]
        t = self.need("thorax", "CLAV", "STRN", "C7", "T10")
        if t is not None:
            thorax = seg.thorax(*t, self.m.marker_radius)
        h = self.need("head", "LFHD", "RFHD", "LBHD", "RBHD")
        if h is not None:
            head_u = seg.head_uncorrected(*h)
            head = seg.head(head_u, float(self.m.head_offset.value))
        return progression, pelvis, thorax, head_u, head

    def hip(self, side: str) -> np.ndarray | None:
        name = f"{side} hip"
        pm = self.pelvis_markers(name)
        lengths = [v.value for v in (self.m.left.leg_length, self.m.right.leg_length)
                   if v.value is not None]
        s = self.m.side(side)
        if pm is None:
            return None
        if not lengths:
            self.missing[name] = "no LLegLength or RLegLength measured"
            return None
        if not self.measured(name, s.asis_trochanter, self.m.inter_asis):
            return None
        return davis_hip(*pm, side, leg_length=float(np.mean(lengths)),
                         asis_trochanter=s.asis_trochanter.value,
                         inter_asis=self.m.inter_asis.value, marker_radius=self.m.marker_radius)

    def leg(self, side: str, letter: str) -> dict:
        out: dict = {}
        r, s = self.m.marker_radius, self.m.side(side)
        hjc = self.hip(side)
        thigh = self.need(f"{side} femur", f"{letter}THI", f"{letter}KNE")
        if hjc is None:
            self.missing[f"{side} femur"] = self.missing[f"{side} hip"]
        if hjc is None or thigh is None or not self.measured(f"{side} femur", s.knee_width):
            return out
        thi, kne = thigh
        kjc = pig_knee(thi, hjc, kne, knee_width=s.knee_width.value, marker_radius=r)
        out.update(hip=hjc, knee=kjc, femur=seg.femur(hjc, kjc, kne, side))
        shank = self.need(f"{side} tibia", f"{letter}TIB", f"{letter}ANK")
        if shank is None or not self.measured(f"{side} tibia", s.ankle_width):
            return out
        tib, ank = shank
        ajc = pig_ankle(tib, kjc, ank, ankle_width=s.ankle_width.value, marker_radius=r)
        tibia = seg.tibia(kjc, ajc, ank, side)
        out.update(ankle=ajc, tibia=tibia)
        toe = self.need(f"{side} foot", f"{letter}TOE")
        if toe is None:
            return out
        uncorrected = seg.foot_uncorrected(ajc, toe[0], tibia.y)
        out["foot_uncorrected"] = uncorrected
        if f"{letter}HEE" in self.p:
            out["foot_static"] = seg.foot_static(ajc, self.p[f"{letter}HEE"], toe[0], tibia.y,
                                                 self.up, self.o.foot_flat)
        if self.o.static_trial:
            if "foot_static" not in out:
                self.missing[f"{side} foot"] = f"no marker {letter}HEE"
                return out
            out["foot"] = out["foot_static"]
        else:
            out["foot"] = seg.foot_corrected(uncorrected, s.static_plant_flex.value,
                                             s.static_rot_off.value, side)
        return out

    def arm(self, side: str, letter: str, thorax: Segment | None) -> dict:
        out: dict = {}
        r, s = self.m.marker_radius, self.m.side(side)
        name = f"{side} humerus"
        markers = self.need(name, f"{letter}SHO", f"{letter}ELB", f"{letter}WRA", f"{letter}WRB")
        if thorax is None:
            self.missing[name] = self.missing["thorax"]
            return out
        if markers is None or not self.measured(name, s.shoulder_offset, s.elbow_width,
                                                s.wrist_width):
            return out
        sho, elb, wra, wrb = markers
        sjc = pig_shoulder(thorax.origin, thorax.x, sho, side,
                           shoulder_offset=s.shoulder_offset.value, marker_radius=r)
        ejc = pig_elbow(sjc, elb, wra, wrb, side, elbow_width=s.elbow_width.value,
                        marker_radius=r)
        wjc = pig_wrist(ejc, wra, wrb, side, wrist_width=s.wrist_width.value, marker_radius=r)
        humerus = seg.humerus(sjc, ejc, wjc)
        out.update(shoulder=sjc, elbow=ejc, wrist=wjc, humerus=humerus,
                   radius=seg.radius(humerus.y, ejc, wjc))
        fin = self.need(f"{side} hand", f"{letter}FIN")
        if fin is not None and self.measured(f"{side} hand", s.hand_thickness):
            out["hand"] = seg.hand(wra, wrb, wjc, fin[0], side,
                                   hand_thickness=s.hand_thickness.value, marker_radius=r)
        return out


def pig_segments(markers: Mapping[str, np.ndarray], measurements: Measurements,
                 options: PigOptions = PigOptions(), *,
                 progression: np.ndarray | None = None) -> Segments:
    """Every Plug-in Gait segment the markers (label -> (frames, 3) metres) allow.

    ``progression``: the trial's progression frame (3, 3) where the markers are
    a part of it; by default it is found from these markers.
    """
    with np.errstate(invalid="ignore", divide="ignore"):  # NaN where a marker is missing
        return _segments(_Build(markers, measurements, options, progression))


def _segments(b: _Build) -> Segments:
    progression, pelvis, thorax, head_u, head = b.body()
    sides = {}
    for side, letter in SIDES:
        parts = {**b.leg(side, letter), **b.arm(side, letter, thorax)}
        for chain in (("hip", "femur", "tibia", "foot"), ("humerus", "radius", "hand")):
            why = None
            for name in chain:  # a segment not made for want of its parent says the parent's why
                key = f"{side} {name}"
                if name in parts or (name == "hip" and "femur" in parts):
                    continue
                why = b.missing.setdefault(key, why) if why else b.missing.get(key)
        sides[side] = SideSegments(**parts)
    return Segments(progression, pelvis, thorax, head_u, head, sides["left"], sides["right"],
                    dict(b.missing))


def _why(segments: Segments, name: str, side: str) -> str:
    for key in (name, f"{side} {name}"):
        if key in segments.missing:
            return segments.missing[key]
    return f"no {name}"


# Frames per block: every array of a block stays in the processor's cache.
BLOCK = 4096


def progression_of(markers: Mapping[str, np.ndarray], up: str) -> np.ndarray | None:
    """The whole trial's progression frame (3, 3), None where the pelvis markers are missing."""
    pelvis = _Build(markers, None, PigOptions(up=up), None).pelvis_markers("pelvis")
    return None if pelvis is None else seg.progression_axes(*pelvis, up_vector(up))


def pig_angles(markers: Mapping[str, np.ndarray], measurements: Measurements,
               options: PigOptions = PigOptions()) -> PigAngles:
    """The 26 Plug-in Gait angle outputs the markers allow, in degrees, every frame.

    Worked out in blocks of :data:`BLOCK` frames (the progression frame once,
    from the whole trial): the same numbers, several times faster on long trials.
    """
    frames = max((len(v) for v in markers.values()), default=0)
    g = progression_of(markers, options.up)
    with np.errstate(invalid="ignore", divide="ignore"):  # NaN where a marker is missing
        blocks = [_block_angles({k: v[start:start + BLOCK] for k, v in markers.items()},
                                measurements, options, g)
                  for start in range(0, max(frames, 1), BLOCK)]
    angles = {label: np.concatenate([b[0][label] for b in blocks]) for label in blocks[0][0]}
    left_out = blocks[0][1]
    return PigAngles(angles, left_out, measurements.warnings + _left_out(left_out))


def _block_angles(markers, measurements, options, g) -> tuple[dict, dict]:
    segments = pig_segments(markers, measurements, options, progression=g)
    angles: dict[str, np.ndarray] = {}
    left_out: dict[str, str] = {}
    for output in OUTPUTS:
        for side, letter in SIDES:
            parent = segments.get(output.parent, side)
            child = segments.get(output.child, side)
            label = output.label(letter)
            if parent is None or child is None:
                absent = output.parent if parent is None else output.child
                left_out[label] = _why(segments, absent, side)
                continue
            angles[label] = output_angles(output, side, parent.frame, child.frame)
    for side, letter in SIDES:
        s = segments.side(side)
        label = f"{letter}{ABS_ANKLE}"
        if s.tibia is None or s.foot is None:
            left_out[label] = _why(segments, "tibia" if s.tibia is None else "foot", side)
        else:
            angles[label] = abs_ankle_angle(s.tibia.frame, s.foot.frame)
    return angles, left_out


def _left_out(left_out: dict[str, str]) -> tuple[str, ...]:
    """One warning listing the outputs left out, grouped by why."""
    if not left_out:
        return ()
    by_reason: dict[str, list[str]] = {}
    for label, why in left_out.items():
        by_reason.setdefault(why, []).append(label)
    parts = "; ".join(f"{', '.join(labels)} ({why})" for why, labels in by_reason.items())
    return (f"{len(left_out)} Plug-in Gait angle output(s) left out: {parts}",)
