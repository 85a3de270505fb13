"""The data section of a C3D file, decoded in bounded chunks of frames.

The file is read a few megabytes at a time straight into the output arrays,
so the memory a read needs is its result plus one chunk, whatever the file's
size (a memory map would add every touched page of the file to the process).
Each chunk is decoded by a handful of vectorised numpy operations.
"""

from __future__ import annotations

import numpy as np

from ..errors import ArmsAnimationError
from .format import DEC, MIPS, C3DStructure, decode_floats, open_regular

CHUNK_BYTES = 1 << 22  # 4 MiB: long sequential reads, small next to any result


def validity(word: np.ndarray, is_float: bool) -> np.ndarray:
    """The fourth value of each sample as the signed 16-bit word docs/c3d-reading.md describes.

    Float files: the value converted to an integer, its low 16 bits read as a
    signed word (65535.0 is invalid, as BTK reads it); NaN or infinite: invalid.
    """
    if not is_float:
        return word.astype(np.int16)
    if word.size and -2.0**31 < word.min() and word.max() < 2.0**31:  # NaN fails both
        return word.astype(np.int32).astype(np.int16)  # the common case: one cast
    low = np.fmod(np.trunc(word), 65536.0)  # exact in floating point
    low[~np.isfinite(low)] = -1.0
    return low.astype(np.int32).astype(np.int16)  # integer casts wrap: the low 16 bits


def raw_frames(s: C3DStructure, start: int, stop: int) -> np.ndarray:
    """Frames ``start`` to ``stop`` (0-based) as stored: (frames, values per frame), float32
    for a float file, int16 for an integer one (DEC floats decoded)."""
    n = stop - start
    fh, _ = open_regular(s.path)
    with fh:
        fh.seek(s.data_start + start * s.frame_bytes)
        buf = fh.read(n * s.frame_bytes)
    return _decode(s, buf, start, n)


def _decode(s: C3DStructure, buf: bytes, start: int, n: int) -> np.ndarray:
    if len(buf) != n * s.frame_bytes:
        raise ArmsAnimationError(f"{s.path}: the file ended inside frame "
                                 f"{start + len(buf) // s.frame_bytes + 1} while "
                                 "being read (was it changed meanwhile?)")
    if s.is_float and s.processor == DEC:
        values = decode_floats(np.frombuffer(buf, dtype=np.uint8), DEC)
    else:
        order = ">" if s.processor == MIPS else "<"
        values = np.frombuffer(buf, dtype=np.dtype(order + ("f4" if s.is_float else "i2")))
    return values.reshape(n, 4 * s.point_count + s.analog_values)


