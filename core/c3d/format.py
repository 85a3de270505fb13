"""The C3D format, decoded once: header, parameter section, processor types, data layout.

:func:`inspect_c3d` reads the header and the parameter section (never the
data) and settles where every frame lies, following docs/c3d-reading.md and what
BTK (the library behind Mokka) reads: tolerable quirks become one-line
warnings, true damage an :class:`ArmsAnimationError` naming the file. Every
size is checked against the file's size before anything is allocated, so a
damaged file costs at most a read of its header and parameter blocks.
"""

from __future__ import annotations

import math
import os
import stat
import struct
from dataclasses import dataclass, field

import numpy as np

from ..errors import ArmsAnimationError

BLOCK = 512
INTEL, DEC, MIPS = 84, 85, 86
PROCESSORS = {INTEL: "Intel", DEC: "DEC", MIPS: "SGI/MIPS"}
_TYPES = (-1, 1, 2, 4)  # character, byte, 16-bit integer, float
_LONG = 65535  # a header frame field at its limit: the count is in the parameters
_FLOAT_EPS = 1.1920929e-07  # float32's: scales that differ by less are the same


def decode_floats(raw: bytes | np.ndarray, processor: int) -> np.ndarray:
    """4-byte floats in the file's convention, as float32 (DEC is VAX F: swapped words, /4)."""
    buf = np.frombuffer(raw, dtype=np.uint8) if isinstance(raw, bytes | bytearray) else raw
    if processor == MIPS:
        return buf.view(">f4").astype(np.float32)
    if processor == DEC:
        swapped = buf.reshape(-1, 2, 2)[:, ::-1, :].reshape(-1).copy().view("<f4")
        return swapped / np.float32(4.0)
    return buf.view("<f4")


@dataclass(frozen=True)
class Parameter:
    """One parameter record: its raw values and what is needed to decode them."""

    group: str
    name: str
    type: int
    dims: tuple[int, ...]
    data: bytes
    offset: int  # byte offset of the record in the file
    processor: int
    spelled: str = ""  # the name as the file writes it (``name`` is its upper case)

    def numbers(self) -> np.ndarray:
        """The values, flat in file order: int64 for bytes and integers, float64 for floats."""
        if self.type == 4:
            return decode_floats(self.data, self.processor).astype(np.float64)
        if self.type == 2:
            order = ">" if self.processor == MIPS else "<"
            return np.frombuffer(self.data, dtype=order + "i2").astype(np.int64)
        if self.type == 1:
            return np.frombuffer(self.data, dtype=np.int8).astype(np.int64)
        return np.zeros(0, dtype=np.int64)

    def count(self) -> int | None:
        """The first value as a count (16-bit integers read unsigned), None if absent."""
        values = self.numbers()
        if not len(values) or self.type == -1:
            return None
        if self.type == 2:
            return int(values[0]) & 0xFFFF
        if self.type == 1:
            return int(values[0]) & 0xFF
        v = float(values[0])
        return int(v) if np.isfinite(v) and 0 <= v < 2**31 else None

    def strings(self) -> list[str]:
        """Character values split by the first dimension, trailing blanks and NULs stripped."""
        text = self.data.decode("latin-1")
        if len(self.dims) < 2:
            return [text.rstrip(" \x00")]
        width = self.dims[0]
        if width == 0:
            return []
        return [text[i : i + width].rstrip(" \x00") for i in range(0, len(text), width)]

    def value(self) -> np.ndarray | list[str]:
        return self.strings() if self.type == -1 else self.numbers()


@dataclass(frozen=True)
class C3DStructure:
    """Where everything lies in one C3D file, settled and checked against its size."""

    path: str
    size: int
    processor: int
    is_float: bool
    scale: float  # the point scale in force (the header's unless it is unusable)
    point_count: int
    analog_values: int  # per frame: analog channels x samples per frame
    analog_samples: int  # samples of each channel per frame
    first_frame: int
    frame_count: int  # frames actually read (a truncated file: those that exist)
    rate: float
    data_start: int  # byte offset of the data section
    frame_bytes: int
    parameters: dict[str, dict[str, Parameter]] = field(repr=False)
    layout: tuple[tuple[int, str], ...] = field(repr=False)  # (offset, group) per record
    section_end: int = 0  # byte offset where the parameter section ends
    warnings: tuple[str, ...] = ()

    @property
    def analog_channels(self) -> int:
        return self.analog_values // self.analog_samples if self.analog_samples else 0

    def get(self, group: str, name: str) -> Parameter | None:
        return self.parameters.get(group.upper(), {}).get(name.upper())


