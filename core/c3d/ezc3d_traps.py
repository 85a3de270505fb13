"""The header and parameter section of the files we write: made by ezc3d, then fixed.

ezc3d (1.7.2) stays the writer of these two sections, and every trap of it that
the project stands between the user and is owned here (docs/model.md, the C3D layout):

- a missing POINT:RATE aborts the interpreter: it is always set;
- with no analog channels it writes ANALOG:RATE 0 (some readers divide by it)
  and an empty ANALOG:BITS (BTK and Mokka warn): it is given a zero-channel
  analog block sampled once per frame, and BITS 16;
- it holds every frame as C++ objects (about 5 GB for 1,000,000 frames of 15
  points, 8-11 s to write): it writes a consistent file of ONE frame, every
  field that depends on the frame count is patched here (header words 4, 5
  and 9, POINT:FRAMES, DATA_START, LONG_FRAMES, TRIAL:ACTUAL_END_FIELD) and
  :mod:`.writer` writes the data block with numpy;
- it reads a file whose header says 65,535 for the last frame to the end of
  the file, and only when the file has no ROTATION group: the ROTATION and
  EZC3D groups it appends are dropped, from every file, so there is one
  layout, and such a file ends at its last frame (:func:`padding`);
- a label over 255 characters makes an unreadable file: :mod:`.writer` refuses
  labels over 16 before ezc3d is called.

Dropping groups shortens the parameter section, and BTK (the library behind
Mokka) checks its length: it adds up the bytes of the records it walks up to a
zero name length (or up to the name of a record whose next-record pointer is 0)
and warns unless ``ceil(bytes / 512)`` equals the block count in the section's
third byte (``btkC3DFileIO.cpp``). So the last record kept points at a zero
byte, the block count is that of the bytes up to and including it, and the data
start (header word 9 and POINT:DATA_START) follows the shortened section.
The section's bytes are located with :func:`.format.inspect_c3d`.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Mapping, Sequence

import numpy as np

from ..errors import ArmsAnimationError
from ..version import version
from .format import BLOCK, inspect_c3d

HEADER_FRAME_LIMIT = 65535  # the header's frame fields are 16-bit
_DROPPED = ("ROTATION", "EZC3D")
_INT = 2  # parameter type codes
_FLOAT = 4
_TEXT = -1


def sections(tmp: str, *, labels: Sequence[str], descriptions: Sequence[str], fps: float,
             frames: int, first_frame: int, screen: tuple[str, str],
             angles: Sequence[str], events: Sequence[tuple[str, str, float]] = (),
             processing: Mapping[str, float] | None = None, carried=None) -> bytes:
    """Header and parameter section for ``frames`` float frames, whole 512-byte blocks.

    ezc3d writes a one-frame file to ``tmp`` (scratch; the caller overwrites it);
    the bytes before its data block come back fixed for the real frame count.
    The data block is to follow at once: ``len(result)`` is its byte offset.
    ``carried`` (a :class:`.carried.Carried`): its points' type lists and units, its
    analog channels and their ANALOG and FORCE_PLATFORM records.
    """
    c = _one_frame(labels, descriptions, fps, frames, first_frame, screen, angles, events,
                   processing)
    if carried is not None:
        _lend(c, carried, angles)
    try:
        c.write(tmp)
    except Exception as exc:  # ezc3d raises assorted C++-derived errors
        raise ArmsAnimationError(f"ezc3d could not write the parameters ({exc})") from None
    s = inspect_c3d(tmp)
    with open(tmp, "rb") as fh:
        raw = bytearray(fh.read(s.data_start))
    raw = _fix(raw, s, frames, first_frame)
    if carried is not None and carried.labels:  # ezc3d's header keeps -1: the parameter's
        struct.pack_into("<f", raw, 12, -carried.residual_scale)
    return bytes(raw)


def _one_frame(labels, descriptions, fps, frames, first_frame, screen, angles, events=(),
               processing=None):
    import ezc3d

    points = len(labels)
    c = ezc3d.c3d()
    c["data"]["points"] = np.zeros((4, points, 1))
    c["data"]["meta_points"]["residuals"] = np.zeros((1, points, 1))
    c["data"]["analogs"] = np.zeros((1, 0, 1))
    par = c["parameters"]
    point = par["POINT"]
    point["RATE"]["value"] = np.array([fps])
    point["LABELS"]["value"] = list(labels)
    point["DESCRIPTIONS"]["value"] = list(descriptions)
    point["UNITS"]["value"] = ["mm"]

    def put(group: str, name: str, kind: int, value) -> None:
        if group not in par:
            par[group] = {"__METADATA__": {"DESCRIPTION": "", "IS_LOCKED": False}}
        par[group][name] = {"type": kind, "description": "", "is_locked": False, "value": value}

    put("POINT", "X_SCREEN", _TEXT, [screen[0]])
    put("POINT", "Y_SCREEN", _TEXT, [screen[1]])
    if angles:
        put("POINT", "ANGLES", _TEXT, list(angles))
        put("POINT", "ANGLE_UNITS", _TEXT, ["deg"])
    if _is_long(frames, first_frame):  # its value, like every count, is patched by _fix
        put("POINT", "LONG_FRAMES", _FLOAT, np.array([1.0]))
    put("ANALOG", "BITS", _INT, np.array([16]))
    put("ANALOG", "FORMAT", _TEXT, ["SIGNED"])
    if events:  # TIMES: a (minutes, seconds) pair per event, as Nexus writes them
        put("EVENT", "USED", _INT, np.array([len(events)]))
        put("EVENT", "CONTEXTS", _TEXT, [context for context, _, _ in events])
        put("EVENT", "LABELS", _TEXT, [label for _, label, _ in events])
        put("EVENT", "TIMES", _FLOAT, np.array([[0.0] * len(events),
                                                 [seconds for _, _, seconds in events]]))
    for name, value in (processing or {}).items():  # as Nexus keeps a subject's values
        put("PROCESSING", name, _FLOAT, np.array([value]))
    put("MANUFACTURER", "COMPANY", _TEXT, ["Arms Animation"])  # who wrote the file
    put("MANUFACTURER", "SOFTWARE", _TEXT, ["arms-animation"])
    put("MANUFACTURER", "VERSION_LABEL", _TEXT, [version()])
    put("TRIAL", "ACTUAL_START_FIELD", _INT, np.array(_words(first_frame)))
    put("TRIAL", "ACTUAL_END_FIELD", _INT, np.array(_words(first_frame)))  # one frame
    return c


_TYPE_LISTS = {"angle": "ANGLES", "force": "FORCES", "moment": "MOMENTS", "power": "POWERS",
               "scalar": "SCALARS", "reaction": "REACTIONS"}
_UNIT_NAMES = {"force": "FORCE_UNITS", "moment": "MOMENT_UNITS", "power": "POWER_UNITS",
               "scalar": "SCALAR_UNITS", "reaction": "REACTION_UNITS"}


def _lend(c, carried, angles: Sequence[str]) -> None:
    """The carried points in POINT's type lists; the analog block, ANALOG and FORCE_PLATFORM."""
    par = c["parameters"]
    for kind, name in _TYPE_LISTS.items():
        listed = [lab for lab, k in zip(carried.labels, carried.kinds, strict=True) if k == kind]
        if kind == "angle" and listed:
            _set(par, "POINT", "ANGLES", _TEXT, list(angles) + listed)
            _set(par, "POINT", "ANGLE_UNITS", _TEXT, ["deg"])
        elif listed:
            _set(par, "POINT", name, _TEXT, listed)
    if carried.labels:  # a residual is its 8 bits times |POINT:SCALE|: the source's, in mm
        par["POINT"]["SCALE"]["value"] = np.array([-carried.residual_scale])
    for kind, unit in carried.units:
        if kind in _UNIT_NAMES:
            _set(par, "POINT", _UNIT_NAMES[kind], _TEXT, [unit or " "])
    if "EVENT" in par:
        for name, kind, value in carried.event_parameters:
            _set(par, "EVENT", name, kind, value)
    for group, name, kind, value in carried.other_records():  # ours stand (PROCESSING ...)
        if name.upper() not in {n.upper() for n in par.get(group, {})}:
            _set(par, group, name, kind, value)
    channels = carried.analog_channels
    if not channels:
        return
    c["data"]["analogs"] = np.zeros((1, channels, carried.analog_samples))
    rate = carried.structure.get("ANALOG", "RATE")
    given = float(rate.numbers()[0]) if rate is not None and rate.type != _TEXT \
        and rate.data else 0.0
    par["ANALOG"]["RATE"]["value"] = np.array(
        [given if math.isfinite(given) and given > 0
         else carried.structure.rate * carried.analog_samples])
    for group, name, kind, value in carried.parameters():
        if (group, name) == ("ANALOG", "BITS") and not _bits(value):
            continue  # BTK warns on any other: ours (16) stands
        if (group, name) == ("ANALOG", "RATE"):
            continue
        _set(par, group, name, kind, value)


