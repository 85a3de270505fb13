"""One recording through Plug-in Gait: its subject, its static trial (if any), its 26 angles.

The checks a user's choices need are made here, once, in the core's words:
a foot-flat option where no static foot is computed, a calibration of a
walking trial, another subject's static trial. The front ends name the
options in their own way (``ArmsAnimationError.option``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArmsAnimationError
from .measurements import Measurements, subject_measurements
from .model import PigOptions, pig_angles, pig_segments, recording_markers
from .static import (
    STANDING_TRAVEL,
    StaticOffsets,
    check_same_subject,
    segment_lengths,
    static_offsets,
    travel,
)
from .subject_file import SubjectFile

if TYPE_CHECKING:
    from ..c3d import Recording


@dataclass(frozen=True)
class TrialOptions:
    """Where the subject comes from and what kind of trial this is.

    ``static``: a standing trial of the same subject, whose offsets this trial
    uses; ``calibration``: this trial is itself the standing trial (its offsets
    are computed and its own angles use the heel-toe foot); ``foot_flat``: the
    subject's foot-flat option, for whichever of the two is computed; ``up``:
    the lab's vertical (None: the recording's POINT:Y_SCREEN).
    """

    explicit: Mapping[str, float] | None = None
    subject_file: SubjectFile | None = None
    static: Recording | None = None
    calibration: bool = False
    foot_flat: bool = False
    up: str | None = None


@dataclass(frozen=True)
class TrialAngles:
    """The outputs the markers allow (label -> (frames, 3) degrees), the others' reasons,
    the subject as used, the static offsets computed (None where none were), and warnings."""

    angles: dict[str, np.ndarray]
    left_out: dict[str, str]
    measurements: Measurements
    offsets: StaticOffsets | None
    warnings: tuple[str, ...]


def _up(recording: Recording, options: TrialOptions) -> str:
    return options.up or recording.y_screen or "+Z"


def _check(recording: Recording, options: TrialOptions, markers) -> list[str]:
    warnings = []
    if options.foot_flat and not (options.calibration or options.static is not None):
        raise ArmsAnimationError("the foot-flat option applies where static offsets are "
                                 "computed: give a static trial, or fit this one as a "
                                 "calibration", option="foot_flat")
    if options.calibration and options.static is not None:
        raise ArmsAnimationError("a calibration trial is its own static trial: give one or the"
                                 " other", option="static")
    moved = travel(markers, _up(recording, options))
    if options.calibration and moved is not None and moved >= STANDING_TRAVEL:
        raise ArmsAnimationError(f"{recording.path}: the pelvis travels {moved:.2f} m; a "
                                 "calibration is fitted on a standing (static) trial",
                                 option="calibration")
    if not options.calibration and moved is not None and moved < STANDING_TRAVEL:
        warnings.append(f"{recording.path} looks like a standing trial (the pelvis travels "
                        f"{moved:.2f} m): fitted as a walking trial; fit it as a calibration to "
                        "compute its static offsets")
    return warnings


def trial_angles(recording: Recording, options: TrialOptions = TrialOptions()) -> TrialAngles:
    """Plug-in Gait's 26 outputs of ``recording``, with its subject from every source given."""
    markers = recording_markers(recording)
    warnings = _check(recording, options, markers)
    up = _up(recording, options)
    offsets = None
    if options.static is not None:
        offsets = _static(options.static, options, recording, markers, up)
    measurements = subject_measurements(recording, explicit=options.explicit,
                                        subject_file=options.subject_file, static=offsets)
    if options.calibration:
        offsets = static_offsets(recording.path, markers, measurements, up=up,
                                 foot_flat=options.foot_flat)
    result = pig_angles(markers, measurements, PigOptions(up=up, static_trial=options.calibration,
                                                          foot_flat=options.foot_flat))
    # the outputs left out are in ``left_out``; whoever writes them says so, once
    return TrialAngles(result.angles, result.left_out, measurements, offsets,
                       tuple(warnings) + measurements.warnings)


def _static(static: Recording, options: TrialOptions, recording: Recording, markers,
            up: str) -> StaticOffsets | None:
    """The offsets of the standing trial ``static``, refused if it is another subject's.

    None where it has no Plug-in Gait feet or head to give them (another marker set).
    """
    static_markers = recording_markers(static)
    if not any(k.endswith(("TOE", "FHD")) for k in static_markers):
        return None
    static_up = options.up or static.y_screen or "+Z"
    subject = subject_measurements(static, explicit=options.explicit,
                                   subject_file=options.subject_file)
    static_options = PigOptions(up=static_up, static_trial=True, foot_flat=options.foot_flat)
    theirs = segment_lengths(pig_segments(static_markers, subject, static_options))
    own = subject_measurements(recording, explicit=options.explicit,
                               subject_file=options.subject_file)
    ours = segment_lengths(pig_segments(markers, own, PigOptions(up=up)))
    check_same_subject(static.path, theirs, recording.path, ours)
    return static_offsets(static.path, static_markers, subject, up=static_up,
                          foot_flat=options.foot_flat)
