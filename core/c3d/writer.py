"""Write point trajectories, and joint angles beside them, to C3D (docs/model.md, the C3D layout).

Who owns what in :mod:`.c3d`: :mod:`.format` decodes the format (header,
parameter records, processor types); :mod:`.ezc3d_traps` has ezc3d write the
header and parameter section and owns ezc3d's traps and BTK's rule for the end
of the parameter section; this module checks the caller's input, writes the
data block with numpy and makes the write atomic.

Everything is checked before ezc3d is called, because ezc3d 1.7.2 aborts the
interpreter on some bad input and silently writes unreadable files on other.
The file is written next to the target under a temporary name, read back by
:func:`.format.inspect_c3d` (every frame there, no warning), and only then
moved onto the target, so a failure never leaves a partial file or
damages an existing one.

Frames: the header's frame fields are 16-bit. Beyond them the range goes in
TRIAL:ACTUAL_START_FIELD / ACTUAL_END_FIELD (two 16-bit words each, which BTK,
the ``c3d`` package and our reader use) and POINT:LONG_FRAMES (a 32-bit float,
exact up to 2**24 frames: the limit here); ezc3d reads such a file to its end
(see :mod:`.ezc3d_traps`).
"""

from __future__ import annotations

import math
import numbers
import os
import tempfile
from collections.abc import Mapping, Sequence

import numpy as np

from ..errors import ArmsAnimationError
from ..paths import check_output_path, file_mode
from ..skeleton import DESCRIPTIONS, LABELS
from ..vertical import AXES, MODEL_SCREEN
from .carried import MAX_TEXT, Carried
from .ezc3d_traps import HEADER_FRAME_LIMIT, padding, sections
from .format import BLOCK, inspect_c3d

MAX_LABEL = 16  # docs/model.md, the C3D layout; C3D readers commonly allow 16 (older ones 4)
MAX_ANGLE_LABEL = 32  # Plug-in Gait's own angle labels run to 19 ("LFootProgressAngles")
MAX_DESCRIPTION = 32  # the customary C3D limit for POINT:DESCRIPTIONS entries
MAX_FRAMES = 2**24  # POINT:LONG_FRAMES is a 32-bit float: exact up to here
MAX_POINTS = 32767  # POINT:USED is a signed 16-bit number
MAX_ANGLES = 255  # POINT:ANGLES holds one dimension of at most 255 names
_CHUNK = 1 << 16  # frames converted at a time: bounded memory, still vectorised
_CHUNK_BYTES = 1 << 24  # and at most this many bytes of them (a recording's analog is wide)
_FLOAT32_MAX = float(np.finfo(np.float32).max)


