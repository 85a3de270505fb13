"""``info``: summarise any C3D file (ours or a real recording), as text or as JSON.

A file is summarised as it is read, a few megabytes of frames at a time, so
neither its time nor its memory grows past a plain read's at any length (a
``Recording`` already in memory is summarised by :func:`summarise`). Each
point's coordinate range is in the file's own units for its type (markers in
POINT:UNITS, angles in degrees ...).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from fnmatch import fnmatchcase

import numpy as np

from .c3d.data import point_ranges
from .c3d.reader import METRES, TYPES, Recording, describe, unique_labels
from .errors import ArmsAnimationError

_PLURAL = {"marker": "markers", "angle": "angles", "force": "forces", "moment": "moments",
           "power": "powers", "scalar": "scalars"}


@dataclass(frozen=True)
class PointSummary:
    """One point: its coordinate range over valid samples (None: no valid sample)."""

    label: str
    description: str
    type: str
    units: str
    valid: int
    min: tuple[float, float, float] | None
    max: tuple[float, float, float] | None


@dataclass(frozen=True)
class C3DSummary:
    """What ``info`` prints; ranges are in each point's units in the file."""

    path: str
    frames: int
    first_frame: int
    rate: float
    units: str
    points: tuple[PointSummary, ...]  # those the pattern selected, in the file's order
    total_points: int
    analog_labels: tuple[str, ...]
    analog_units: tuple[str, ...]
    analog_rate: float
    warnings: tuple[str, ...]

    @property
    def duration(self) -> float:
        return self.frames / self.rate


def summarise(rec: Recording, pattern: str | None = None) -> C3DSummary:
    """Ranges of the points whose label matches ``pattern`` (a glob, case-insensitive)."""
    chosen = _chosen(rec.path, rec.labels, pattern)
    xyz = rec.points[:, chosen]
    scale = np.array([1.0 / METRES[rec.point_units] if rec.types[k] == "marker" else 1.0
                      for k in chosen])
    valid = np.isfinite(xyz[:, :, 0] + xyz[:, :, 1] + xyz[:, :, 2])  # all three finite
    only = np.where(valid[..., None], xyz, np.nan)
    lo = np.fmin.reduce(only, axis=0, initial=np.nan) * scale[:, None]  # NaN: none valid
    hi = np.fmax.reduce(only, axis=0, initial=np.nan) * scale[:, None]
    return _summary(rec.path, rec.frames, rec.first_frame, rec.rate, rec.point_units,
                    rec.labels, rec.descriptions, rec.types, rec.units, chosen,
                    valid.sum(axis=0), lo, hi, rec.analog_labels, rec.analog_units,
                    rec.analog_rate, rec.warnings)


def read_summary(path: str | os.PathLike, pattern: str | None = None) -> C3DSummary:
    """The summary of the file at ``path``, read in blocks of frames (see :func:`summarise`)."""
    s, fields, _, warnings = describe(path)
    labels = tuple(unique_labels(list(fields["labels"]), []))
    chosen = _chosen(fields["path"], labels, pattern)
    try:
        counts, lo, hi = point_ranges(s, np.ones(s.point_count), chosen, warnings)
    except OSError as exc:
        raise ArmsAnimationError(f"{s.path}: cannot be read ({exc.strerror or exc})") from None
    labels = tuple(unique_labels(list(fields["labels"]), warnings))  # its warning, in order
    return _summary(fields["path"], s.frame_count, fields["first_frame"], fields["rate"],
                    fields["point_units"], labels, fields["descriptions"], fields["types"],
                    fields["units"], chosen, counts, lo, hi, fields["analog_labels"],
                    fields["analog_units"], fields["analog_rate"], tuple(warnings))


def _chosen(path: str, labels: tuple[str, ...], pattern: str | None) -> list[int]:
    chosen = [k for k, lab in enumerate(labels)
              if pattern is None or fnmatchcase(lab.upper(), pattern.upper())]
    if pattern is not None and not chosen:
        raise ArmsAnimationError(f"{path}: no point label matches {pattern!r} "
                                 f"({len(labels)} points)", option="points")
    return chosen


