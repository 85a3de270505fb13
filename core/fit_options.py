"""The fit's options, one type for the command line, batches and the add-on.

Every option is checked here, when the options are made, so a typo is refused
before any file is read. Lengths are in metres, like every length in the core.
"""

from __future__ import annotations

import math
import numbers
import os
from dataclasses import dataclass, fields

from .errors import ArmsAnimationError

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
    ``angles``: the clinical joint angles written beside the fitted joints.
    """

    markers: str = "auto"
    static: object = None  # str | os.PathLike | Recording | None
    marker_diameter: float | None = None
    refine: bool = False
    fill_gaps: int = 0
    lowpass: float = 0.0
    clamp: bool = False
    angles: bool = False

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
        for name in ("refine", "clamp", "angles"):
            if not isinstance(getattr(self, name), bool):
                raise ArmsAnimationError(f"{name} {getattr(self, name)!r} must be true or "
                                         "false", option=name)

    def static_path(self) -> str | None:
        """The static trial as the report names it: its path."""
        static = self.static
        if static is None:
            return None
        return str(static.path) if hasattr(static, "path") else os.fspath(static)

    def to_dict(self) -> dict:
        """Plain values for JSON: every option, the static trial by its path."""
        plain = {f.name: getattr(self, f.name) for f in fields(self)}
        plain["static"] = self.static_path()
        plain["fill_gaps"] = int(self.fill_gaps)
        plain["lowpass"] = float(self.lowpass)
        if self.marker_diameter is not None:
            plain["marker_diameter"] = float(self.marker_diameter)
        return plain


def _number(value) -> bool:
    return (isinstance(value, numbers.Real) and not isinstance(value, bool)
            and math.isfinite(value))