def write_c3d(path: str | os.PathLike, positions: np.ndarray, fps: float,
              labels: Sequence[str] = LABELS, descriptions: Sequence[str] = DESCRIPTIONS, *,
              first_frame: int = 1, screen: tuple[str, str] = MODEL_SCREEN,
              angles: Mapping[str, np.ndarray] | None = None,
              events: Sequence[tuple[str, str, float]] = (),
              angle_descriptions: Mapping[str, str] | None = None,
              processing: Mapping[str, float] | None = None,
              carried: Carried | None = None) -> None:
    """Write ``positions`` (frames, points, 3) in metres, NaN = invalid, as a C3D in mm.

    ``angles`` (label -> (frames, 3) degrees, NaN = invalid) follow the positions
    in the same float POINT block and are listed in POINT:ANGLES with
    POINT:ANGLE_UNITS ``deg``, as Plug-in Gait files have them. ``first_frame``
    is the number of the first frame; ``screen`` gives POINT:X_SCREEN and
    Y_SCREEN (Mokka takes its ground plane from Y_SCREEN). ``events`` are
    ``(context, label, seconds)`` triples ("Left", "Foot Strike", 1.48) for the
    EVENT group, seconds counted from the capture's start as a recording has them.
    ``angle_descriptions``: label -> the angle point's DESCRIPTION (where it
    came from); ``processing``: name -> number for the PROCESSING group, where
    Vicon keeps a subject's measurements (a calibration's static offsets).
    ``carried``: another file's points (after ours and the angles) and analog
    channels, with its ANALOG and FORCE_PLATFORM records, read from it a block
    of frames at a time; its frames must be these (:mod:`.carried`).

    An invalid sample (any NaN coordinate) is stored as 0, 0, 0 with residual -1,
    the C3D convention every reader honours; valid samples get residual 0.
    Atomic: the target is replaced only by a file that has been read back and
    holds every frame; on any failure the target (if any) is left untouched.
    """
    target = os.path.abspath(check_output_path(path))
    pos = _positions(positions)
    frames = pos.shape[0]
    fps = _fps(fps)
    first_frame = _first_frame(first_frame)
    screen = _screen(screen)
    labels = _strings("labels", labels, MAX_LABEL, pos.shape[1])
    descriptions = _strings("descriptions", descriptions, MAX_DESCRIPTION, pos.shape[1])
    angle_labels, angle_values = _angles(angles, frames)
    lent = _carried(carried, frames, fps, first_frame)
    _unique(labels + angle_labels + lent)
    events = _events(events)
    said = angle_descriptions or {}
    angle_texts = [str(said.get(lab, "")) for lab in angle_labels]
    for text in angle_texts:
        _string("angle description", text, MAX_DESCRIPTION)
    processing = _processing(processing)
    folder = os.path.dirname(target)
    try:
        fd, tmp = tempfile.mkstemp(prefix=".arms_", suffix=".tmp.c3d", dir=folder)
        os.close(fd)
    except OSError as exc:
        raise ArmsAnimationError(f"{target}: cannot create a file in {folder} "
                                 f"({exc.strerror or exc})") from None
    try:
        head = _sections(tmp, target, labels=labels + angle_labels + lent,
                         descriptions=descriptions + angle_texts
                         + list(carried.descriptions if carried is not None else ()), fps=fps,
                         frames=frames, first_frame=first_frame, screen=screen,
                         angles=angle_labels, events=events, processing=processing,
                         carried=carried)
        with open(tmp, "wb") as fh:
            fh.write(head)
            _write_frames(fh, pos, angle_values, carried)
            fh.write(padding(fh.tell(), frames, first_frame))
        _verify(tmp, target, frames, len(labels) + len(angle_labels) + len(lent), fps,
                first_frame, carried.analog_values if carried is not None else 0)
        os.chmod(tmp, file_mode())  # mkstemp makes 0600; a C3D is an ordinary file
        os.replace(tmp, target)
    except OSError as exc:
        raise ArmsAnimationError(f"{target}: could not write ({exc.strerror or exc})") \
            from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _sections(tmp: str, target: str, **kwargs) -> bytes:
    try:
        return sections(tmp, **kwargs)
    except ArmsAnimationError as exc:
        raise ArmsAnimationError(f"{target}: {exc}; nothing was written") from None


