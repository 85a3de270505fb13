"""``info``: summarise any C3D file (ours or a real recording) as a plain-text table."""

from __future__ import annotations

import os
from dataclasses import dataclass

from .c3d.format import C3DStructure, inspect_c3d, probe_c3d
from .errors import ArmsAnimationError

Range = tuple[tuple[float, float, float], tuple[float, float, float]]


@dataclass(frozen=True)
class PointSummary:
    """One point: its label and its range of motion over valid samples (None: none valid)."""

    label: str
    valid_samples: int
    range: Range | None


@dataclass(frozen=True)
class C3DSummary:
    """What ``info`` prints; coordinates are in the file's own ``units``."""

    path: str
    labels: tuple[str, ...]
    frame_count: int
    first_frame: int
    rate: float
    units: str
    duration: float  # seconds covered by the frames: frame_count / rate
    points: tuple[PointSummary, ...]
    analog_count: int
    analog_rate: float


def _strings(s: C3DStructure, group: str, base: str) -> list[str]:
    """GROUP:BASE, then BASE2, BASE3, ... (files with over 255 points split them)."""
    out: list[str] = []
    p, i = s.get(group, base), 2
    while p is not None and p.type == -1:
        out += p.strings()
        p, i = s.get(group, f"{base}{i}"), i + 1
    return out


def _number(s: C3DStructure, group: str, name: str, default: float) -> float:
    p = s.get(group, name)
    if p is None or p.type == -1 or not p.data:
        return default
    return p.floats()[0]


def read_summary(path: str | os.PathLike) -> C3DSummary:
    """Check ``path`` in pure Python, read it in a sandboxed child, and summarise it."""
    s = inspect_c3d(path)
    result = probe_c3d(s)
    n = s.point_count
    labels = _strings(s, "POINT", "LABELS")[:n]
    labels += [f"point {k + 1}" for k in range(len(labels), n)]
    units = next(iter(_strings(s, "POINT", "UNITS")), "")
    ranges = result.get("ranges", [])
    counts = result.get("valid_counts", [])
    if len(ranges) != n or len(counts) != n:
        raise ArmsAnimationError(f"{s.path}: could not be read as C3D (reader returned "
                                 f"{len(ranges)} of {n} points)")
    points = tuple(
        PointSummary(label, int(c), None if r is None else (tuple(r[0]), tuple(r[1])))
        for label, r, c in zip(labels, ranges, counts, strict=True)
    )
    analog_count = int(_number(s, "ANALOG", "USED", 0))
    analog_rate = _number(s, "ANALOG", "RATE", 0.0) if analog_count else 0.0
    return C3DSummary(
        path=s.path, labels=tuple(labels), frame_count=s.frame_count,
        first_frame=s.first_frame, rate=s.rate, units=units,
        duration=s.frame_count / s.rate, points=points,
        analog_count=analog_count, analog_rate=analog_rate,
    )


def _num(v: float) -> str:
    return f"{v:.1f}"


def format_summary(summary: C3DSummary) -> str:
    """Header lines, then one aligned row per point: min and max of X, Y and Z."""
    s = summary
    last = s.first_frame + s.frame_count - 1
    unit = s.units or "file units"
    lines = [
        f"file:     {s.path}",
        f"points:   {len(s.points)}",
        f"frames:   {s.frame_count} ({s.first_frame}..{last}) at {s.rate:g} Hz "
        f"= {s.duration:.3f} s",
        f"units:    {s.units or '(not given)'}",
        f"analogs:  {s.analog_count}" + (
            "" if not s.analog_count
            else f" at {s.analog_rate:g} Hz" if s.analog_rate > 0 else " (rate not given)"),
        "",
    ]
    head = ["label", "valid", "X min", "X max", "Y min", "Y max", "Z min", "Z max"]
    rows = []
    for p in s.points:
        if p.range is None:
            rows.append([p.label, str(p.valid_samples), "no valid samples"])
        else:
            lo, hi = p.range
            rows.append([p.label, str(p.valid_samples)]
                        + [_num(v) for axis in range(3) for v in (lo[axis], hi[axis])])
    widths = [len(h) for h in head]
    for r in rows:
        if len(r) == len(head):
            widths = [max(w, len(c)) for w, c in zip(widths, r, strict=True)]
    lab_w = max([widths[0]] + [len(r[0]) for r in rows])
    widths[0] = lab_w

    def fmt(cells: list[str]) -> str:
        out = [cells[0].ljust(widths[0]), cells[1].rjust(widths[1])]
        if len(cells) == 3:
            out.append(cells[2])
        else:
            out += [c.rjust(w) for c, w in zip(cells[2:], widths[2:], strict=True)]
        return "  ".join(out).rstrip()

    lines.append(f"range of motion per point ({unit}, valid samples only):")
    lines.append(fmt(head))
    lines += [fmt(r) for r in rows]
    return "\n".join(lines)
