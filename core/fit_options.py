"""The fit's options, one type for the command line, batches and the add-on.

Every option is checked here, when the options are made, so a typo is refused
before any file is read. Lengths are in metres, like every length in the core.
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Mapping
from dataclasses import dataclass, fields

from .errors import ArmsAnimationError
from .mapping import HIPS

MAX_DIAMETER = 0.1  # metres: no marker is 10 cm across; a larger value is a unit slip


@dataclass(frozen=True)
class FitOptions:
    """How to fit a recording; the defaults are ``arms-animation fit``'s.

    ``markers``: ``auto`` (from the labels), a marker set's name or a mapping
    file; ``static``: a standing trial of the same subject (a path or a
    ``Recording``) for the offsets; ``marker_diameter`` in metres (None: the
    file's); ``refine``: least squares after the closed form; ``fill_gaps``:
    the longest gap (frames) interpolated; ``lowpass``: a cut-off in Hz (0: no
    filter); ``clamp``: articulations limited to the anatomical ranges;
    ``angles``: the joint angles written beside the fitted joints (Plug-in
    Gait's 26 where its markers allow); ``subject``: a Vicon subject file
    (``.vsk``) of the subject's measurements; ``measurements``: explicit ones
    (PROCESSING's names -> mm or radians), over every other source;
    ``calibration``: the recording is a standing trial whose static offsets
    are computed; ``foot_flat``: the subject's foot-flat option, where static
    offsets are computed (a calibration, or a static trial);
    ``hips``: ``functional`` (the hips from the pelvis and thigh markers'
    motion), ``regression`` (the marker set's rule) or None (the mapping
    file's choice; OptiTrack's clusters functional, others regression);
    ``functional_trial``: a calibration trial of the same subject (a path or a
    ``Recording``) to measure the functional hips over.
    """

    markers: str = "auto"
    static: object = None  # str | os.PathLike | Recording | None
    marker_diameter: float | None = None
    refine: bool = False
    fill_gaps: int = 0
    lowpass: float = 0.0
    clamp: bool = False
    angles: bool = False
    subject: object = None  # str | os.PathLike | None: a .vsk file
    measurements: Mapping[str, float] | None = None
    calibration: bool = False
    foot_flat: bool = False
    hips: str | None = None
    functional_trial: object = None  # str | os.PathLike | Recording | None

    def __post_init__(self) -> None:
        if not isinstance(self.markers, str) or not self.markers.strip():
            raise ArmsAnimationError(f"marker set {self.markers!r} must be auto, a marker "
                                     "set's name or a mapping file", option="markers")
        if not (self.static is None or isinstance(self.static, str | os.PathLike)
                or hasattr(self.static, "points")):
            raise ArmsAnimationError(f"static trial {self.static!r} must be a path or a "
                                     "recording", option="static")
        diameter = self.marker_diameter
        if diameter is not None and not (_number(diameter) and 0 < diameter < MAX_DIAMETER):
            shown = f"{diameter * 1000:g} mm" if _number(diameter) else repr(diameter)
            raise ArmsAnimationError(f"marker diameter {shown} is not a marker's (between 0 "
                                     f"and {MAX_DIAMETER * 1000:g} mm)", option="marker_diameter")
        fill = self.fill_gaps
        if isinstance(fill, bool) or not isinstance(fill, numbers.Integral) or fill < 0:
            raise ArmsAnimationError(f"gap fill {fill!r} must be a whole number of frames >= 0",
                                     option="fill_gaps")
        if not (_number(self.lowpass) and self.lowpass >= 0):
            raise ArmsAnimationError(f"low-pass cut-off {self.lowpass!r} must be a frequency "
                                     "in Hz >= 0 (0: no filter)", option="lowpass")
        if self.hips is not None and self.hips not in HIPS:
            raise ArmsAnimationError(f"hip centres {self.hips!r}: give one of "
                                     f"{', '.join(HIPS)}", option="hips")
        trial = self.functional_trial
        if not (trial is None or isinstance(trial, str | os.PathLike) or hasattr(trial, "points")):
            raise ArmsAnimationError(f"functional trial {trial!r} must be a path or a "
                                     "recording", option="functional_trial")
        if trial is not None and self.hips == "regression":
            raise ArmsAnimationError("a functional trial is given but the hip centres are by "
                                     "regression: ask for functional hips", option="hips")
        if not (self.subject is None or isinstance(self.subject, str | os.PathLike)):
            raise ArmsAnimationError(f"subject file {self.subject!r} must be a path",
                                     option="subject")
        if self.measurements is not None and not (
                isinstance(self.measurements, Mapping)
                and all(_number(v) for v in self.measurements.values())):
            raise ArmsAnimationError(f"measurements {self.measurements!r} must map names to "
                                     "numbers (LLegLength = 940)", option="measurements")
        for name in ("refine", "clamp", "angles", "calibration", "foot_flat"):
            if not isinstance(getattr(self, name), bool):
                raise ArmsAnimationError(f"{name} {getattr(self, name)!r} must be true or "
                                         "false", option=name)
        if self.foot_flat and not (self.calibration or self.static is not None):
            raise ArmsAnimationError("the foot-flat option applies where static offsets are "
                                     "computed: with a static trial, or a calibration",
                                     option="foot_flat")
        if self.calibration and self.static is not None:
            raise ArmsAnimationError("a calibration trial is its own static trial: give one "
                                     "or the other", option="calibration")

    def static_path(self) -> str | None:
        """The static trial as the report names it: its path."""
        return _path(self.static)

    def to_dict(self) -> dict:
        """Plain values for JSON: every option, the static trial by its path."""
        plain = {f.name: getattr(self, f.name) for f in fields(self)}
        plain["static"] = self.static_path()
        plain["subject"] = None if self.subject is None else os.fspath(self.subject)
        plain["measurements"] = (None if self.measurements is None
                                 else {k: float(v) for k, v in self.measurements.items()})
        plain["functional_trial"] = _path(self.functional_trial)
        plain["fill_gaps"] = int(self.fill_gaps)
        plain["lowpass"] = float(self.lowpass)
        if self.marker_diameter is not None:
            plain["marker_diameter"] = float(self.marker_diameter)
        return plain


def _path(source) -> str | None:
    """A trial (a path or a ``Recording``) by its path; None for none."""
    if source is None:
        return None
    return str(source.path) if hasattr(source, "path") else os.fspath(source)


def _number(value) -> bool:
    return (isinstance(value, numbers.Real) and not isinstance(value, bool)
            and math.isfinite(value))
