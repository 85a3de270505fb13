"""Motions as data: the TOML format of docs/motion-format.md, and its evaluation.

A motion file names key frames per joint; between keys the articulation is
the SLERP of the two keys. A key gives its pose as clinical angles
(``flexion``, ``abduction``, ``rotation``: the x, y, z of the Plug-in Gait
output its joint decides; a shoulder also ``plane``, ``elevation``,
``rotation``: docs/model.md, joint angles), as an axis and an angle, or
as a quaternion. The paper's two animations ship as motion files
(``motions/``) and load through this same code as a user's own file.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import angles, limits
from . import quaternion as quat
from .anthropometry import check_stature
from .errors import ArmsAnimationError
from .skeleton import CHILDREN, INDEX, NODES
from .vertical import AXES, MODEL_SCREEN

BUILTIN_DIR = Path(__file__).with_name("motions")
BUILTIN = ("bending", "lifting")
_TOP_KEYS = {"name", "fps", "frames", "stature", "joints", "description",
             "offsets", "root", "limits", "first_frame", "screen"}
_JOINT_KEYS = {"keys", "ease"}
_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}
_ROTATION_FIELDS = ("axis", "angle", "quaternion")
_ANATOMICAL_FIELDS = angles.CARDAN + (angles.ADDUCTION,) + angles.GLOBE[:2]
MAX_FRAMES = 1_000_000  # 5.5 hours at 50 Hz, under 1 GB in memory; guards against a typo


@dataclass(frozen=True)
class Track:
    """One joint's keys: frames (1-based, strictly increasing) and unit quaternions."""

    frames: np.ndarray
    rotations: np.ndarray
    ease: str = "linear"
    # Per key, None or (why it is out of range in the angles the file gave, its clamped
    # rotation or None): a quaternion wraps past 180 deg, so it cannot say "flexion 200".
    stated: tuple = ()


@dataclass(frozen=True)
class Motion:
    name: str
    fps: float
    frames: int
    tracks: dict[str, Track] = field(default_factory=dict)
    stature: float | None = None
    source: str = "<motion>"
    # A fitted motion (docs/fitting.md) also carries its subject and its path:
    offsets: np.ndarray | None = None  # (15, 3) metres; None: from the stature
    root: RootTrack | None = None  # None: the root stays at the origin
    limits: str = "enforce"  # "report": out-of-range frames warn (measured motion)
    warnings: tuple[str, ...] = ()  # what the file does that is legal but likely a mistake
    first_frame: int = 1  # a fitted motion's recording: its first frame number ...
    screen: tuple[str, str] = MODEL_SCREEN  # ... and its POINT:X_SCREEN, Y_SCREEN (vertical)


@dataclass(frozen=True)
class RootTrack:
    """Positions of ``back`` (metres, lab frame) at key frames; linear between, held outside."""

    frames: np.ndarray
    positions: np.ndarray


def builtin_path(name: str) -> Path:
    return BUILTIN_DIR / f"{name}.toml"


def resolve(name_or_path: str | Path) -> Path:
    """The one motion-name resolver: a built-in name in any case (``Bending``), else a path.

    A built-in name wins over a file of that name in the working folder.
    """
    text = str(name_or_path)
    if text.strip().lower() in BUILTIN:
        return builtin_path(text.strip().lower())
    path = Path(text)
    if not path.exists():
        raise ArmsAnimationError(
            f"{text}: no such motion file, nor a built-in motion (built-in: {', '.join(BUILTIN)})"
        )
    return path


def load(name_or_path: str | Path) -> Motion:
    """A built-in name (``bending``, ``lifting``, any case) or the path of a motion file."""
    path = resolve(name_or_path)
    if path.exists() and not path.is_file() and not path.is_dir():  # reading a FIFO would hang
        raise ArmsAnimationError(f"{path}: is not a regular file (a pipe or a device), not a "
                                 "motion file")
    try:
        data = path.read_bytes()
    except IsADirectoryError:
        raise ArmsAnimationError(f"{path}: is a directory, not a motion file") from None
    except OSError as error:
        raise ArmsAnimationError(f"{path}: cannot be read ({error.strerror or error})") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        text = None
    if path.suffix.lower() == ".c3d" or (text is None and data[1:2] == b"\x50"):
        raise ArmsAnimationError(f"{path}: is a C3D recording, not a motion file (a recording is "
                                 "fitted to the model, with fit, not loaded as a motion)")
    if text is None:
        raise ArmsAnimationError(f"{path}: is not a text file (a motion file is TOML, UTF-8)")
    return parse(text, str(path))


