"""The fit's report: per-joint error, segments, frames, options, as typed values.

One report for the table the command line prints, the report's JSON file,
a batch's summary row and the add-on's panel. Its JSON (``to_json``)
is an interface users read: the keys are documented in ``docs/fitting.md``,
and a number nothing measured is ``null`` (JSON has no NaN).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, is_dataclass

import numpy as np

from .coverage import Coverage, coverage
from .fit_options import FitOptions
from .leaves import LeafFit
from .skeleton import INDEX, LABELS, PARENT_INDEX


# JointError, Segment and OutOfRange are alike in shape (a few numbers, frozen): records of
# the report's JSON objects, each its own type so a field is named, not looked up by a string.
@dataclass(frozen=True)
class JointError:
    """A joint's distance from its measured centre over the frames both exist, in mm."""

    rmse_mm: float
    max_mm: float
    frames: int


@dataclass(frozen=True)
class Segment:
    """A segment's length in the subject (mm) and its spread over the frames (None: unknown)."""

    length_mm: float
    spread_mm: float | None


@dataclass(frozen=True)
class OutOfRange:
    """Frames of a joint beyond the textbook range: how many, the first, in words."""

    frames: int
    first_frame: int
    first: str


@dataclass(frozen=True)
class FitReport:
    summary: str  # the first line: joints measured (not guessed), frames fitted, marker set
    measured: Coverage  # which of the 15 joints were measured, and in how many frames
    markers: str  # the marker set the joint centres came from
    rules: Mapping[str, str]  # joint label -> the rule that placed it
    approximate: tuple[str, ...]  # joints placed by an approximate rule
    frames: int
    fitted_frames: int  # frames with every measured joint fitted
    left_out: Mapping[str, int]  # joint label -> frames left out
    rmse_mm: float | None  # over the limb joints
    rmse_all_mm: float | None  # over every joint
    joints: Mapping[str, JointError]
    segments: Mapping[str, Segment]  # "LHJC-LKJC" -> its length and spread
    out_of_range: Mapping[str, OutOfRange]  # joint name -> its frames beyond range
    filled_samples: int  # joint-centre samples the gap fill interpolated
    options: FitOptions
    warnings: tuple[str, ...]
    # plugin_gait.fit_angles.PluginGaitReport: with the angles or a calibration; else None
    plugin_gait: object = None
    # leaf label (LAJC, LWJC, HEAD ...) -> the frame it turns with, or why none
    leaves: Mapping[str, LeafFit] = field(default_factory=dict)

    def to_dict(self) -> dict:
        """Plain JSON values: nested reports as objects, NaN (nothing measured) as None."""
        return _plain(self)

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False) + "\n"


def _plain(value):
    if isinstance(value, FitOptions):
        return _plain(value.to_dict())
    if is_dataclass(value):
        return {f.name: _plain(getattr(value, f.name)) for f in fields(value)}
    if hasattr(value, "tolist"):  # numpy scalars and arrays
        value = value.tolist()
    if isinstance(value, Mapping):
        return {str(key): _plain(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(item) for item in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def build_report(measured: np.ndarray, fitted: np.ndarray, subject, centres,
                 warnings, out_of_range: Mapping[str, OutOfRange], options: FitOptions,
                 filled: int, limb_joints: tuple[str, ...],
                 measured_joints: Coverage | None = None) -> FitReport:
    """The report of a fit: ``measured`` and ``fitted`` ``(frames, 15, 3)`` m, NaN = missing."""
    distance = np.linalg.norm(fitted - measured, axis=2)  # NaN where either is missing
    joints = {}
    for i, label in enumerate(LABELS):
        d = distance[:, i][np.isfinite(distance[:, i])]
        if d.size:
            joints[label] = JointError(_mm(np.sqrt(np.mean(d**2))), _mm(d.max()), int(d.size))
    provided = np.isfinite(measured).all(axis=2).any(axis=0)
    missing = ~np.all(np.isfinite(fitted), axis=2) & provided
    limbs = distance[:, [INDEX[n] for n in limb_joints]]
    limbs = limbs[np.isfinite(limbs)]
    every = distance[np.isfinite(distance)]
    measured_joints = coverage(measured) if measured_joints is None else measured_joints
    fitted_frames = int(np.count_nonzero(~missing.any(axis=1)))
    return FitReport(
        summary=(f"{measured_joints.headline()}; {fitted_frames} of {len(measured)} frames"
                 f" fitted, marker set {centres.marker_set}"),
        measured=measured_joints,
        markers=centres.marker_set,
        rules={_label(node): rule for node, rule in centres.rules.items()},
        approximate=tuple(sorted(_label(node) for node in centres.approximate)),
        frames=int(len(measured)),
        fitted_frames=fitted_frames,
        left_out={LABELS[i]: int(n) for i, n in enumerate(missing.sum(axis=0)) if n},
        rmse_mm=_mm(np.sqrt(np.mean(limbs**2))) if limbs.size else None,
        rmse_all_mm=_mm(np.sqrt(np.mean(every**2))) if every.size else None,
        joints=joints,
        segments=segments(subject.lengths, subject.spread),
        out_of_range=dict(out_of_range),
        filled_samples=int(filled),
        options=options,
        warnings=tuple(warnings),
    )


def segments(lengths: np.ndarray, spread: np.ndarray) -> dict[str, Segment]:
    """Each segment by its joints' labels ("LHJC-LKJC"): length and spread, mm to 0.01."""
    out = {}
    for i, parent in enumerate(PARENT_INDEX):
        if parent >= 0:
            wobble = float(spread[i])
            out[f"{LABELS[parent]}-{LABELS[i]}"] = Segment(
                round(float(lengths[i]) * 1000, 2),
                None if math.isnan(wobble) else round(wobble * 1000, 2))
    return out


def _label(node: str) -> str:
    return LABELS[INDEX[node]] if node in INDEX else node


def _mm(metres: float) -> float:
    return round(float(metres) * 1000.0, 3)
