"""Points and analog channels one C3D file lends to another as it is written, a block at a time.

A fitted file keeps its recording's markers, analog channels and force
platforms beside our points (docs/model.md, the C3D layout). Holding the
recording again would double the fit's memory, so what is carried is a
description (which points, their factors to the written units, the ANALOG and
FORCE_PLATFORM records) and :meth:`Carried.frames` reads the source's data
section for a range of frames when the writer needs it.

Analog samples travel as the stored words (a 16-bit integer is exact as a
32-bit float; a float is copied), with ANALOG:SCALE, OFFSET, GEN_SCALE and
FORMAT as the source has them, so every reader scales them to the same values.
A point's fourth word (residual and camera mask) is kept as the signed 16-bit
word the source stores; an invalid sample is written 0, 0, 0 with -1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ArmsAnimationError
from .data import raw_frames, validity
from .format import C3DStructure

GROUPS = ("ANALOG", "FORCE_PLATFORM")  # copied record by record (ANALOG:USED is the writer's)
# Groups the writer makes itself or that say who made the file, never copied from another:
# the points, analog and events of the written file, its trial's frames, its maker
OWN_GROUPS = ("POINT", "ANALOG", "FORCE_PLATFORM", "EVENT", "TRIAL", "MANUFACTURER", "EZC3D",
              "ROTATION")
MAX_CHANNELS = 255  # one dimension of ANALOG:LABELS: more need LABELS2 ..., not written here
MAX_TEXT = 255  # a text's length is a parameter's first dimension: one byte


@dataclass(frozen=True)
class Carried:
    """Which points of ``structure``'s file are written, as what, and its analog channels."""

    structure: C3DStructure
    columns: tuple[int, ...]  # the source's point indices, in the order written
    labels: tuple[str, ...]
    descriptions: tuple[str, ...]
    kinds: tuple[str, ...]  # "marker", or the POINT type list it goes in: "angle", "force" ...
    factors: tuple[float, ...]  # per point: a stored value times this is the written one
    units: tuple[tuple[str, str], ...] = ()  # (kind, unit): POINT:FORCE_UNITS ... to write
    analog_labels: tuple[str, ...] = ()
    analog_units: tuple[str, ...] = ()
    analog: bool = True  # the analog channels (and force platforms) come too
    residual_scale: float = 1.0  # mm in one step of a residual: the source's |scale| in mm
    # EVENT's other records, one value an event (Nexus' DESCRIPTIONS, ICON_IDS ...), for the
    # events written when they are the source's: (name, type, value)
    event_parameters: tuple[tuple[str, int, object], ...] = ()
    # the source's other groups copied whole (SUBJECTS, PROCESSING, EVENT_CONTEXT ...)
    other_groups: tuple[str, ...] = ()

    @property
    def analog_channels(self) -> int:
        return self.structure.analog_channels if self.analog else 0

    @property
    def analog_samples(self) -> int:
        return self.structure.analog_samples if self.analog_channels else 1

    @property
    def analog_values(self) -> int:
        """Analog values per frame."""
        return self.analog_channels * self.analog_samples

    def check(self, frames: int, rate: float, first_frame: int) -> None:
        """Refuse a source whose frames are not the written file's (changed since, or another)."""
        s = self.structure
        if s.frame_count != frames or s.first_frame != first_frame \
                or not np.isclose(s.rate, rate, rtol=1e-6):
            raise ArmsAnimationError(
                f"{s.path}: its frames ({s.frame_count} from {s.first_frame} at {s.rate:g} "
                f"Hz) are not the fitted ones ({frames} from {first_frame} at {rate:g} Hz): "
                "was it changed since?")

    def parameters(self) -> list[tuple[str, str, int, object]]:
        """``(group, name, type, value)`` of the ANALOG and FORCE_PLATFORM records to write;
        the channels' labels and units as the reader names them, one per channel."""
        if not self.analog_channels:
            return []
        out = []
        for group in GROUPS:
            out += [record for record in _records(self.structure, group)
                    if group != "ANALOG" or record[1] not in ("USED", "LABELS", "UNITS",
                                                             "DESCRIPTIONS")]
        descriptions = self.structure.get("ANALOG", "DESCRIPTIONS")
        said = descriptions.strings() if descriptions is not None and \
            descriptions.type == -1 else []
        said = [_printable(d)[:MAX_TEXT] for d in said[:self.analog_channels]]
        said += [""] * (self.analog_channels - len(said))
        out += [("ANALOG", "LABELS", -1, list(self.analog_labels)),
                ("ANALOG", "DESCRIPTIONS", -1, said),
                ("ANALOG", "UNITS", -1, list(self.analog_units))]
        return out

    def other_records(self) -> list[tuple[str, str, int, object]]:
        """``(group, name, type, value)`` of the other groups kept, texts as printable
        ASCII (a file's text is data)."""
        out = []
        for group in self.other_groups:
            for g, name, kind, value in _records(self.structure, group):
                if kind == -1:
                    value = [_printable(v)[:MAX_TEXT] for v in value]
                out.append((g, name, kind, value))
        return out

    def frames(self, start: int, stop: int) -> tuple[np.ndarray, np.ndarray]:
        """Frames ``start`` to ``stop`` (0-based) as written: points (n, k, 4) float32 (x, y, z,
        the fourth word) and analog (n, values) float32 (the stored words)."""
        s = self.structure
        raw = raw_frames(s, start, stop)
        n = stop - start
        block = raw[:, : 4 * s.point_count].reshape(n, s.point_count, 4)[:, list(self.columns)]
        word = validity(block[:, :, 3], s.is_float)
        points = np.empty((n, len(self.columns), 4), dtype=np.float32)
        with np.errstate(invalid="ignore", over="ignore"):
            np.multiply(block[:, :, :3], np.asarray(self.factors)[None, :, None],
                        out=points[:, :, :3], casting="unsafe")
        invalid = (word < 0) | ~np.isfinite(points[:, :, :3]).all(axis=2)
        points[:, :, 3] = np.where(invalid, -1.0, word)
        points[:, :, :3][invalid] = 0.0
        first = 4 * s.point_count
        values = raw[:, first : first + self.analog_values]
        if not s.is_float and _unsigned(s):
            values = values.view(values.dtype.str.replace("i", "u"))
        return points, values.astype(np.float32)