def parse(text: str, where: str = "<motion>") -> Motion:
    """Check and convert a motion file's text; every error names the file and the key."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ArmsAnimationError(f"{where}: not valid TOML ({error})") from None
    unknown = sorted(set(data) - _TOP_KEYS)
    if unknown:
        raise ArmsAnimationError(
            f"{where}: unknown top-level key {unknown[0]!r} "
            f"(expected {', '.join(sorted(_TOP_KEYS))})"
        )
    fps = check_fps(_require(data, "fps", where), f"{where}: fps")
    frames = check_frames(_require(data, "frames", where), f"{where}: frames")
    stature = data.get("stature")
    if stature is not None:
        stature = check_stature(stature, f"{where}: stature")
    name = data.get("name", Path(where).stem)
    if not isinstance(name, str) or not name.strip():
        raise ArmsAnimationError(f"{where}: name must be a non-empty string")
    joints = data.get("joints", {})
    if not isinstance(joints, dict):
        raise ArmsAnimationError(f"{where}: joints must be a table of [joints.NAME] sections")
    tracks, warnings = {}, []
    for joint, spec in joints.items():
        tracks[joint] = _track(joint, spec, frames, f"{where}: joints.{joint}", warnings)
    leaves = [joint for joint in tracks if not CHILDREN[joint]]
    if leaves:
        what = ("a leaf of the tree (no child joint), so its keys move no C3D point; they turn "
                "its Blender bone") if len(leaves) == 1 else ("leaves of the tree (no child "
                "joint), so their keys move no C3D point; they turn their Blender bones")
        warnings.append(f"{where}: joints.{', joints.'.join(leaves)}: {what}")
    node_offsets, root, limits_mode = _subject(data, frames, where)
    return Motion(name, fps, frames, tracks, stature, where, node_offsets, root, limits_mode,
                  tuple(warnings), **_lab(data, where))


def _subject(data: dict, frames: int, where: str):
    """The optional ``[offsets]``, ``[root]`` and ``limits`` of a fitted motion."""
    limits_mode = data.get("limits", "enforce")
    if limits_mode not in ("enforce", "report"):
        raise ArmsAnimationError(f"{where}: limits {limits_mode!r} must be 'enforce' or 'report'")
    node_offsets = _offsets(data["offsets"], f"{where}: offsets") if "offsets" in data else None
    root = _root(data["root"], frames, f"{where}: root") if "root" in data else None
    return node_offsets, root, limits_mode


def _lab(data: dict, where: str) -> dict:
    """The optional ``first_frame`` and ``screen`` of a fitted motion's recording (C3D output)."""
    first = data.get("first_frame", 1)
    if isinstance(first, bool) or not isinstance(first, int) or not 1 <= first <= 2**31 - 1:
        raise ArmsAnimationError(f"{where}: first_frame {first!r} must be a whole number >= 1")
    screen = data.get("screen", list(MODEL_SCREEN))
    names = AXES
    if not isinstance(screen, list) or len(screen) != 2 or not all(
            isinstance(s, str) and s.upper() in names for s in screen) \
            or screen[0][-1].upper() == screen[1][-1].upper():
        raise ArmsAnimationError(f"{where}: screen {screen!r} must be two axes such as "
                                 '["+X", "+Z"] (X_SCREEN, Y_SCREEN: the lab\'s vertical second)')
    return {"first_frame": first, "screen": (screen[0].upper(), screen[1].upper())}


