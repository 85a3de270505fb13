"""Read a C3D recording in-process: numpy over the layout :func:`.format.inspect_c3d` settled.

:mod:`.format` settles the layout, :mod:`.data` decodes the frames; here they
become labels, types, units and metres. What is read, warned and refused, and
why, is in ``docs/c3d-reading.md``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from ..errors import ArmsAnimationError
from .data import read_data
from .format import C3DStructure, inspect_c3d

TYPES = ("marker", "angle", "force", "moment", "power", "scalar")
_TYPE_GROUPS = {"angle": ("ANGLES", "ANGLE_UNITS", "deg"), "force": ("FORCES", "FORCE_UNITS", "N"),
                "moment": ("MOMENTS", "MOMENT_UNITS", "Nmm"),
                "power": ("POWERS", "POWER_UNITS", "W"), "scalar": ("SCALARS", "SCALAR_UNITS", "")}
METRES = {"mm": 0.001, "cm": 0.01, "m": 1.0}  # metres in one unit of POINT:UNITS


@dataclass(frozen=True)
class Recording:
    """One C3D recording as plain arrays; markers in metres, NaN for every invalid sample."""

    path: str
    labels: tuple[str, ...]
    descriptions: tuple[str, ...]
    types: tuple[str, ...]
    units: tuple[str, ...]
    point_units: str
    rate: float
    first_frame: int
    points: np.ndarray  # (frames, points, 3)
    residuals: np.ndarray  # (frames, points)
    analog: np.ndarray  # (samples, channels)
    analog_labels: tuple[str, ...]
    analog_units: tuple[str, ...]
    analog_rate: float
    parameters: dict[str, dict[str, object]]
    x_screen: str | None  # POINT:X_SCREEN as the file gives it; None: the file has none
    y_screen: str | None  # POINT:Y_SCREEN likewise: the vertical is decided in ``vertical``
    warnings: tuple[str, ...]
    # The labels as the file wrote them, before a repeated one got its ``_2`` suffix; empty:
    # the same as ``labels``.
    base_labels: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.base_labels and len(self.base_labels) != len(self.labels):
            raise ValueError(f"{len(self.base_labels)} base labels for {len(self.labels)} labels")

    @property
    def frames(self) -> int:
        return int(self.points.shape[0])

    def parameter(self, group: str, name: str, default=None):
        """GROUP:NAME's value (an array of numbers or a list of strings), case-insensitive."""
        return self.parameters.get(group.upper(), {}).get(name.upper(), default)

    def events(self) -> tuple[tuple[str, str, float], ...]:
        """EVENT's ``(context, label, seconds)`` triples, the first EVENT:USED of them.

        TIMES holds (minutes, seconds) pairs counted from the capture's start,
        so seconds * rate + 1 is the event's frame number (Vicon's convention).
        """
        contexts = self.parameter("EVENT", "CONTEXTS", []) or []
        labels = self.parameter("EVENT", "LABELS", []) or []
        times = np.asarray(self.parameter("EVENT", "TIMES", []), dtype=float)
        times = times[: times.size // 2 * 2].reshape(-1, 2)
        count = min(len(contexts), len(labels), len(times))
        used = self.parameter("EVENT", "USED", None)
        if used is not None and np.size(used):
            count = min(count, max(int(np.asarray(used).ravel()[0]), 0))
        return tuple((str(c).strip(), str(lab).strip(), float(60.0 * m + sec))
                     for c, lab, (m, sec) in zip(contexts[:count], labels[:count],
                                                 times[:count], strict=True)
                     if np.isfinite(m) and np.isfinite(sec))

    def event_frames(self) -> tuple[tuple[str, str, int], ...]:
        """:meth:`events` as ``(context, label, frame number)``, frames numbered as the file
        numbers them (time t is frame round(t * rate) + 1); any frame, in the file's or not."""
        return tuple((context, label, int(round(seconds * self.rate)) + 1)
                     for context, label, seconds in self.events())

    def degrees(self, label: str) -> np.ndarray:
        """(frames, 3) of the angle point ``label`` in degrees, whatever POINT:ANGLE_UNITS says
        (Plug-in Gait writes degrees; some writers radians)."""
        k = self._index(label)
        values = np.array(self.points[:, k], dtype=float)
        return np.degrees(values) if self.units[k].strip().lower().startswith("rad") else values

    def point(self, label: str) -> np.ndarray:
        """(frames, 3) of the point ``label``: exact first, then case-insensitive if unique."""
        return self.points[:, self._index(label)]

    def _index(self, label: str) -> int:
        if label in self.labels:
            return self.labels.index(label)
        hits = [k for k, lab in enumerate(self.labels) if lab.upper() == label.upper()]
        if len(hits) != 1:
            raise KeyError(label)
        return hits[0]


def _strings(s: C3DStructure, group: str, base: str) -> list[str]:
    """GROUP:BASE, then BASE2, BASE3 ... (files with over 255 entries split them)."""
    out: list[str] = []
    p, i = s.get(group, base), 2
    while p is not None and p.type == -1:
        out += p.strings()
        p, i = s.get(group, f"{base}{i}"), i + 1
    return out


def _labels(s: C3DStructure, group: str, count: int) -> list[str]:
    """GROUP:LABELS for ``count`` points or channels; a blank or missing one is ``uname*N``."""
    given = [lab.strip() for lab in _strings(s, group, "LABELS")[:count]]
    given += [""] * (count - len(given))
    return [lab or f"uname*{k + 1}" for k, lab in enumerate(given)]


def _first_string(s: C3DStructure, group: str, name: str) -> str | None:
    values = _strings(s, group, name)
    return values[0].strip() if values else None


def _unique(labels: list[str], warnings: list[str]) -> list[str]:
    """Second and later uses of a label get ``_2``, ``_3`` ... (the first keeps its name)."""
    seen: set[str] = set(labels)
    counts: dict[str, int] = {}
    out, changed = [], []
    for lab in labels:
        if lab not in counts:
            counts[lab] = 1
            out.append(lab)
            continue
        n = counts[lab]
        while True:
            n += 1
            new = f"{lab}_{n}"
            if new not in seen:
                break
        counts[lab] = n
        seen.add(new)
        out.append(new)
        changed.append(new)
    if changed:
        warnings.append(f"{len(changed)} duplicate point label(s) made unique with a suffix: "
                        f"{', '.join(changed[:4])}{' ...' if len(changed) > 4 else ''}")
    return out


def _point_units(given: str | None, warnings: list[str]) -> str:
    """POINT:UNITS as mm, cm or m; empty is mm, and a cut-short word (FP1's 'mete') is read."""
    unit = (given or "").strip().lower()
    if unit in METRES:
        return unit
    if not unit:
        warnings.append("POINT:UNITS is empty: read as mm")
        return "mm"
    for prefix, meaning in (("mil", "mm"), ("cen", "cm"), ("met", "m")):
        if unit.startswith(prefix):
            warnings.append(f"POINT:UNITS {given!r} read as {meaning}")
            return meaning
    warnings.append(f"POINT:UNITS {given!r} is not mm, cm or m: read as mm")
    return "mm"


def _types_and_units(s: C3DStructure, labels: list[str], point_units: str):
    types = ["marker"] * len(labels)
    units = [point_units] * len(labels)
    index: dict[str, int] = {}
    for k, lab in enumerate(labels):
        index.setdefault(lab.upper(), k)
    for kind, (names, unit_name, default) in _TYPE_GROUPS.items():
        unit = _first_string(s, "POINT", unit_name)
        for name in _strings(s, "POINT", names):
            k = index.get(name.strip().upper())
            if k is not None:
                types[k] = kind
                units[k] = unit if unit is not None else default
    return types, units


def read_c3d(path: str | os.PathLike, *, zero_is_gap: bool = False) -> Recording:
    """Read ``path`` as docs/c3d-reading.md says; ArmsAnimationError (one line) if it is damaged.

    ``zero_is_gap``: an exact (0, 0, 0) is an invalid sample (systems that mark gaps so);
    by default it is a valid point at the origin.
    """
    s, fields, to_metres, warnings = describe(path)
    try:
        xyz, residuals, analog = read_data(s, to_metres, zero_is_gap, warnings)
    except OSError as exc:
        raise ArmsAnimationError(f"{s.path}: cannot be read ({exc.strerror or exc})") from None
    labels = tuple(_unique(list(fields.pop("labels")), warnings))  # base_labels: as given
    return Recording(labels=labels, points=xyz, residuals=residuals, analog=analog,
                     warnings=tuple(warnings), **fields)


def describe(path: str | os.PathLike):
    """Everything of a recording but its data: ``(structure, Recording fields, each point's
    factor to metres, warnings so far)``; the labels still as the file has them."""
    s = inspect_c3d(path)
    warnings = list(s.warnings)
    n, channels = s.point_count, s.analog_channels

    used_labels = _labels(s, "POINT", n)
    descriptions = [d.strip() for d in _strings(s, "POINT", "DESCRIPTIONS")[:n]]
    descriptions += [""] * (n - len(descriptions))

    units_p = _first_string(s, "POINT", "UNITS")
    point_units = _point_units(units_p, warnings if n else [])
    types, units = _types_and_units(s, used_labels, point_units)
    to_metres = np.array([METRES[point_units] if t == "marker" else 1.0 for t in types])

    analog_labels = _labels(s, "ANALOG", channels)
    analog_units = [u.strip() for u in _strings(s, "ANALOG", "UNITS")[:channels]]
    analog_units += [""] * (channels - len(analog_units))

    parameters = {g: {name: par.value() for name, par in group.items()}
                  for g, group in s.parameters.items()}
    fields = dict(
        path=s.path, labels=tuple(used_labels),
        descriptions=tuple(descriptions), types=tuple(types), units=tuple(units),
        point_units=point_units, rate=float(s.rate), first_frame=s.first_frame,
        analog_labels=tuple(analog_labels), analog_units=tuple(analog_units),
        analog_rate=float(s.rate * s.analog_samples) if channels else 0.0,
        parameters=parameters,
        x_screen=_first_string(s, "POINT", "X_SCREEN") or None,
        y_screen=_first_string(s, "POINT", "Y_SCREEN") or None,
        base_labels=tuple(used_labels))
    return s, fields, to_metres, warnings


def unique_labels(labels: list[str], warnings: list[str]) -> list[str]:
    """The labels as a ``Recording`` has them (duplicates suffixed, a warning said)."""
    return _unique(labels, warnings)


__all__ = ["Recording", "read_c3d", "TYPES"]