def _bits(value) -> bool:
    values = np.asarray(value).ravel()
    return values.size == 1 and int(values[0]) in (8, 10, 12, 14, 16)


def _set(par, group: str, name: str, kind: int, value) -> None:
    if group not in par:
        par[group] = {"__METADATA__": {"DESCRIPTION": "", "IS_LOCKED": False}}
    par[group][name] = {"type": kind, "description": "", "is_locked": False, "value": value}


def padding(end: int, frames: int, first_frame: int) -> bytes:
    """Zeros after the last frame, at byte ``end``, up to the next 512-byte block.

    None where the header's last frame says 65535: ezc3d then reads frames up to
    the end of the file, and would take padding for one or two more frames.
    """
    if first_frame + frames - 1 >= HEADER_FRAME_LIMIT:
        return b""
    return bytes(-end % BLOCK)


def _is_long(frames: int, first_frame: int) -> bool:
    """The header's last-frame field cannot hold the last frame."""
    return first_frame + frames - 1 > HEADER_FRAME_LIMIT


def _words(value: int) -> list[int]:
    """Two 16-bit words, low first, as signed numbers (ezc3d's INT is signed)."""
    return [int(np.int16(np.uint16(value & 0xFFFF))), int(np.int16(np.uint16(value >> 16)))]


