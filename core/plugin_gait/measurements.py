"""The subject's measurements, each with where it came from.

A Vicon user keeps them in several places; the first that has a value wins:
an explicit value (an option, a mapping file's ``[subject]`` table), then,
for what a static trial yields (StaticPlantFlex, StaticRotOff, HeadOffset),
the static trial, then a subject file (``.vsk``), then the recording's
PROCESSING group. Where none has it, Plug-in Gait's fallbacks apply (Vicon,
*Plug-in Gait Reference Guide*; Davis et al. 1991 for the trochanter
distance; pyCGM2 does the same), each with one warning naming the value used.
Values are given and reported in Nexus's units (mm, radians) and held in the
core's (metres, radians). A PROCESSING value of 0 means "not measured".
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArmsAnimationError
from .subject_file import SubjectFile, processing_name

if TYPE_CHECKING:
    from ..c3d import Recording
    from .static import StaticOffsets

# field -> (PROCESSING name without its side letter, unit). Lengths are mm in Nexus.
SIDED = {
    "leg_length": ("LegLength", "mm"), "asis_trochanter": ("AsisTrocanterDistance", "mm"),
    "knee_width": ("KneeWidth", "mm"), "ankle_width": ("AnkleWidth", "mm"),
    "shoulder_offset": ("ShoulderOffset", "mm"), "elbow_width": ("ElbowWidth", "mm"),
    "wrist_width": ("WristWidth", "mm"), "hand_thickness": ("HandThickness", "mm"),
    "static_plant_flex": ("StaticPlantFlex", "rad"), "static_rot_off": ("StaticRotOff", "rad"),
}
SHARED = {"inter_asis": ("InterAsisDistance", "mm"), "marker_diameter": ("MarkerDiameter", "mm"),
          "head_offset": ("HeadOffset", "rad")}
# What a static trial yields (the only values it may give).
FROM_STATIC = ("StaticPlantFlex", "StaticRotOff", "HeadOffset")
# Plug-in Gait settings these rules do not apply: a non-zero value is said, never used.
NOT_APPLIED = ("TibialTorsion", "ThighRotation", "ShankRotation", "SoleDelta")
# Markers are 14 mm where nothing says otherwise (Vicon's usual size).
DEFAULT_MARKER_DIAMETER_MM = 14.0


@dataclass(frozen=True)
class Measured:
    """One measurement: its value in the core's units (metres, radians), None where unknown."""

    name: str  # PROCESSING's name, e.g. "LLegLength"
    value: float | None
    unit: str  # Nexus's unit: "mm" or "rad"
    # "explicit values", "static trial X", "subject file X", "PROCESSING", "fallback: ..."
    source: str

    @property
    def nexus_value(self) -> float | None:
        """The value in Nexus's units (mm or radians)."""
        if self.value is None:
            return None
        return self.value * 1000.0 if self.unit == "mm" else self.value


@dataclass(frozen=True)
class SideMeasurements:
    """One side's measurements."""

    leg_length: Measured
    asis_trochanter: Measured
    knee_width: Measured
    ankle_width: Measured
    shoulder_offset: Measured
    elbow_width: Measured
    wrist_width: Measured
    hand_thickness: Measured
    static_plant_flex: Measured
    static_rot_off: Measured


@dataclass(frozen=True)
class Measurements:
    """Everything Plug-in Gait needs of the subject, where each value came from, and warnings."""

    inter_asis: Measured
    marker_diameter: Measured
    head_offset: Measured
    left: SideMeasurements
    right: SideMeasurements
    warnings: tuple[str, ...]

    def side(self, side: str) -> SideMeasurements:
        return self.left if side == "left" else self.right

    @property
    def marker_radius(self) -> float:
        return float(self.marker_diameter.value) / 2.0

    def all(self) -> tuple[Measured, ...]:
        """Every measurement, shared ones first, then left and right, in a fixed order."""
        shared = tuple(getattr(self, f) for f in SHARED)
        sided = tuple(getattr(s, f.name) for s in (self.left, self.right)
                      for f in fields(SideMeasurements))
        return shared + sided


def _from_processing(recording: Recording | None) -> dict[str, float]:
    values: dict[str, float] = {}
    if recording is None:
        return values
    for name, value in recording.parameters.get("PROCESSING", {}).items():
        number = np.asarray(value, dtype=object).ravel()
        if number.size and isinstance(number[0], (int, float, np.floating, np.integer)):
            values[name] = float(number[0])
    return values


def known_names() -> tuple[str, ...]:
    """Every measurement name these rules read (PROCESSING's spelling)."""
    sided = tuple(base for base, _ in SIDED.values()) + NOT_APPLIED
    return tuple(name for name, _ in SHARED.values()) + tuple(
        letter + base for letter in "LR" for base in sided)


def _keyed(values: Mapping[str, float]) -> dict[str, float]:
    """Names made PROCESSING's and upper-cased, for case-blind look-up."""
    return {processing_name(k).upper(): float(v) for k, v in values.items()}


def _checked(values: Mapping[str, float]) -> dict[str, float]:
    """Explicit values: known names and numbers only (a typo must not pass silently)."""
    known = {name.upper(): name for name in known_names()}
    out = {}
    for key, value in values.items():
        name = processing_name(str(key))
        if name.upper() not in known:
            raise ArmsAnimationError(f"subject measurement {key!r} is not one of: "
                                     f"{', '.join(known_names())}", option="measurements")
        try:
            out[name] = float(value)
        except (TypeError, ValueError):
            raise ArmsAnimationError(f"subject measurement {key!r} is {value!r}, not a number",
                                     option="measurements") from None
    return out


