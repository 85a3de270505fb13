"""Read any C3D file without letting a damaged one hurt the user's process.

ezc3d 1.7.2 can allocate gigabytes or never return on a corrupted file, so a
file is first checked here in pure Python (header, every parameter record, the
size the data section needs) and only then read by ezc3d in a child process
with a wall-clock timeout and, on POSIX, an address-space limit
(:mod:`.c3d_probe`). Every refusal is an :class:`ArmsAnimationError` naming the
file and what is wrong.
"""

from __future__ import annotations

import json
import os
import struct
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import ArmsAnimationError

BLOCK = 512
_PROCESSORS = {84: "Intel", 85: "DEC", 86: "MIPS"}
_TYPE_SIZES = {-1: 1, 1: 1, 2: 2, 4: 4}
PROBE_TIMEOUT_S = 10.0  # plus PROBE_BYTES_PER_S of reading time for big (valid) files
PROBE_BYTES_PER_S = 10 * 1024**2
PROBE_MEMORY_BYTES = 2 * 1024**3
MAX_PARAMETER_BLOCKS = 255  # the count is one byte


@dataclass(frozen=True)
class Parameter:
    """One parameter record: raw bytes plus what is needed to decode them."""

    group: str
    name: str
    type: int
    dims: tuple[int, ...]
    data: bytes
    offset: int  # byte offset of the record in the file
    processor: int

    def ints(self) -> list[int]:
        """Integer values (type 1 as unsigned bytes, type 2 as signed 16-bit)."""
        if self.type == 1:
            return list(self.data)
        if self.type == 2:
            fmt = ">" if self.processor == 86 else "<"
            return list(struct.unpack(f"{fmt}{len(self.data) // 2}h", self.data))
        if self.type == 4:
            return [int(v) for v in self.floats()]
        raise ValueError("not numeric")

    def uints(self) -> list[int]:
        """16-bit values read as unsigned (frame counts above 32767)."""
        return [v & 0xFFFF for v in self.ints()] if self.type == 2 else self.ints()

    def floats(self) -> list[float]:
        if self.type == 4:
            return [decode_float(self.data[i : i + 4], self.processor)
                    for i in range(0, len(self.data), 4)]
        return [float(v) for v in self.ints()]

    def strings(self) -> list[str]:
        """Character data split by the first dimension, trailing blanks removed."""
        text = self.data.decode("latin-1")
        if not self.dims:
            return [text.rstrip(" \x00")]
        width = self.dims[0]
        if width == 0:
            return []
        return [text[i : i + width].rstrip(" \x00") for i in range(0, len(text), width)]


@dataclass(frozen=True)
class C3DStructure:
    """What the pure-Python check learned about a file."""

    path: str
    size: int
    processor: int
    point_count: int
    analog_values_per_frame: int  # header word 3: channels x samples per frame
    first_frame: int
    frame_count: int
    rate: float
    is_float: bool
    data_start: int  # byte offset of the data section
    frame_bytes: int
    parameters: dict[str, dict[str, Parameter]] = field(repr=False)
    records: tuple[Parameter, ...] = field(repr=False)
    layout: tuple[tuple[int, str], ...] = field(repr=False)  # (offset, group) of each record
    section_end: int = 0  # byte offset where the parameter section ends

    def get(self, group: str, name: str) -> Parameter | None:
        return self.parameters.get(group, {}).get(name)


def decode_float(raw: bytes, processor: int) -> float:
    """One 4-byte float in the file's processor convention (DEC is VAX F-float)."""
    if processor == 86:
        return struct.unpack(">f", raw)[0]
    if processor == 85:
        # VAX F: the 16-bit words are swapped and the exponent is biased by 2 more.
        ieee = struct.unpack("<f", raw[2:4] + raw[0:2])[0]
        return ieee / 4.0
    return struct.unpack("<f", raw)[0]


def _fail(path: str, what: str) -> ArmsAnimationError:
    return ArmsAnimationError(f"{path}: {what}")


def _u16(buf: bytes, pos: int, processor: int) -> int:
    return struct.unpack(">H" if processor == 86 else "<H", buf[pos : pos + 2])[0]


def _printable(name: bytes) -> bool:
    return bool(name) and all(0x20 <= c < 0x7F for c in name)