class _Fail(ArmsAnimationError):
    pass


def open_regular(path: str):
    """Open a regular file for reading; a FIFO, device or directory is refused at once."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise _Fail(f"{path}: no such file") from None
    except OSError as exc:
        raise _Fail(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if stat.S_ISDIR(st.st_mode):
        raise _Fail(f"{path}: is a directory, not a C3D file")
    if not stat.S_ISREG(st.st_mode):
        raise _Fail(f"{path}: is not a regular file (a pipe or a device), not a C3D file")
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
    except OSError as exc:
        raise _Fail(f"{path}: cannot be read ({exc.strerror or exc})") from None
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode):  # swapped for something else between stat and open
        os.close(fd)
        raise _Fail(f"{path}: is not a regular file, not a C3D file")
    return os.fdopen(fd, "rb"), st.st_size


class _Walk:
    """The parameter records, walked once with every bound checked (docs/c3d-reading.md)."""

    def __init__(self, path: str, buf: bytes, base: int, processor: int, data_start: int):
        self.path, self.buf, self.base, self.processor = path, buf, base, processor
        self.data_start = data_start
        self.order = ">" if processor == MIPS else "<"
        self.groups: dict[int, str] = {}
        self.records: list[tuple[int, str, int, tuple[int, ...], bytes, int, str]] = []
        self.layout: list[tuple[int, int]] = []
        self.warnings: list[str] = []
        self.end = 4  # where the records end (relative to the section start)

    def fail(self, at: int, what: str) -> _Fail:
        return _Fail(f"{self.path}: parameter section is damaged at byte {self.base + at} "
                     f"({what})")

    def need(self, at: int, upto: int, what: str) -> None:
        if upto > len(self.buf):
            raise _Fail(f"{self.path}: {what} at byte {self.base + at} runs on into the data, "
                        f"which starts at byte {self.data_start}")

    def run(self) -> None:
        buf, pos = self.buf, 4
        while True:
            self.need(pos, pos + 1, "the parameter section")
            nchars = abs(struct.unpack_from("b", buf, pos)[0])
            if nchars == 0:
                self.end = pos + 1
                return
            self.need(pos, pos + 2 + nchars + 2, "a parameter record")
            gid = struct.unpack_from("b", buf, pos + 1)[0]
            if gid == 0:
                raise self.fail(pos, "a record with group id 0")
            raw_name = buf[pos + 2 : pos + 2 + nchars]
            if not all(0x20 <= c < 0x7F for c in raw_name):
                raise self.fail(pos, f"record name {raw_name!r} is not text")
            spelled = raw_name.decode("ascii")
            name = spelled.upper()
            name_end = pos + 2 + nchars
            offset = struct.unpack_from(self.order + "H", buf, name_end)[0]
            body = name_end + 2
            if gid < 0:
                self.need(pos, body + 1, f"group {name}")
                rec_end = body + 1 + buf[body]
                self.need(pos, rec_end, f"group {name}")
                self.groups.setdefault(-gid, name)
                if self.groups[-gid] != name:
                    self.warnings.append(f"group id {-gid} is defined twice ({self.groups[-gid]}"
                                         f" and {name}): the first stands")
            else:
                self.need(pos, body + 2, f"parameter {name}")
                ptype = struct.unpack_from("b", buf, body)[0]
                if ptype not in _TYPES:
                    raise self.fail(pos, f"parameter {name} has unknown type {ptype}")
                ndims = buf[body + 1]
                if ndims > 7:
                    raise self.fail(pos, f"parameter {name} has {ndims} dimensions")
                self.need(pos, body + 2 + ndims, f"parameter {name}")
                dims = tuple(buf[body + 2 : body + 2 + ndims])
                values_at = body + 2 + ndims
                values_end = values_at + math.prod(dims) * abs(ptype)
                self.need(pos, values_end + 1, f"parameter {name}")
                if offset and values_end > name_end + offset:
                    raise self.fail(pos, f"parameter {name} holds {values_end - values_at} "
                                    "bytes of values but the next record starts "
                                    f"{values_end - name_end - offset} bytes before they end")
                rec_end = values_end + 1 + buf[values_end]
                if offset and rec_end > name_end + offset:
                    self.warnings.append(f"the description of parameter {name} runs into the "
                                         "next record: cut there")
                    rec_end = name_end + offset
                self.need(pos, rec_end, f"parameter {name}")
                self.records.append((gid, name, ptype, dims, bytes(buf[values_at:values_end]),
                                     self.base + pos, spelled))
            self.layout.append((self.base + pos, abs(gid)))
            self.end = rec_end
            if offset == 0:
                return
            nxt = name_end + offset
            if nxt >= len(self.buf):
                self.warnings.append(f"the record after {name} would lie in the data: "
                                     "the parameters end there")
                return
            pos = nxt

    def parameters(self) -> dict[str, dict[str, Parameter]]:
        params: dict[str, dict[str, Parameter]] = {g: {} for g in self.groups.values()}
        orphans: dict[int, list[str]] = {}
        twice: dict[str, list[str]] = {}
        for gid, name, ptype, dims, data, at, spelled in self.records:
            group = self.groups.get(gid)
            if group is None:
                orphans.setdefault(gid, []).append(name)
                continue
            if name in params[group]:
                twice.setdefault(group, []).append(name)
                continue
            params[group][name] = Parameter(group, name, ptype, dims, data, at, self.processor,
                                            spelled)
        for gid, names in orphans.items():
            self.warnings.append(f"{len(names)} parameter(s) of undefined group {gid} ignored "
                                 f"({', '.join(names[:4])}{' ...' if len(names) > 4 else ''})")
        for group, names in twice.items():
            self.warnings.append(f"{len(names)} parameter(s) of group {group} defined twice "
                                 f"({', '.join(names[:4])}{' ...' if len(names) > 4 else ''}): "
                                 "the first definitions stand")
        return params


def _float(raw: bytes, processor: int) -> float:
    return float(decode_floats(raw, processor)[0])


def inspect_c3d(path: str | os.PathLike) -> C3DStructure:
    """Header and parameters of ``path`` and the data layout they settle; nothing else read."""
    p = str(path)
    fh, size = open_regular(p)
    with fh:
        try:
            return _inspect(p, fh, size)
        except OSError as exc:
            raise _Fail(f"{p}: cannot be read ({exc.strerror or exc})") from None


def _inspect(p: str, fh, size: int) -> C3DStructure:
    warnings: list[str] = []
    head = fh.read(BLOCK)
    if len(head) < BLOCK:
        raise _Fail(f"{p}: not a C3D file (only {len(head)} bytes; a header is {BLOCK})")
    if head[1] != 0x50:
        raise _Fail(f"{p}: not a C3D file (header byte 2 is not the C3D signature 0x50)")
    pblock = head[0]
    base = (pblock - 1) * BLOCK
    if pblock < 2 or base + 4 > size:
        raise _Fail(f"{p}: parameter section pointer {pblock} is outside the file")
    fh.seek(base)
    phead = fh.read(4)
    nblocks, processor = phead[2], phead[3]
    if processor in (1, 2, 3):
        warnings.append(f"processor type {processor} should be {processor + 83}: "
                        f"read as {PROCESSORS[processor + 83]}")
        processor += 83
    if processor not in PROCESSORS:
        raise _Fail(f"{p}: unknown processor type {processor} in the parameter section "
                    "(84 Intel, 85 DEC, 86 SGI/MIPS)")
    order = ">" if processor == MIPS else "<"
    words = struct.unpack_from(order + "5H", head, 2)
    point_count, analog_values, first, last = words[0], words[1], words[2], words[3]
    scale = _float(head[12:16], processor)
    data_block, analog_samples = struct.unpack_from(order + "2H", head, 16)
    rate = _float(head[20:24], processor)

    data_start = (data_block - 1) * BLOCK
    if data_block <= pblock:
        raise _Fail(f"{p}: data section block {data_block} overlaps the header or parameters")
    if data_start > size:
        raise _Fail(f"{p}: is truncated: its data section starts at byte {data_start}, "
                    f"the file has {size} bytes")
    fh.seek(base)
    walk = _Walk(p, fh.read(data_start - base), base, processor, data_start)
    walk.run()
    params = walk.parameters()
    warnings += walk.warnings
    declared_end = base + nblocks * BLOCK
    records_end = base + walk.end
    if records_end > declared_end:
        warnings.append(f"the parameter records run past the {nblocks} blocks the section "
                        f"declares (to byte {records_end}); the data starts later: read")
    elif declared_end > data_start:
        warnings.append(f"the parameter section declares {nblocks} blocks, more than lie "
                        f"before the data (block {data_block}): the header's data start is "
                        "trusted")
    if not walk.records:
        warnings.append("has no parameters: points from the header alone")
    elif "POINT" not in params:
        warnings.append("has no POINT group: points from the header alone")

    scale = _scale(p, scale, params.get("POINT", {}).get("SCALE"), warnings)
    rate = _rate(p, rate, params.get("POINT", {}).get("RATE"))
    first, count = _frames(p, params, first, last, warnings)
    value_bytes = 4 if scale < 0 else 2
    points, analog_values, analog_samples = _settle(
        params, (point_count, analog_values, analog_samples or 1), count, rate,
        (size - data_start, value_bytes), warnings)
    frame_bytes = (4 * points + analog_values) * value_bytes
    if count * frame_bytes > size - data_start:
        raise _Fail(f"{p}: is truncated: {count} frames of {frame_bytes} bytes from byte "
                    f"{data_start} need {data_start + count * frame_bytes} bytes, the file has "
                    f"{size}: it holds {(size - data_start) // frame_bytes} whole frames")

    layout = tuple((off, walk.groups.get(gid, "")) for off, gid in walk.layout)
    return C3DStructure(
        path=p, size=size, processor=processor, is_float=scale < 0, scale=scale,
        point_count=points, analog_values=analog_values, analog_samples=analog_samples,
        first_frame=first, frame_count=count, rate=rate, data_start=data_start,
        frame_bytes=frame_bytes, parameters=params, layout=layout,
        section_end=min(declared_end, data_start), warnings=tuple(warnings))


def _scale(p: str, scale: float, param: Parameter | None, warnings: list[str]) -> float:
    """The header's scale; POINT:SCALE only where the header's is unusable
    (docs/c3d-reading.md, BTK: c3d.org's MACsample.c3d reads in plausible millimetres only
    that way)."""
    given = float(param.numbers()[0]) if param is not None and param.type == 4 \
        and param.data else None
    if not (np.isfinite(scale) and scale != 0 and abs(scale) < 1e30):
        if given is None or not (np.isfinite(given) and given != 0):
            raise _Fail(f"{p}: header scale factor {scale!r} is unusable and POINT:SCALE "
                        "gives none")
        warnings.append(f"header scale {scale!r} is unusable: POINT:SCALE {given:g} used")
        return given
    if given is not None and abs(given - scale) > _FLOAT_EPS:
        warnings.append(f"header scale {scale:g} and POINT:SCALE {given:g} disagree: "
                        "the header's is used")
    return scale


def _rate(p: str, rate: float, param: Parameter | None) -> float:
    """The header's frame rate; POINT:RATE only where the header's is 0."""
    if not (np.isfinite(rate) and rate > 0):
        given = float(param.numbers()[0]) if param is not None and param.type != -1 \
            and param.data else 0.0
        if not (np.isfinite(given) and given > 0):
            raise _Fail(f"{p}: has no frame rate (header {rate!r}, no usable POINT:RATE)")
        rate = given
    if rate > 1e7:
        raise _Fail(f"{p}: frame rate {rate:g} Hz is not plausible")
    return rate


def _settle(params: dict, header: tuple[int, int, int], count: int, rate: float,
            room: tuple[int, int], warnings: list[str]) -> tuple[int, int, int]:
    """(points, analog values per frame, samples per channel): header against parameters.

    Where POINT:USED or ANALOG:USED disagree with the header, the reading whose
    frames fill the data section to its last block (``room``: its bytes, and the bytes
    of one value) is taken,
    with a warning; where none does, the header's (BTK's choice), with a warning.
    """
    points, values, samples = header
    used = params.get("POINT", {}).get("USED")
    pused = used.count() if used is not None else None
    aused = params.get("ANALOG", {}).get("USED")
    channels = aused.count() if aused is not None else None
    spfs = [samples]
    arate = params.get("ANALOG", {}).get("RATE")
    if channels is not None and channels * samples != values and arate is not None \
            and arate.type != -1 and arate.data:
        ratio = float(arate.numbers()[0]) / rate  # samples per frame by the analog rate
        if np.isfinite(ratio) and 1 <= ratio < 65536 and abs(ratio - round(ratio)) < 1e-3:
            spfs.append(int(round(ratio)))
    readings = [header]
    for pts in dict.fromkeys([points, points if pused is None else pused]):
        readings.append((pts, values, samples))
        if channels is not None:
            readings += [(pts, channels * s, s) for s in spfs]
    readings = list(dict.fromkeys(r for r in readings if r[:2] != header[:2]))
    chosen = header
    if readings:
        size, value = room
        fits = [r for r in [header, *readings]
                if 0 <= size - count * (4 * r[0] + r[1]) * value < BLOCK or count == 0]
        what = (f"header says {points} points and {values} analog values per frame, "
                f"the parameters {points if pused is None else pused} points and "
                f"{'no' if channels is None else channels} analog channels")
        if fits and fits[0] == header:
            warnings.append(f"{what}: the file's size matches the header's, kept")
        elif fits:
            chosen = fits[0]
            warnings.append(f"{what}: the file's size matches {chosen[0]} points and "
                            f"{chosen[1]} analog values per frame, used")
        else:
            warnings.append(f"{what}: the file's size matches neither, the header's is used")
    points, values, samples = chosen
    if values % samples:
        warnings.append(f"{values} analog values per frame are not whole samples of "
                        f"{samples} per channel: analog channels not read")
        samples = 0
    return points, values, samples


def _words32(param: Parameter | None) -> int | None:
    """TRIAL:ACTUAL_*_FIELD: two unsigned 16-bit words, low word first."""
    if param is None or param.type != 2 or len(param.data) != 4:
        return None
    lo, hi = (int(v) & 0xFFFF for v in param.numbers())
    return lo + (hi << 16)


def _frames(p: str, params: dict, first: int, last: int, warnings: list[str]) -> tuple[int, int]:
    """First frame and frame count, by the order of precedence in docs/c3d-reading.md."""
    trial, point = params.get("TRIAL", {}), params.get("POINT", {})
    start, end = _words32(trial.get("ACTUAL_START_FIELD")), _words32(trial.get("ACTUAL_END_FIELD"))
    # the first and the last frame follow mirrored rules: parallel by nature, kept side by side
    if start is not None and start != first:
        if first != _LONG:
            warnings.append(f"header's first frame {first} and TRIAL:ACTUAL_START_FIELD {start} "
                            "disagree: the parameter's is used")
        first = start
    header_count = last - first + 1
    if end is not None and end != last:
        if last != _LONG:
            warnings.append(f"header's last frame {last} and TRIAL:ACTUAL_END_FIELD {end} "
                            "disagree: the parameter's is used")
        last = end
    count = last - first + 1
    if end is None and (header_count >= _LONG or last == _LONG):
        long_frames = point.get("LONG_FRAMES")
        n = long_frames.count() if long_frames is not None else None
        if n is not None and n >= count:
            count = n
    frames_p = point.get("FRAMES")
    n = frames_p.count() if frames_p is not None else None
    if n is not None and n != count and count < _LONG:
        warnings.append(f"POINT:FRAMES says {n} frames, the header {count}: the header's is used")
    if count < 0:
        raise _Fail(f"{p}: frame range {first}..{last} is empty")
    if first == 0:
        warnings.append("first frame 0 read as 1 (C3D counts frames from 1)")
        first = 1
    return first, count