def _offsets(table, where: str) -> np.ndarray:
    """Every node's offset from its parent, by node name; ``back`` may be left out (zero)."""
    if not isinstance(table, dict):
        raise ArmsAnimationError(f"{where}: must be a table of node = [x, y, z] (metres)")
    unknown = sorted(set(table) - set(NODES))
    if unknown:
        raise ArmsAnimationError(
            f"{where}: unknown node {unknown[0]!r} (known: {', '.join(NODES)})"
        )
    missing = [node for node in NODES[1:] if node not in table]
    if missing:
        raise ArmsAnimationError(f"{where}: missing node {missing[0]!r} (every node but back "
                                 "needs its offset)")
    result = np.zeros((len(NODES), 3))
    for node, value in table.items():
        result[INDEX[node]] = _point(value, f"{where}.{node}")
    return result


def _root(spec, frames: int, where: str) -> RootTrack:
    if not isinstance(spec, dict) or set(spec) != {"keys"} or not isinstance(spec["keys"], list) \
            or not spec["keys"]:
        raise ArmsAnimationError(f"{where}: must be a table with keys = [{{ frame = 1, "
                                 "position = [x, y, z] }, ...] (metres)")
    key_frames, points = [], []
    for number, key in enumerate(spec["keys"], start=1):
        at = f"{where} key {number}"
        if not isinstance(key, dict) or set(key) != {"frame", "position"}:
            raise ArmsAnimationError(f"{at}: must be a table {{ frame = N, position = [x, y, z] }}")
        frame = key["frame"]
        if isinstance(frame, bool) or not isinstance(frame, int) or not 1 <= frame <= frames:
            raise ArmsAnimationError(f"{at}: frame {frame!r} must be a whole number in 1..{frames}")
        if key_frames and frame <= key_frames[-1]:
            raise ArmsAnimationError(f"{at}: frame {frame} is not after the previous key's frame "
                                     f"{key_frames[-1]} (key frames must strictly increase)")
        key_frames.append(frame)
        points.append(_point(key["position"], at))
    return RootTrack(np.array(key_frames, dtype=float), np.array(points))


def _point(value, where: str) -> np.ndarray:
    if not isinstance(value, list) or len(value) != 3 or not all(
        isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) for v in value
    ):
        raise ArmsAnimationError(f"{where}: must be [x, y, z], three finite numbers (metres), "
                                 f"got {value!r}")
    return np.array(value, dtype=float)


def root_positions(motion: Motion) -> np.ndarray | None:
    """``(frames, 3)`` root translation of a motion with a ``[root]``, else None."""
    if motion.root is None:
        return None
    times = np.arange(1, motion.frames + 1, dtype=float)
    keys = motion.root
    return np.stack([np.interp(times, keys.frames, keys.positions[:, axis])
                     for axis in range(3)], axis=1)


def _require(data: dict, key: str, where: str):
    if key not in data:
        raise ArmsAnimationError(f"{where}: missing required key {key!r}")
    return data[key]


def check_fps(value: object, where: str = "fps", option: str | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value) \
            or value <= 0:
        raise ArmsAnimationError(f"{where}: {value!r} must be a finite number > 0", option=option)
    return float(value)