def _walk_parameters(path: str, buf: bytes, start: int, end: int, processor: int, base: int):
    """Every group and parameter record, with bounds checked against ``end``.

    Positions are indices into ``buf``; ``base`` turns them into file offsets for messages.
    """
    groups: dict[int, str] = {}
    order: list[tuple[int, int]] = []  # (file offset, group id) of every record
    raw: list[tuple[int, str, int, tuple[int, ...], bytes, int]] = []
    pos = start
    while pos + 2 <= end:
        at = base + pos
        nchars = struct.unpack("b", buf[pos : pos + 1])[0]
        if nchars == 0:
            break
        gid = struct.unpack("b", buf[pos + 1 : pos + 2])[0]
        name_end = pos + 2 + abs(nchars)
        if gid == 0 or name_end + 2 > end:
            raise _fail(path, f"parameter section is corrupt at byte {at} (bad record header)")
        name = buf[pos + 2 : name_end]
        if not _printable(name):
            raise _fail(path, f"parameter section is corrupt at byte {at} "
                        f"(record name {name!r} is not text)")
        name_s = name.decode("ascii").upper()
        order.append((at, abs(gid)))
        offset = _u16(buf, name_end, processor)
        nxt = name_end + offset if offset else 0
        body = name_end + 2
        if gid < 0:
            if body + 1 > end:
                raise _fail(path, f"group {name_s} at byte {at} runs past the section")
            rec_end = body + 1 + buf[body]
            groups.setdefault(-gid, name_s)
        else:
            if body + 2 > end:
                raise _fail(path, f"parameter {name_s} at byte {at} runs past the section")
            ptype = struct.unpack("b", buf[body : body + 1])[0]
            if ptype not in _TYPE_SIZES:
                raise _fail(path, f"parameter {name_s} at byte {at} has unknown type {ptype}")
            ndims = buf[body + 1]
            if ndims > 7 or body + 2 + ndims > end:
                raise _fail(path, f"parameter {name_s} at byte {at} has {ndims} dimensions")
            dims = tuple(buf[body + 2 : body + 2 + ndims])
            count = 1
            for d in dims:
                count *= d
            data_start = body + 2 + ndims
            data_end = data_start + count * _TYPE_SIZES[ptype]
            if data_end + 1 > end:
                raise _fail(path, f"parameter {name_s} at byte {at} claims {count} values "
                            "running past the parameter section")
            rec_end = data_end + 1 + buf[data_end]
            raw.append((gid, name_s, ptype, dims, bytes(buf[data_start:data_end]), at))
        if rec_end > end:
            raise _fail(path, f"record {name_s} at byte {at} runs past the section")
        if nxt == 0 or nxt >= end:
            break
        if nxt != rec_end:
            raise _fail(path, f"parameter section is corrupt: record {name_s} at byte {at} "
                        f"ends at byte {base + rec_end} but says the next one is at "
                        f"byte {base + nxt}")
        pos = nxt
    params: dict[str, dict[str, Parameter]] = {g: {} for g in groups.values()}
    records = []
    for gid, name_s, ptype, dims, data, pos in raw:
        if gid not in groups:
            raise _fail(path, f"parameter {name_s} at byte {pos} belongs to undefined group {gid}")
        p = Parameter(groups[gid], name_s, ptype, dims, data, pos, processor)
        params[groups[gid]].setdefault(name_s, p)
        records.append(p)
    layout = tuple((off, groups.get(gid, "")) for off, gid in order)
    return params, tuple(records), layout


def inspect_c3d(path: str | os.PathLike) -> C3DStructure:
    """Check a file's structure in pure Python; raise ArmsAnimationError if unsafe."""
    p = str(path)
    if not os.path.exists(p):
        raise _fail(p, "no such file")
    if os.path.isdir(p):
        raise _fail(p, "is a directory, not a C3D file")
    try:
        size = os.path.getsize(p)
        with open(p, "rb") as fh:
            head = fh.read(BLOCK)
            if len(head) < BLOCK:
                raise _fail(p, f"not a C3D file (only {len(head)} bytes; a header is {BLOCK})")
            if head[1] != 0x50:
                raise _fail(p, "not a C3D file (header byte 2 is not the C3D signature 0x50)")
            pblock = head[0]
            if pblock < 2 or (pblock - 1) * BLOCK + 4 > size:
                raise _fail(p, f"parameter section pointer {pblock} is outside the file")
            fh.seek((pblock - 1) * BLOCK)
            phead = fh.read(4)
            nblocks = phead[2]
            processor = phead[3]
            span = (nblocks or MAX_PARAMETER_BLOCKS) * BLOCK
            fh.seek((pblock - 1) * BLOCK)
            pbuf = fh.read(span)
    except OSError as exc:
        raise _fail(p, f"cannot be read ({exc.strerror or exc})") from None
    if processor not in _PROCESSORS:
        raise _fail(p, f"unknown processor type {processor} in the parameter section")
    point_count = _u16(head, 2, processor)
    analog_values = _u16(head, 4, processor)
    first = _u16(head, 6, processor)
    last = _u16(head, 8, processor)
    scale = decode_float(head[12:16], processor)
    data_block = _u16(head, 16, processor)
    hrate = decode_float(head[20:24], processor)

    base = (pblock - 1) * BLOCK
    params, records, layout = _walk_parameters(p, pbuf, 4, len(pbuf), processor, base)
    section_end = (pblock - 1) * BLOCK + len(pbuf)
    point = params.get("POINT")
    if point is None or "USED" not in point:
        raise _fail(p, "has no POINT:USED parameter")
    used = point["USED"].uints()
    if len(used) != 1:
        raise _fail(p, "POINT:USED is not a single number")
    if used[0] != point_count:
        raise _fail(p, f"header says {point_count} points but POINT:USED says {used[0]}")

    rate = hrate
    if "RATE" in point and point["RATE"].floats():
        rate = point["RATE"].floats()[0]
    if not (rate == rate and 0 < rate < 1e7):
        raise _fail(p, f"point rate {rate!r} is not a positive number")
    if not (scale == scale and scale != 0 and abs(scale) < 1e30):
        raise _fail(p, f"header scale factor {scale!r} is invalid")

    frames = last - first + 1 if last >= first else 0
    if "FRAMES" in point and point["FRAMES"].type in (2, 4):
        pframes = point["FRAMES"].uints()[0] if point["FRAMES"].type == 2 else int(
            point["FRAMES"].floats()[0])
        if pframes != frames and frames < 65535:
            raise _fail(p, f"header says {frames} frames but POINT:FRAMES says {pframes}")
        frames = max(frames, pframes)
    if frames >= 65535:
        frames = _long_frame_count(p, params, first, frames)

    if data_block < pblock + max(nblocks, 1):
        raise _fail(p, f"data section block {data_block} overlaps the header or parameters")
    data_start = (data_block - 1) * BLOCK
    value_bytes = 4 if scale < 0 else 2
    frame_bytes = (4 * point_count + analog_values) * value_bytes
    need = frames * frame_bytes
    if data_start + need > size:
        raise _fail(p, f"is truncated or its header is wrong: {frames} frames of "
                    f"{point_count} points and {analog_values} analog values need "
                    f"{data_start + need} bytes, the file has {size}")
    return C3DStructure(p, size, processor, point_count, analog_values, first, frames, rate,
                        scale < 0, data_start, frame_bytes, params, records, layout,
                        section_end)


