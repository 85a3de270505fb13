"""Write point trajectories to C3D: the one module that knows ezc3d's and C3D's quirks.

Everything is checked before ezc3d is called, because ezc3d 1.7.2 aborts the
interpreter on some bad input and silently writes unreadable files on other.
The file is written next to the target under a temporary name, checked, and
only then moved onto the target, so a failure never leaves a partial file or
damages an existing one (SPEC section 7).

Long motions: C3D's header frame fields are 16-bit. Above 65,535 frames the
header says 65535 and the true range goes in TRIAL:ACTUAL_START_FIELD /
ACTUAL_END_FIELD (two 16-bit words each) and POINT:LONG_FRAMES (float), which
the ``c3d`` package reads. ezc3d 1.7.2 ignores those and instead reads frames
up to the end of the file -- but only when no ROTATION group is present. So for
long files the ROTATION (and EZC3D) groups ezc3d appends are cut from the
parameter section and the block padding after the last frame is trimmed: then
both ezc3d and ``c3d`` read every frame.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Sequence

import numpy as np

from ..errors import ArmsAnimationError
from ..paths import check_output_path
from ..skeleton import DESCRIPTIONS, LABELS
from .format import inspect_c3d

MAX_LABEL = 16  # SPEC section 7; C3D readers commonly allow 16 (older ones 4)
MAX_DESCRIPTION = 32  # the customary C3D limit for POINT:DESCRIPTIONS entries
HEADER_FRAME_LIMIT = 65535
MAX_FRAMES = 2**31 - 1  # ACTUAL_END_FIELD holds 32 bits; far beyond any motion
_INT = 2  # ezc3d's parameter type codes
_FLOAT = 4


def _ascii_ok(text: str) -> bool:
    return all(0x20 <= ord(ch) < 0x7F for ch in text)


def _check_strings(kind: str, values: Sequence[str], limit: int, count: int) -> list[str]:
    values = list(values)
    if len(values) != count:
        raise ArmsAnimationError(f"{count} points but {len(values)} {kind}")
    for v in values:
        if not isinstance(v, str):
            raise ArmsAnimationError(f"{kind[:-1]} {v!r} is not text")
        if not _ascii_ok(v):
            raise ArmsAnimationError(f"{kind[:-1]} {v!r} is not printable ASCII")
        if len(v) > limit:
            raise ArmsAnimationError(
                f"{kind[:-1]} {v[:40]!r} is {len(v)} characters long (at most {limit})")
    return values


def _check(positions: np.ndarray, fps: float, labels: Sequence[str],
           descriptions: Sequence[str]) -> tuple[np.ndarray, list[str], list[str]]:
    try:
        fps = float(fps)
    except (TypeError, ValueError):
        raise ArmsAnimationError(f"fps {fps!r} is not a number") from None
    if not math.isfinite(fps) or fps <= 0:
        raise ArmsAnimationError(f"fps {fps!r} must be a finite number above 0")
    try:
        pos = np.asarray(positions, dtype=np.float64)
    except (TypeError, ValueError):
        raise ArmsAnimationError("positions are not numbers") from None
    if pos.ndim != 3 or pos.shape[2] != 3:
        raise ArmsAnimationError(f"positions must be (frames, points, 3), got {pos.shape}")
    frames, points = pos.shape[0], pos.shape[1]
    if frames < 1:
        raise ArmsAnimationError("positions have no frames")
    if points < 1:
        raise ArmsAnimationError("positions have no points")
    if frames > MAX_FRAMES:
        raise ArmsAnimationError(f"{frames} frames is more than C3D can hold ({MAX_FRAMES})")
    if np.isinf(pos).any():
        f, p, _ = np.argwhere(np.isinf(pos))[0]
        raise ArmsAnimationError(f"position of point {p + 1} at frame {f + 1} is infinite")
    if np.nanmax(np.abs(pos), initial=0.0) * 1000.0 > np.finfo(np.float32).max:
        raise ArmsAnimationError("positions are too large to store as 32-bit millimetres")
    labels = _check_strings("labels", labels, MAX_LABEL, points)
    for lab in labels:
        if not lab.strip():
            raise ArmsAnimationError("a point label is empty")
    seen: set[str] = set()
    for lab in labels:
        key = lab.strip().upper()
        if key in seen:
            raise ArmsAnimationError(f"point label {lab!r} is used twice")
        seen.add(key)
    descriptions = _check_strings("descriptions", descriptions, MAX_DESCRIPTION, points)
    return pos, labels, descriptions


def _build(pos: np.ndarray, fps: float, labels: list[str], descriptions: list[str]):
    """One ezc3d object holding the whole motion: no per-frame Python work."""
    import ezc3d

    frames, points = pos.shape[0], pos.shape[1]
    c = ezc3d.c3d()
    invalid = np.isnan(pos).any(axis=2)  # (frames, points)
    data = np.ones((4, points, frames))
    data[:3] = np.where(invalid[..., None], 0.0, pos * 1000.0).transpose(2, 1, 0)
    c["data"]["points"] = data
    c["data"]["meta_points"]["residuals"] = np.where(invalid, -1.0, 0.0).T[None]
    # Zero analog channels sampled once per frame: ezc3d then writes ANALOG:RATE
    # = POINT:RATE instead of 0, which some readers divide by.
    c["data"]["analogs"] = np.zeros((1, 0, frames))
    c["header"]["points"]["first_frame"] = 0  # ezc3d counts from 0; the file says 1

    par = c["parameters"]
    point = par["POINT"]
    point["RATE"]["value"] = np.array([fps])
    point["LABELS"]["value"] = labels
    point["DESCRIPTIONS"]["value"] = descriptions
    point["UNITS"]["value"] = ["mm"]

    def put(group: str, name: str, kind: int, value) -> None:
        if group not in par:
            par[group] = {"__METADATA__": {"DESCRIPTION": "", "IS_LOCKED": False}}
        par[group][name] = {"type": kind, "description": "", "is_locked": False, "value": value}

    put("POINT", "X_SCREEN", -1, ["+X"])
    put("POINT", "Y_SCREEN", -1, ["+Z"])
    put("ANALOG", "BITS", _INT, np.array([16]))
    put("ANALOG", "FORMAT", -1, ["SIGNED"])
    put("TRIAL", "ACTUAL_START_FIELD", _INT, np.array([1, 0]))
    put("TRIAL", "ACTUAL_END_FIELD", _INT, np.array([frames & 0xFFFF, frames >> 16]))
    if frames > HEADER_FRAME_LIMIT:
        put("POINT", "LONG_FRAMES", _FLOAT, np.array([float(frames)]))
    return c


def _make_long(tmp: str, frames: int) -> None:
    """Let ezc3d read past frame 65535: drop its ROTATION/EZC3D groups, trim padding."""
    s = inspect_c3d(tmp)
    drop = ("ROTATION", "EZC3D")
    cut = next((i for i, (_, grp) in enumerate(s.layout) if grp in drop), None)
    with open(tmp, "r+b") as fh:
        if cut is not None:
            if cut == 0 or any(grp not in drop for _, grp in s.layout[cut:]):
                raise ArmsAnimationError(f"{tmp}: unexpected parameter layout from ezc3d")
            last, start = s.layout[cut - 1][0], s.layout[cut][0]
            fh.seek(start)
            fh.write(bytes(s.section_end - start))  # a zero name length ends the section
            fh.seek(last)
            nchars = abs(int.from_bytes(fh.read(1), "little", signed=True))
            fh.seek(last + 2 + nchars)
            fh.write(b"\x00\x00")  # ... and so does a zero next-record offset
        fh.truncate(s.data_start + frames * s.frame_bytes)


def write_c3d(path: str | os.PathLike, positions: np.ndarray, fps: float,
              labels: Sequence[str] = LABELS,
              descriptions: Sequence[str] = DESCRIPTIONS) -> None:
    """Write ``positions`` (frames, points, 3) in metres, NaN = invalid, as a C3D in mm.

    An invalid sample (any NaN coordinate) is stored as 0, 0, 0 with residual -1,
    the C3D convention every reader honours; valid samples get residual 0.

    Atomic: the target is replaced only by a file that has been read back and
    holds every frame; on any failure the target (if any) is left untouched.
    """
    target = os.path.abspath(check_output_path(path))
    pos, labels, descriptions = _check(positions, fps, labels, descriptions)
    fps = float(fps)
    frames, points = pos.shape[0], pos.shape[1]
    c = _build(pos, fps, labels, descriptions)
    folder = os.path.dirname(target)
    try:
        fd, tmp = tempfile.mkstemp(prefix=".arms_", suffix=".tmp.c3d", dir=folder)
        os.close(fd)
    except OSError as exc:
        raise ArmsAnimationError(f"{target}: cannot create a file in {folder} "
                                 f"({exc.strerror or exc})") from None
    try:
        try:
            c.write(tmp)
        except Exception as exc:  # ezc3d raises assorted C++-derived errors
            raise ArmsAnimationError(f"{target}: ezc3d could not write the file ({exc})") \
                from None
        if frames > HEADER_FRAME_LIMIT:
            _make_long(tmp, frames)
        _verify(tmp, target, frames, points, fps)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; a C3D is an ordinary file
        os.replace(tmp, target)
    except OSError as exc:
        raise ArmsAnimationError(f"{target}: could not write ({exc.strerror or exc})") \
            from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _verify(tmp: str, target: str, frames: int, points: int, fps: float) -> None:
    """Cheap read-back of our own header and parameters: every frame must be there."""
    try:
        s = inspect_c3d(tmp)
    except ArmsAnimationError as exc:
        raise ArmsAnimationError(f"{target}: written file failed its check ({exc})") from None
    size_ok = s.size >= s.data_start + frames * s.frame_bytes
    if s.frame_count != frames or s.point_count != points or not size_ok \
            or not math.isclose(s.rate, fps, rel_tol=1e-6) or s.first_frame != 1:
        raise ArmsAnimationError(
            f"{target}: written file does not read back whole ({s.frame_count} of {frames} "
            f"frames, {s.point_count} of {points} points); nothing was written")
    if frames > HEADER_FRAME_LIMIT and s.size != s.data_start + frames * s.frame_bytes:
        raise ArmsAnimationError(f"{target}: long file has trailing bytes; nothing was written")