class _Resolver:
    """Walks the sources in precedence order for each name and remembers what it said."""

    def __init__(self, recording: Recording | None, explicit: Mapping[str, float] | None,
                 subject_file: SubjectFile | None, static: StaticOffsets | None) -> None:
        self.warnings: list[str] = []
        self.sources: list[tuple[str, dict[str, float], bool]] = []  # (source, values, is_static)
        if explicit:
            self.sources.append(("explicit values", _keyed(_checked(explicit)), False))
        if static is not None:
            self.sources.append((f"static trial {static.path}", _keyed(static.values()), True))
        if subject_file is not None:
            self.sources.append((f"subject file {subject_file.path}",
                                 _keyed(subject_file.values), False))
        if recording is not None:
            self.sources.append(("PROCESSING", _keyed(_from_processing(recording)), False))

    def find(self, name: str, unit: str) -> Measured | None:
        for source, values, is_static in self.sources:
            if is_static and not name.endswith(FROM_STATIC):
                continue
            value = values.get(name.upper())
            if value is None or not np.isfinite(value):
                continue
            if source == "PROCESSING" and value == 0.0:
                continue  # Nexus writes 0 for "not measured"
            if unit == "mm" and value <= 0.0:
                raise ArmsAnimationError(f"{source}: {name} is {value:g} mm; a length must be"
                                         " more than 0", option="subject")
            return Measured(name, value / 1000.0 if unit == "mm" else value, unit, source)
        return None

    def absent(self, name: str) -> str:
        where = ", ".join(s[0] for s in self.sources) or "no source given"
        return f"{name} not given (looked in: {where})"

    def fallback(self, name: str, unit: str, value: float | None, how: str) -> Measured:
        shown = "unknown" if value is None else (
            f"{value * 1000:.2f} mm" if unit == "mm" else f"{value:.6g} rad")
        self.warnings.append(f"{self.absent(name)}: {shown} used ({how})")
        return Measured(name, value, unit, f"fallback: {how}")


def _mean_distance(recording: Recording | None, a: str, b: str) -> float | None:
    if recording is None:
        return None
    try:
        pa, pb = recording.point(a), recording.point(b)
    except KeyError:
        return None
    if not (np.isfinite(pa).all(-1).any() and np.isfinite(pb).all(-1).any()):
        return None
    return float(np.linalg.norm(np.nanmean(pa, axis=0) - np.nanmean(pb, axis=0)))


def _marker_diameter(r: _Resolver, recording: Recording | None) -> Measured:
    found = r.find("MarkerDiameter", "mm")
    if found is not None:
        return found
    gap = None
    try:
        d = np.linalg.norm(recording.point("TRXO") - recording.point("CLAV"), axis=-1)
        if np.isfinite(d).any():
            gap = float(np.nanmedian(d))
    except (KeyError, AttributeError):  # no such points, or no recording
        pass
    if gap is not None:  # Nexus puts the thorax origin one marker radius behind CLAV
        return Measured("MarkerDiameter", 2.0 * gap, "mm", "the file's TRXO - CLAV distance")
    return r.fallback("MarkerDiameter", "mm", DEFAULT_MARKER_DIAMETER_MM / 1000.0,
                      "Vicon's usual 14 mm markers")


def _side(r: _Resolver, letter: str) -> SideMeasurements:
    out: dict[str, Measured] = {}
    for field, (base, unit) in SIDED.items():
        name = letter + base
        found = r.find(name, unit)
        if found is None:
            if field == "asis_trochanter" and out["leg_length"].value is not None:
                value = 0.1288 * out["leg_length"].value - 0.04856
                found = r.fallback(name, unit, value, "0.1288 LegLength - 48.56 mm, Davis 1991")
            elif unit == "rad":
                found = r.fallback(name, unit, 0.0, "no static trial")
            else:
                found = Measured(name, None, unit, "absent")
        out[field] = found
    return SideMeasurements(**out)


def subject_measurements(recording: Recording | None, *,
                         explicit: Mapping[str, float] | None = None,
                         subject_file: SubjectFile | None = None,
                         static: StaticOffsets | None = None) -> Measurements:
    """The subject's measurements for ``recording`` from every source given, with provenance.

    ``recording`` None: no PROCESSING and no fallback measured from markers.
    ``explicit``: PROCESSING's names (``LLegLength``; ``LeftLegLength`` is the
    same) to values in mm or radians. ArmsAnimationError where a length given
    is 0 or negative.
    """
    r = _Resolver(recording, explicit, subject_file, static)
    inter_asis = r.find("InterAsisDistance", "mm")
    if inter_asis is None:
        inter_asis = r.fallback("InterAsisDistance", "mm", _mean_distance(recording, "LASI",
                                                                           "RASI"),
                                "between the mean ASIS markers")
    diameter = _marker_diameter(r, recording)
    head_offset = r.find("HeadOffset", "rad") or r.fallback("HeadOffset", "rad", 0.0,
                                                            "no static trial")
    left, right = _side(r, "L"), _side(r, "R")
    for base in NOT_APPLIED:
        for name in (f"L{base}", f"R{base}"):
            value = r.find(name, "rad")
            if value is not None and value.value:
                r.warnings.append(f"{value.source}: {name} is {value.value:g}: not applied "
                                  "(these rules leave it at 0)")
    return Measurements(inter_asis, diameter, head_offset, left, right, tuple(r.warnings))