def _chunks(s: C3DStructure):
    """(first frame index, (frames, values per frame) array) over the data section."""
    step = max(1, CHUNK_BYTES // max(s.frame_bytes, 1))
    fh, _ = open_regular(s.path)
    with fh:
        fh.seek(s.data_start)
        for start in range(0, s.frame_count, step):
            n = min(step, s.frame_count - start)
            yield start, _decode(s, fh.read(n * s.frame_bytes), start, n)


def _analog_scaling(s: C3DStructure, channels: int, warnings: list[str]):
    """(offset, scale, unsigned) per channel: ANALOG:OFFSET, SCALE x GEN_SCALE, FORMAT."""

    def numbers(base: str, default: float) -> np.ndarray:
        parts, p, i = [], s.get("ANALOG", base), 2
        while p is not None and p.type != -1:
            parts.append(p.numbers())
            p, i = s.get("ANALOG", f"{base}{i}"), i + 1
        got = np.concatenate(parts)[:channels].astype(np.float64) if parts else np.zeros(0)
        return np.concatenate([got, np.full(channels - len(got), default)])

    fmt = s.get("ANALOG", "FORMAT")
    unsigned = fmt is not None and fmt.type == -1 and \
        (fmt.strings() or [""])[0].strip().upper() == "UNSIGNED"
    offset = numbers("OFFSET", 0.0)
    if unsigned:
        offset = (offset.astype(np.int64) & 0xFFFF).astype(np.float64)
    gen = s.get("ANALOG", "GEN_SCALE")
    gen_scale = float(gen.numbers()[0]) if gen is not None and gen.type != -1 and gen.data \
        else 1.0
    if gen_scale == 0 or not np.isfinite(gen_scale):
        warnings.append(f"ANALOG:GEN_SCALE is {gen_scale:g}: 1 used")
        gen_scale = 1.0
    return offset, numbers("SCALE", 1.0) * gen_scale, unsigned


def read_data(s: C3DStructure, factors: np.ndarray, zero_is_gap: bool, warnings: list[str]):
    """Points (frames, points, 3) times ``factors`` (one per point: the file's units to
    the result's), NaN where invalid; residuals (frames, points) in the file's units,
    NaN where invalid; analog (samples, channels), scaled."""
    spf = max(s.analog_samples, 1)
    xyz = np.empty((s.frame_count, s.point_count, 3))
    residuals = np.empty((s.frame_count, s.point_count))
    analog = np.empty((s.frame_count * spf, s.analog_channels))
    scaling = _analog_scaling(s, s.analog_channels, warnings)
    factors = (np.asarray(factors, dtype=np.float64) *
               (1.0 if s.is_float else abs(s.scale)))[None, :, None]
    with np.errstate(invalid="ignore", over="ignore"):  # inf or NaN in a file is data
        for start, raw in _chunks(s):
            stop = start + raw.shape[0]
            _points(s, raw, factors, zero_is_gap, xyz[start:stop], residuals[start:stop])
            if s.analog_channels:
                _analog(s, raw, scaling, analog[start * spf : stop * spf])
    return xyz, residuals, analog


def _points(s: C3DStructure, raw: np.ndarray, factors: np.ndarray, zero_is_gap: bool,
            out: np.ndarray, res: np.ndarray) -> None:
    block = raw[:, : 4 * s.point_count].reshape(raw.shape[0], s.point_count, 4)
    np.multiply(block[:, :, :3], factors, out=out)
    word = validity(block[:, :, 3], s.is_float)
    invalid = word < 0
    if zero_is_gap:
        invalid |= (block[:, :, :3] == 0).all(axis=2)
    np.multiply(word & 0xFF, abs(s.scale), out=res)
    res[invalid] = np.nan
    out[invalid] = np.nan


def _analog(s: C3DStructure, raw: np.ndarray, scaling, out: np.ndarray) -> None:
    offset, scale, unsigned = scaling
    first = 4 * s.point_count
    values = raw[:, first : first + s.analog_channels * s.analog_samples]
    if unsigned and not s.is_float:
        values = values.view(values.dtype.str.replace("i", "u"))
    out[...] = values.reshape(-1, s.analog_channels)
    out -= offset
    out *= scale


def point_ranges(s: C3DStructure, factors: np.ndarray, chosen: np.ndarray,
                 warnings: list[str]):
    """Per chosen point: valid samples, and the (3,) minimum and maximum over them times
    ``factors``, NaN where none is valid; read chunk by chunk, never the whole data."""
    _analog_scaling(s, s.analog_channels, warnings)  # its warnings, as a read gives them
    chosen = np.asarray(chosen, dtype=int)
    every = np.array_equal(chosen, np.arange(s.point_count))
    count = np.zeros(len(chosen), dtype=np.int64)
    low = np.full((len(chosen), 3), np.inf)
    high = np.full((len(chosen), 3), -np.inf)
    factors = (np.asarray(factors, dtype=np.float64) *
               (1.0 if s.is_float else abs(s.scale)))[chosen, None]
    with np.errstate(invalid="ignore", over="ignore"):
        for _, raw in _chunks(s):
            block = raw[:, : 4 * s.point_count].reshape(raw.shape[0], s.point_count, 4)
            block = block if every else block[:, chosen]
            invalid = validity(block[:, :, 3], s.is_float) < 0
            xyz = block[:, :, :3]
            invalid |= ~np.isfinite(xyz.sum(axis=2))
            count += raw.shape[0] - invalid.sum(axis=0)
            mask = invalid[:, :, None]
            np.minimum(low, np.where(mask, np.inf, xyz).min(axis=0, initial=np.inf), out=low)
            np.maximum(high, np.where(mask, -np.inf, xyz).max(axis=0, initial=-np.inf),
                       out=high)
    none = count == 0
    low, high = low * factors, high * factors  # a scale is positive: the order holds
    low[none], high[none] = np.nan, np.nan
    return count, low, high