def check_frames(value: object, where: str = "frames", option: str | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 2 <= value <= MAX_FRAMES:
        raise ArmsAnimationError(
            f"{where}: {value!r} must be a whole number from 2 to {MAX_FRAMES}", option=option
        )
    return value


def _track(joint: str, spec, frames: int, where: str, warnings: list[str]) -> Track:
    if joint not in INDEX:
        raise ArmsAnimationError(f"{where}: unknown joint {joint!r} (known: {', '.join(NODES)})")
    if not isinstance(spec, dict):
        raise ArmsAnimationError(f"{where}: must be a table with keys = [...]")
    unknown = sorted(set(spec) - _JOINT_KEYS)
    if unknown:
        raise ArmsAnimationError(f"{where}: unknown key {unknown[0]!r} (expected keys, ease)")
    ease = spec.get("ease", "linear")
    if ease not in ("linear", "smooth"):
        raise ArmsAnimationError(f"{where}: ease {ease!r} must be 'linear' or 'smooth'")
    keys = spec.get("keys")
    if not isinstance(keys, list) or not keys:
        raise ArmsAnimationError(f"{where}: keys must be a non-empty list of key tables")
    key_frames, rotations, degrees, stated = [], [], [], []
    for number, key in enumerate(keys, start=1):
        at = f"{where} key {number}"
        frame, rotation, given = _key(joint, key, frames, at)
        degrees += given
        stated.append(_stated(joint, key) if isinstance(key, dict) else None)
        if key_frames and frame <= key_frames[-1]:
            raise ArmsAnimationError(
                f"{at}: frame {frame} is not after the previous key's frame {key_frames[-1]} "
                "(key frames must strictly increase)"
            )
        key_frames.append(frame)
        rotations.append(rotation)
    if degrees and all(abs(d) <= 2 * math.pi for d in degrees) and \
            any(d != round(d) for d in degrees):
        warnings.append(f"{where}: every angle lies within +-2 pi and some are fractions "
                        f"({', '.join(f'{d:g}' for d in degrees[:4])}): they look like radians, "
                        "but angles are in degrees")
    return Track(np.array(key_frames, dtype=float), np.array(rotations), ease,
                 tuple(stated) if any(stated) else ())


def _stated(joint: str, key: dict) -> tuple[str, np.ndarray | None] | None:
    """A clinical key beyond its joint's range in the angles it gives (None: within, or no
    clinical angles): a hinge's flexion against its range, any angle against +-180."""
    values = {name: float(key[name]) for name in _ANATOMICAL_FIELDS if name in key}
    spec = limits.joint_range(joint)
    if spec is not None and spec.hinge is not None and "flexion" in values:
        low, high = spec.hinge
        flexion = values["flexion"]
        limited = angles.articulation(joint, [min(max(flexion, low), high), 0.0, 0.0])
        if flexion > high + 1e-6:
            return f"flexion {flexion:.1f} deg exceeds {high:g}", limited
        if flexion < low - 1e-6:
            return (f"flexion {flexion:.1f} deg is below {low:g} (the joint does not bend "
                    f"backward; range {low:g} to {high:g})"), limited
    for name, value in values.items():
        if abs(value) > 180:
            return f"{name} {value:.1f} deg is beyond +-180", None
    return None


def _key(joint: str, key, frames: int, at: str) -> tuple[int, np.ndarray, list[float]]:
    """A key's frame, its rotation, and the angles it gave in degrees."""
    anatomical = angles.components(joint)
    clinical = ", ".join(anatomical)
    expected = f"frame with {clinical}; or axis and angle; or quaternion"
    if not isinstance(key, dict):
        raise ArmsAnimationError(f"{at}: must be a table: {expected}")
    unknown = sorted(set(key) - {"frame", *_ROTATION_FIELDS, *_ANATOMICAL_FIELDS})
    if unknown:
        raise ArmsAnimationError(f"{at}: unknown field {unknown[0]!r} (expected {expected})")
    if "frame" not in key:
        raise ArmsAnimationError(f"{at}: the field 'frame' is missing (every key needs one)")
    frame = key["frame"]
    if isinstance(frame, bool) or not isinstance(frame, int):
        raise ArmsAnimationError(f"{at}: frame must be a whole number, got {frame!r}")
    if not 1 <= frame <= frames:
        raise ArmsAnimationError(f"{at}: frame {frame} is outside 1..{frames}")
    named = [name for name in _ANATOMICAL_FIELDS if name in key]
    if named or set(key) == {"frame"}:  # a bare frame: every clinical angle 0
        if any(name in key for name in _ROTATION_FIELDS):
            raise ArmsAnimationError(f"{at}: give clinical angles ({', '.join(named)}) or axis "
                                     "and angle or quaternion, not both")
        return (frame, *_anatomical(joint, key, named, anatomical, at))
    if "quaternion" in key:
        if "axis" in key or "angle" in key:
            raise ArmsAnimationError(f"{at}: give either quaternion or axis and angle, not both")
        q = _vector(key["quaternion"], 4, "quaternion", at)
        return frame, quat.normalize(q), []
    if "axis" not in key or "angle" not in key:
        raise ArmsAnimationError(f"{at}: needs axis and angle (or quaternion, or {clinical})")
    axis = key["axis"]
    if isinstance(axis, str):
        letter = axis.strip().upper()
        sign = -1.0 if letter.startswith("-") else 1.0
        letter = letter.lstrip("+-")
        if letter not in _AXES:
            raise ArmsAnimationError(f"{at}: axis {axis!r} must be X, Y, Z or [x, y, z]")
        axis = sign * np.array(_AXES[letter])
    else:
        axis = _vector(axis, 3, "axis", at)
    angle = _degrees(key["angle"], "angle", at)
    return frame, quat.from_axis_angle(axis, math.radians(angle)), [angle]


def _anatomical(joint: str, key: dict, named: list[str], allowed: tuple[str, ...],
                at: str) -> tuple[np.ndarray, list[float]]:
    """A key of clinical angles (missing components 0) or a shoulder's globe angles."""
    for name in named:
        if name not in allowed:
            if angles.anatomy(joint).hinge:
                why = "a hinge: flexion only"
            elif name in angles.GLOBE:
                why = "plane and elevation are the shoulders' globe angles"
            else:
                why = f"its angles are {', '.join(allowed)}"
            raise ArmsAnimationError(f"{at}: {joint} has no {name} ({why})")
    values = {name: _degrees(key[name], name, at) for name in named}
    if "plane" in values or "elevation" in values:
        mixed = [name for name in ("flexion", "abduction") if name in values]
        if mixed:
            raise ArmsAnimationError(f"{at}: {mixed[0]} is a Cardan angle and plane/elevation "
                                     "are globe angles: give one set")
        triple = [values.get(name, 0.0) for name in angles.GLOBE]
        return angles.from_globe(joint, triple), list(values.values())
    if angles.ADDUCTION in values:  # a hip: Plug-in Gait's y itself; abduction is its negative
        if "abduction" in values:
            raise ArmsAnimationError(f"{at}: abduction and adduction are one angle of opposite "
                                     "sign: give one")
        values_y = values[angles.ADDUCTION]
    else:
        values_y = values.get("abduction", 0.0) * (-1.0 if joint.endswith("hip") else 1.0)
    triple = [values.get("flexion", 0.0), values_y, values.get("rotation", 0.0)]
    return angles.articulation(joint, triple), list(values.values())


def _degrees(value, what: str, at: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ArmsAnimationError(f"{at}: {what} {value!r} must be a finite number of degrees")
    return float(value)


def _vector(value, size: int, what: str, at: str) -> np.ndarray:
    if not isinstance(value, list) or len(value) != size or not all(
        isinstance(v, int | float) and not isinstance(v, bool) for v in value
    ):
        raise ArmsAnimationError(f"{at}: {what} must be a list of {size} numbers, got {value!r}")
    vector = np.array(value, dtype=float)
    if not np.all(np.isfinite(vector)):
        raise ArmsAnimationError(f"{at}: {what} {value!r} is not finite")
    if np.linalg.norm(vector) < 1e-9:
        raise ArmsAnimationError(f"{at}: {what} {value!r} has zero length")
    return vector


def retime(motion: Motion, fps: float | None = None, frames: int | None = None) -> Motion:
    """Override fps and/or frame count; keys move with them so the motion keeps its shape.

    With only ``fps`` the duration is kept; with ``frames`` the keys stretch
    over the new frame range.
    """
    new_fps = motion.fps if fps is None else check_fps(fps, "fps", option="fps")
    if frames is not None:
        new_frames = check_frames(frames, "frames", option="frames")
    else:
        new_frames = check_frames(round((motion.frames - 1) * new_fps / motion.fps) + 1,
                                  f"fps {new_fps:g}: the frame count it gives", option="fps")
    scale = (new_frames - 1) / (motion.frames - 1)
    tracks = {
        joint: Track(1.0 + (track.frames - 1.0) * scale, track.rotations, track.ease,
                     track.stated)
        for joint, track in motion.tracks.items()
    }
    root = motion.root and RootTrack(1.0 + (motion.root.frames - 1.0) * scale,
                                     motion.root.positions)
    return Motion(motion.name, new_fps, new_frames, tracks, motion.stature, motion.source,
                  motion.offsets, root, motion.limits, motion.warnings,
                  first_frame=motion.first_frame, screen=motion.screen)


def articulations(motion: Motion, clamp: bool = False) -> tuple[np.ndarray, list[str]]:
    """``(frames, 15, 4)`` articulations and the warnings of any clamping.

    Keys and every frame between them are held to the anatomical range:
    out of range is an error, or with ``clamp`` the nearest in-range pose.
    """
    result = quat.identity((motion.frames, len(NODES)))
    warnings = list(motion.warnings)
    times = np.arange(1, motion.frames + 1, dtype=float)
    for joint, track in motion.tracks.items():
        where = f"{motion.source}: joints.{joint}"
        if motion.limits == "report" and not clamp:  # measured motion: told, never refused
            values = _interpolate(track.frames, track.rotations, times, track.ease)
            warnings.extend(_out_of_range(joint, values, where, motion.first_frame))
            result[:, INDEX[joint]] = values
            continue
        keys = _limit_keys(joint, track, where, clamp, warnings)
        values = _interpolate(track.frames, keys, times, track.ease)
        problems = limits.violations(joint, values)
        bad = sorted(problems)
        if bad and not clamp:
            i = bad[0]
            after = int(np.searchsorted(track.frames, times[i]))
            raise ArmsAnimationError(
                f"{where}: frame {i + 1}, between keys {after} and {after + 1}, "
                f"leaves the anatomical range: {problems[i]}; clamping limits it", option="clamp"
            )
        if bad:
            warnings.append(f"{where}: {len(bad)} frame(s) between keys clamped to the "
                            f"anatomical range (first: frame {bad[0] + 1}, {problems[bad[0]]})")
            values = limits.clamp(joint, values)
        result[:, INDEX[joint]] = values
    return result, warnings


def _out_of_range(joint: str, values: np.ndarray, where: str, first_frame: int = 1) -> list[str]:
    """The warning of a measured motion's frames out of range, numbered as its recording's."""
    problems = limits.violations(joint, values, limits.FIT_TOLERANCE)  # measured: round-off
    if not problems:
        return []
    first = min(problems)
    frame = f"frame {first + 1}"
    if first_frame != 1:  # as the fit reported it, and as the C3D generate writes numbers it
        frame = f"frame {first + first_frame} of the recording ({first + 1} of the motion)"
    return [f"{where}: {len(problems)} frame(s) outside the anatomical range, kept as measured "
            f"(first: {frame}, {problems[first]})"]


def _limit_keys(joint: str, track: Track, where: str, clamp: bool, warnings: list[str]):
    problems = limits.violations(joint, track.rotations)
    rotations = track.rotations.copy()
    for index, stated in enumerate(track.stated):
        if stated is not None:  # in the file's own words, and clamped in them
            problems[index] = stated[0]
            if stated[1] is not None:
                rotations[index] = stated[1]
    for index, problem in sorted(problems.items()):
        at = f"{where} key {index + 1} (frame {track.frames[index]:g})"
        if not clamp:
            raise ArmsAnimationError(
                f"{at}: outside the anatomical range: {problem}; clamping limits it",
                option="clamp",
            )
        warnings.append(f"{at}: clamped to the anatomical range ({problem})")
    return limits.clamp(joint, rotations) if problems else track.rotations


def _interpolate(key_frames: np.ndarray, keys: np.ndarray, times: np.ndarray,
                 ease: str) -> np.ndarray:
    """SLERP between consecutive keys at each frame; hold before the first and after the last."""
    if len(key_frames) == 1:
        return np.broadcast_to(keys[0], (len(times), 4)).copy()
    segment = np.clip(np.searchsorted(key_frames, times, side="right") - 1, 0, len(keys) - 2)
    start, end = key_frames[segment], key_frames[segment + 1]
    p = np.clip((times - start) / (end - start), 0.0, 1.0)
    if ease == "smooth":
        p = p * p * (3.0 - 2.0 * p)
    return quat.slerp(keys[segment], keys[segment + 1], p)