def _records(s: C3DStructure, group: str) -> list[tuple[str, str, int, object]]:
    """Every parameter of ``group`` as ``(group, name, type, value)`` to write again: a text
    list, or numbers in their dimensions (bytes as integers); one whose numbers do not
    fill its dimensions is left out."""
    out = []
    for name, p in s.parameters.get(group, {}).items():
        if p.type == -1:
            value = p.strings() or [""]
        else:
            numbers = p.numbers()
            if p.dims and len(numbers) != int(np.prod(p.dims)):
                continue
            value = numbers.reshape(p.dims, order="F") if p.dims else numbers[:1]
            if p.type == 4:
                value = value.astype(np.float64)
            if not value.size:
                continue
        out.append((group, p.spelled or name, 4 if p.type == 4 else -1 if p.type == -1 else 2,
                    value))
    return out


def _unsigned(s: C3DStructure) -> bool:
    fmt = s.get("ANALOG", "FORMAT")
    return fmt is not None and fmt.type == -1 and \
        (fmt.strings() or [""])[0].strip().upper() == "UNSIGNED"


def _printable(text: str) -> str:
    """``text`` with anything but printable ASCII as ``?`` (a description is data)."""
    return "".join(ch if 0x20 <= ord(ch) < 0x7F else "?" for ch in text)


__all__ = ["Carried", "GROUPS", "MAX_CHANNELS", "MAX_TEXT", "OWN_GROUPS"]