def _fix(raw: bytearray, s, frames: int, first_frame: int) -> bytearray:
    """Drop ezc3d's own groups, end the section BTK's way, patch counts and data start."""
    start = (raw[0] - 1) * BLOCK  # the parameter section
    cut = next((i for i, (_, grp) in enumerate(s.layout) if grp in _DROPPED), len(s.layout))
    if cut == 0 or any(grp not in _DROPPED for _, grp in s.layout[cut:]):
        raise ArmsAnimationError("unexpected parameter layout from ezc3d")
    last = s.layout[cut - 1][0]
    name_end = last + 2 + abs(struct.unpack_from("<b", raw, last)[0])
    pointer = struct.unpack_from("<H", raw, name_end)[0]
    end = name_end + pointer  # where the last record kept says the next one starts
    if pointer == 0 or end >= len(raw):
        raise ArmsAnimationError("unexpected parameter layout from ezc3d")
    blocks = math.ceil((end + 1 - start) / BLOCK)  # the terminator byte counts (BTK)
    raw[end:] = bytes(start + blocks * BLOCK - end)  # terminator and padding: zeros
    raw[start + 2] = blocks
    data_block = raw[0] + blocks
    last_frame = first_frame + frames - 1
    struct.pack_into("<HH", raw, 6, first_frame, min(last_frame, HEADER_FRAME_LIMIT))
    struct.pack_into("<H", raw, 16, data_block)
    _put(raw, s, "POINT", "FRAMES", "<H", min(frames, HEADER_FRAME_LIMIT))
    _put(raw, s, "POINT", "DATA_START", "<H", data_block)
    _put(raw, s, "TRIAL", "ACTUAL_END_FIELD", "<HH", last_frame & 0xFFFF, last_frame >> 16)
    if _is_long(frames, first_frame):
        _put(raw, s, "POINT", "LONG_FRAMES", "<f", float(frames))
    return raw


def _put(raw: bytearray, s, group: str, name: str, fmt: str, *values) -> None:
    """Overwrite the values of one parameter record in place (same size, same type)."""
    p = s.get(group, name)
    if p is None or len(p.data) != struct.calcsize(fmt):
        raise ArmsAnimationError(f"unexpected {group}:{name} from ezc3d")
    # record: name length, group id, name, next-record pointer, type, dimensions, values
    at = p.offset + 2 + len(p.name) + 2 + 2 + len(p.dims)
    struct.pack_into(fmt, raw, at, *values)