def _long_frame_count(p: str, params: dict, first: int, frames: int) -> int:
    """Frames beyond 65535: TRIAL:ACTUAL_*_FIELD (two 16-bit words) or POINT:LONG_FRAMES."""
    trial = params.get("TRIAL", {})
    end_p, start_p = trial.get("ACTUAL_END_FIELD"), trial.get("ACTUAL_START_FIELD")
    if end_p is not None and end_p.type == 2 and len(end_p.data) == 4:
        lo, hi = end_p.uints()
        start = first
        if start_p is not None and start_p.type == 2 and len(start_p.data) == 4:
            slo, shi = start_p.uints()
            start = slo + 65536 * shi
        return max(frames, lo + 65536 * hi - start + 1)
    long_p = params.get("POINT", {}).get("LONG_FRAMES")
    if long_p is not None and long_p.type in (2, 4):
        return max(frames, int(long_p.floats()[0]))
    return frames


def point_scale(s: C3DStructure) -> float:
    """POINT:SCALE if present (integer files multiply by it), else the header's."""
    param = s.get("POINT", "SCALE")
    if param is not None and param.type == 4 and param.data:
        return param.floats()[0]
    return -1.0 if s.is_float else 1.0


_PROBE = Path(__file__).with_name("c3d_probe.py")


def probe_c3d(structure: C3DStructure, timeout: float | None = None) -> dict[str, Any]:
    """Read a checked file with ezc3d in a sandboxed child; return per-point ranges.

    The child is started by file path (not ``-m``) so it works whatever the
    package is called (``arms_animation`` or Blender's ``bl_ext...``); it gets
    this process's ``sys.path`` so it finds the same ezc3d and numpy.
    """
    p = structure.path
    if timeout is None:  # the size was checked, so a big allowance means a big real file
        timeout = PROBE_TIMEOUT_S + structure.size / PROBE_BYTES_PER_S
    layout = {
        "data_start": structure.data_start, "frames": structure.frame_count,
        "points": structure.point_count, "analog_values": structure.analog_values_per_frame,
        "is_float": structure.is_float, "processor": structure.processor,
        "scale": point_scale(structure),
    }
    with tempfile.TemporaryDirectory(prefix="arms_c3d_") as tmp:
        out = os.path.join(tmp, "summary.json")
        env = dict(os.environ)
        env.update(OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
        cmd = [sys.executable, "-I", str(_PROBE), os.path.abspath(p), out,
               json.dumps([x for x in sys.path if x]), str(PROBE_MEMORY_BYTES),
               json.dumps(layout)]
        try:
            proc = subprocess.run(cmd, env=env, timeout=timeout, capture_output=True,
                                  stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            raise _fail(p, f"could not be read as C3D (reader gave up after {timeout:g} s)") \
                from None
        except OSError as exc:
            raise _fail(p, f"could not be read as C3D (reader did not start: {exc})") from None
        if proc.returncode != 0 or not os.path.exists(out):
            lines = proc.stderr.decode("utf-8", "replace").strip().splitlines()
            why = lines[-1] if lines else f"reader exited with status {proc.returncode}"
            if proc.returncode < 0:
                why = f"reader was killed by signal {-proc.returncode}"
            raise _fail(p, f"could not be read as C3D ({why[:200]})")
        with open(out, encoding="utf-8") as fh:
            return json.load(fh)