def _write_frames(fh, pos: np.ndarray, angles: list[np.ndarray],
                  carried: Carried | None = None) -> None:
    """The data block: per frame and point x, y, z and residual as little-endian floats,
    then the carried points and analog values; a bounded number of bytes at a time."""
    frames, points = pos.shape[0], pos.shape[1]
    ours = points + len(angles)
    lent = len(carried.labels) if carried is not None else 0
    analog = carried.analog_values if carried is not None else 0
    width = 4 * (ours + lent) + analog
    step = max(1, min(_CHUNK, _CHUNK_BYTES // (4 * width)))
    for start in range(0, frames, step):
        stop = min(start + step, frames)
        block = np.empty((stop - start, width), dtype="<f4")
        mine = block[:, : 4 * ours].reshape(stop - start, ours, 4)
        _fill(mine[:, :points], pos[start:stop], 1000.0)  # metres -> mm
        for k, values in enumerate(angles):
            _fill(mine[:, points + k], values[start:stop], 1.0)
        if carried is not None:
            theirs, samples = carried.frames(start, stop)
            block[:, 4 * ours : 4 * (ours + lent)] = theirs.reshape(stop - start, 4 * lent)
            block[:, 4 * (ours + lent):] = samples
        fh.write(block.data)


def _fill(out: np.ndarray, values: np.ndarray, scale: float) -> None:
    invalid = np.isnan(values).any(axis=-1)
    np.multiply(values, scale, out=out[..., :3], casting="same_kind")
    out[..., :3][invalid] = 0.0
    out[..., 3] = np.where(invalid, -1.0, 0.0)


def _verify(tmp: str, target: str, frames: int, points: int, fps: float,
            first_frame: int, analog: int = 0) -> None:
    """Our reader's reading of the header and parameters: every frame there, no warning."""
    try:
        s = inspect_c3d(tmp)
    except ArmsAnimationError as exc:
        raise ArmsAnimationError(f"{target}: written file failed its check ({exc})") from None
    if s.warnings:
        raise ArmsAnimationError(f"{target}: written file reads with a warning "
                                 f"({s.warnings[0]}); nothing was written")
    size = s.data_start + frames * s.frame_bytes
    if s.frame_count != frames or s.point_count != points \
            or s.size not in (size, size + (-size % BLOCK)) \
            or not math.isclose(s.rate, fps, rel_tol=1e-6) or s.first_frame != first_frame \
            or s.analog_values != analog:
        raise ArmsAnimationError(
            f"{target}: written file does not read back whole ({s.frame_count} of {frames} "
            f"frames, {s.point_count} of {points} points); nothing was written")


# ---- checks on the caller's input: one line each, naming the culprit ----

def _fps(fps) -> float:
    try:
        value = float(fps)
    except (TypeError, ValueError):
        raise ArmsAnimationError(f"fps {fps!r} is not a number", option="fps") from None
    if not math.isfinite(value) or value <= 0:
        raise ArmsAnimationError(f"fps {fps!r} must be a finite number above 0", option="fps")
    return value


def _positions(positions) -> np.ndarray:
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
        raise ArmsAnimationError(
            f"{frames:,} frames is more than this writer stores ({MAX_FRAMES:,}: "
            "POINT:LONG_FRAMES is a 32-bit float)", option="frames")
    _finite("position of point", pos, _FLOAT32_MAX / 1000.0, "as 32-bit millimetres")
    return pos


def _finite(what: str, values: np.ndarray, limit: float, unit: str) -> None:
    """Refuse infinite values, and values a 32-bit float cannot hold; NaN is allowed."""
    for start in range(0, values.shape[0], _CHUNK):
        part = values[start:start + _CHUNK]
        bad = np.isinf(part) | (np.abs(part) > limit)  # NaN compares False
        if bad.any():
            where = np.argwhere(bad)[0]
            f = start + where[0]
            point = f" {where[1] + 1}" if values.ndim == 3 else ""
            value = part[tuple(where)]
            kind = "infinite" if np.isinf(value) else f"{value:g}, too large to store {unit}"
            raise ArmsAnimationError(f"{what}{point} at frame {f + 1} is {kind}")


def _first_frame(first_frame) -> int:
    if isinstance(first_frame, bool) or not isinstance(first_frame, numbers.Integral):
        raise ArmsAnimationError(f"first frame {first_frame!r} is not a whole number")
    if not 1 <= first_frame <= HEADER_FRAME_LIMIT:
        raise ArmsAnimationError(f"first frame {first_frame} must be from 1 to "
                                 f"{HEADER_FRAME_LIMIT} (the C3D header's field is 16-bit)")
    return int(first_frame)


def _screen(screen) -> tuple[str, str]:
    try:
        x, y = screen
    except (TypeError, ValueError):
        raise ArmsAnimationError(f"screen axes {screen!r} must be two of {', '.join(AXES)}") \
            from None
    for name, axis in (("X_SCREEN", x), ("Y_SCREEN", y)):
        if axis not in AXES:
            raise ArmsAnimationError(f"screen axis {name} {axis!r} must be one of "
                                     f"{', '.join(AXES)}")
    if x[1] == y[1]:
        raise ArmsAnimationError(f"screen axes {x} and {y} are the same axis")
    return x, y


def _strings(kind: str, values: Sequence[str], limit: int, count: int) -> list[str]:
    values = list(values)
    if len(values) != count:
        raise ArmsAnimationError(f"{count} points but {len(values)} {kind}")
    for v in values:
        _string(kind[:-1], v, limit)
    return values


def _string(kind: str, value, limit: int) -> None:
    if not isinstance(value, str):
        raise ArmsAnimationError(f"{kind} {value!r} is not text")
    if not all(0x20 <= ord(ch) < 0x7F for ch in value):
        raise ArmsAnimationError(f"{kind} {value!r} is not printable ASCII")
    if len(value) > limit:
        raise ArmsAnimationError(
            f"{kind} {value[:40]!r} is {len(value)} characters long (at most {limit})")
    if kind == "label" and not value.strip():
        raise ArmsAnimationError("a point label is empty")


def _unique(labels: list[str]) -> None:
    if len(labels) > MAX_POINTS:
        raise ArmsAnimationError(f"{len(labels)} points and angles; a C3D file holds at most "
                                 f"{MAX_POINTS}")
    seen: set[str] = set()
    for lab in labels:
        key = lab.strip().upper()
        if key in seen:
            raise ArmsAnimationError(f"point label {lab!r} is used twice")
        seen.add(key)


def _events(events) -> list[tuple[str, str, float]]:
    """Checked EVENT triples: a context of up to 16 characters, a label of up to 32, seconds."""
    checked = []
    for event in events or ():
        try:
            context, label, seconds = event
            seconds = float(seconds)
        except (TypeError, ValueError):
            raise ArmsAnimationError(f"event {event!r} is not (context, label, seconds)") \
                from None
        _string("event context", context, 16)
        _string("event label", label, 32)
        if not math.isfinite(seconds) or seconds < 0:
            raise ArmsAnimationError(f"event {label!r} at {seconds!r} s: a time must be a "
                                     "finite number of seconds from 0")
        checked.append((context, label, seconds))
    return checked


def _processing(values) -> dict[str, float]:
    """PROCESSING entries: names of up to 32 characters, finite numbers."""
    checked = {}
    for name, value in (values or {}).items():
        _string("PROCESSING name", name, 32)
        if isinstance(value, bool) or not isinstance(value, int | float | np.floating) \
                or not math.isfinite(value):
            raise ArmsAnimationError(f"PROCESSING:{name} = {value!r} is not a finite number")
        checked[name] = float(value)
    return checked


def _carried(carried, frames: int, fps: float, first_frame: int) -> list[str]:
    """The carried points' labels, checked: printable, at most 32 characters (texts 255)."""
    if carried is None:
        return []
    if not isinstance(carried, Carried):
        raise ArmsAnimationError("carried must be a Carried (another file's points)")
    carried.check(frames, fps, first_frame)
    for label, text in zip(carried.labels, carried.descriptions, strict=True):
        _string("label", label, MAX_ANGLE_LABEL)
        _string("description", text, MAX_TEXT)
    for label in carried.analog_labels + carried.analog_units:
        _string("analog label or unit", label, MAX_TEXT)
    return list(carried.labels)


def _angles(angles, frames: int) -> tuple[list[str], list[np.ndarray]]:
    if angles is None:
        return [], []
    if not isinstance(angles, Mapping):
        raise ArmsAnimationError("angles must map each label to a (frames, 3) array")
    if len(angles) > MAX_ANGLES:
        raise ArmsAnimationError(f"{len(angles)} angles; POINT:ANGLES holds at most {MAX_ANGLES}")
    labels, values = [], []
    for label, value in angles.items():
        _string("label", label, MAX_ANGLE_LABEL)
        try:
            arr = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError):
            raise ArmsAnimationError(f"angle {label}: values are not numbers") from None
        if arr.shape != (frames, 3):
            raise ArmsAnimationError(f"angle {label} must be ({frames}, 3) like the positions, "
                                     f"got {arr.shape}")
        _finite(f"angle {label}", arr, _FLOAT32_MAX, "as a 32-bit float")
        labels.append(label)
        values.append(arr)
    return labels, values