def _summary(path, frames, first_frame, rate, point_units, labels, descriptions, types,
             units, chosen, counts, lo, hi, analog_labels, analog_units, analog_rate,
             warnings) -> C3DSummary:
    counts, lo, hi = np.asarray(counts).tolist(), np.asarray(lo).tolist(), np.asarray(hi).tolist()
    points = tuple(
        PointSummary(labels[k], descriptions[k], types[k], units[k], n,
                     tuple(lo[i]) if n else None, tuple(hi[i]) if n else None)
        for i, (k, n) in enumerate(zip(chosen, counts, strict=True)))
    return C3DSummary(path, int(frames), first_frame, rate, point_units, points, len(labels),
                      analog_labels, analog_units, analog_rate, tuple(warnings))


def summary_json(s: C3DSummary) -> dict:
    """The object the command line prints as JSON."""
    return {
        "file": s.path, "frames": s.frames, "first_frame": s.first_frame, "rate": s.rate,
        "units": s.units,
        "points": [{"label": p.label, "description": p.description, "type": p.type,
                    "units": p.units, "valid": p.valid,
                    "min": list(p.min) if p.min else None,
                    "max": list(p.max) if p.max else None} for p in s.points],
        "analog": {"channels": len(s.analog_labels), "rate": s.analog_rate,
                   "labels": list(s.analog_labels), "units": list(s.analog_units)},
        "warnings": list(s.warnings),
    }


def _one_decimal(value: float) -> str:
    """The value to 0.1; a value that rounds to zero reads 0.0, never -0.0."""
    text = f"{value:.1f}"
    return "0.0" if text == "-0.0" else text


def _table(points: tuple[PointSummary, ...]) -> list[str]:
    head = ["label", "valid", "X min", "X max", "Y min", "Y max", "Z min", "Z max"]
    rows = [[p.label, str(p.valid)] + ([_one_decimal(v) for axis in range(3)
                                        for v in (p.min[axis], p.max[axis])]
                                       if p.min else ["no valid samples"]) for p in points]
    widths = [max([len(h)] + [len(r[i]) for r in rows if len(r) == len(head) or i < 2])
              for i, h in enumerate(head)]

    def fmt(cells: list[str]) -> str:
        out = [cells[0].ljust(widths[0]), cells[1].rjust(widths[1])]
        out += cells[2:] if len(cells) == 3 else \
            [c.rjust(w) for c, w in zip(cells[2:], widths[2:], strict=True)]
        return "  ".join(out).rstrip()

    return [fmt(head)] + [fmt(r) for r in rows]


def format_summary(s: C3DSummary) -> str:
    """Header lines, then per point type a table of coordinate ranges in its own units."""
    last = s.first_frame + s.frames - 1
    kinds = [t for t in TYPES if any(p.type == t for p in s.points)]
    counts = ", ".join(f"{n} {t if n == 1 else _PLURAL[t]}"
                       for t in kinds for n in [sum(p.type == t for p in s.points)])
    shown = "" if len(s.points) == s.total_points else f" of {s.total_points}"
    channels = len(s.analog_labels)
    lines = [
        f"file:     {s.path}",
        f"points:   {len(s.points)}{shown}" + (f" ({counts})" if counts else ""),
        f"frames:   {s.frames} ({s.first_frame}..{last}) at {s.rate:g} Hz "
        f"= {s.duration:.3f} s",
        f"units:    {s.units}",
        f"analogs:  {channels}" + (f" at {s.analog_rate:g} Hz" if channels else ""),
    ]
    for t in kinds:
        group = tuple(p for p in s.points if p.type == t)
        units = sorted({p.units or "no unit" for p in group})
        lines += ["", f"{_PLURAL[t]}: coordinate range ({', '.join(units)}, "
                  "valid samples only)"]
        lines += _table(group)
    if channels:
        lines.append("")
        line = "analog channels:"
        for lab, unit in zip(s.analog_labels, s.analog_units, strict=True):
            item = f"{lab} ({unit})" if unit else lab
            if len(line) + len(item) + 2 > 100:  # wrapped between channels, never inside one
                lines.append(line + ",")
                line = " "
            line += (" " if line.endswith(":") or line == " " else ", ") + item
        lines.append(line)
    return "\n".join(lines)
