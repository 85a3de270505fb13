"""Plug-in Gait beside a fit: the angle points of the fitted file and what the report says.

The fit's options name the subject's sources (a subject file, explicit
values, a mapping file's ``[subject]`` table, a static trial) and whether
the recording is a calibration; this turns them into :mod:`.trial`'s options
and the result into the file's angle points and the report's record.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

from .points import FROM_TREE, AnglePoints, angle_points
from .subject_file import mapping_subject, read_subject_file
from .trial import TrialOptions, trial_angles

if TYPE_CHECKING:
    from ..c3d import Recording
    from ..fit_options import FitOptions
    from ..pipeline import Animation


@dataclass(frozen=True)
class MeasurementUsed:
    """One subject measurement as used: value in Nexus's unit (None: unknown) and its source."""

    value: float | None
    unit: str
    source: str


@dataclass(frozen=True)
class PluginGaitReport:
    """What the report says of Plug-in Gait: the subject as used, the offsets a calibration
    computed, the outputs from markers and from the tree, and those left out with why."""

    measurements: Mapping[str, MeasurementUsed]
    static_offsets: Mapping[str, float] | None
    from_markers: tuple[str, ...]
    from_tree: tuple[str, ...]
    left_out: Mapping[str, str]


def _explicit(options: FitOptions) -> dict[str, float]:
    values: dict[str, float] = {}
    markers = options.markers
    if markers.lower().endswith(".toml") and os.path.isfile(markers):
        values.update(mapping_subject(markers))
    if options.marker_diameter is not None:
        values["MarkerDiameter"] = options.marker_diameter * 1000.0  # metres -> Nexus's mm
    values.update(options.measurements or {})
    return values


def fitted_angles(recording: Recording, static: Recording | None, animation: Animation,
                  options: FitOptions) -> tuple[AnglePoints | None, PluginGaitReport,
                                                tuple[str, ...]]:
    """The angle points to write (None without the angles option), the report, the warnings."""
    subject = None if options.subject is None else read_subject_file(options.subject)
    trial = trial_angles(recording, TrialOptions(
        explicit=_explicit(options), subject_file=subject, static=static,
        calibration=options.calibration, foot_flat=options.foot_flat, up=animation.screen[1]))
    def tree() -> dict:
        from ..angles import animation_angles

        return animation_angles(animation)

    points, said = angle_points(trial, tree if options.angles else None, options.calibration)
    report = PluginGaitReport(
        measurements={m.name: MeasurementUsed(m.nexus_value, m.unit, m.source)
                      for m in trial.measurements.all()},
        static_offsets=None if trial.offsets is None else dict(trial.offsets.values()),
        from_markers=tuple(sorted(trial.angles)),
        from_tree=tuple(k for k, v in points.descriptions.items() if v == FROM_TREE),
        left_out=dict(trial.left_out))
    # a recording without Plug-in Gait's markers needs none of its measurements: no word of them
    uses_markers = bool(trial.angles) or options.calibration
    warnings = (trial.warnings if uses_markers else ()) + (said if options.angles else ())
    if not options.angles:  # a calibration alone: its offsets, no angle points
        points = AnglePoints({}, {}, points.processing)
    return (points if options.angles or options.calibration else None), report, warnings
