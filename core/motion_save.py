"""An animation saved as a motion file (docs/motion-format.md) that ``generate`` loads again.

Keys at every frame reproduce the animation to the digits written. With a
tolerance, each joint keeps only the keys that SLERP between its kept
neighbours cannot stand in for, so a fitted walk becomes a file one can read
and edit. A fitted animation also carries the subject's offsets and the root
translation (the ``[offsets]`` and ``[root]`` tables); frames the fit left
out are bridged by the keys on either side (a motion file has no gaps).
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np

from . import limits
from . import motion as motions
from . import quaternion as quat
from .anthropometry import check_stature
from .anthropometry import offsets as stature_offsets
from .errors import ArmsAnimationError
from .paths import check_output_path, write_atomic
from .pipeline import Animation
from .skeleton import NODES
from .vertical import MODEL_SCREEN

ROOT_TOLERANCE = 0.001  # metres: how far thinned root keys may leave the measured path


def thin_rotations(times: np.ndarray, rotations: np.ndarray, tolerance: float) -> np.ndarray:
    """Indices of the keys to keep so SLERP between them stays within ``tolerance`` degrees."""
    limit = np.radians(tolerance)

    def fits(start: int, end: int) -> bool:
        p = (times[start + 1 : end] - times[start]) / (times[end] - times[start])
        between = quat.slerp(rotations[start], rotations[end], p)
        cosine = np.abs(quat.dot(between, rotations[start + 1 : end]))
        return bool(np.all(2.0 * np.arccos(np.minimum(cosine, 1.0)) <= limit))

    return _greedy(len(times), fits)


def thin_points(times: np.ndarray, points: np.ndarray, tolerance: float) -> np.ndarray:
    """Indices of the keys to keep so linear interpolation stays within ``tolerance`` metres."""

    def fits(start: int, end: int) -> bool:
        p = ((times[start + 1 : end] - times[start]) / (times[end] - times[start]))[:, None]
        between = (1.0 - p) * points[start] + p * points[end]
        return bool(np.all(np.linalg.norm(between - points[start + 1 : end], axis=1)
                           <= tolerance))

    return _greedy(len(times), fits)


def _greedy(count: int, fits: Callable[[int, int], bool]) -> np.ndarray:
    """From each kept key, the farthest next key that ``fits`` (doubling, then bisecting).

    Every kept span has been checked at every frame inside it, so the result
    always meets the tolerance; it may keep a few more keys than the fewest.
    """
    kept = [0]
    start = 0
    while start < count - 1:
        good, probe = start + 1, 2  # adjacent keys always fit: no frame lies between
        while start + probe < count and fits(start, start + probe):
            good, probe = start + probe, probe * 2
        bad = min(start + probe, count)
        while bad - good > 1:
            middle = (good + bad) // 2
            good, bad = (middle, bad) if fits(start, middle) else (good, middle)
        kept.append(good)
        start = good
    return np.array(kept)


def to_toml(animation: Animation, tolerance: float = 0.0,
            root_tolerance: float = ROOT_TOLERANCE) -> tuple[str, list[str]]:
    """The motion file's text, and warnings (joints or frames with nothing to key).

    ``tolerance`` in degrees, 0 for a key at every frame; ``root_tolerance`` in
    metres applies only when thinning.
    """
    if animation.frames < 2:
        raise ArmsAnimationError(f"{animation.name}: a motion file needs at least 2 frames")
    if not tolerance >= 0.0:
        raise ArmsAnimationError(f"tolerance {tolerance!r} must be a number of degrees >= 0",
                                 option="motion_tolerance")
    times = np.arange(1, animation.frames + 1, dtype=float)
    warnings: list[str] = []
    keys = "keys at every frame" if tolerance == 0 else f"keys thinned to {tolerance:g} deg"
    source = f"fitted to {Path(animation.name).name}, " if animation.root is not None else ""
    lines = [f"name = {_string(_name(animation.name))}",
             f"description = {_string(source + keys)}",
             f"fps = {animation.fps!r}", f"frames = {animation.frames}"]
    if animation.first_frame != 1:
        lines.append(f"first_frame = {int(animation.first_frame)}  # the recording's")
    if tuple(animation.screen) != MODEL_SCREEN:
        lines.append(f"screen = {json.dumps(list(animation.screen))}  # X_SCREEN, Y_SCREEN")
    stature = _stature(animation.stature)
    if stature is not None:
        lines.append(f"stature = {stature!r}")
    out_of_range = False
    joints: list[str] = []
    for i, node in enumerate(NODES):
        rotations = animation.articulations[:, i]
        usable = np.all(np.isfinite(rotations), axis=1)
        if not usable.any():
            warnings.append(f"{node}: no frame with an articulation; left at the identity")
            continue
        keys_t, keys_q = times[usable], quat.normalize(rotations[usable])
        if np.allclose(np.abs(keys_q[:, 0]), 1.0, rtol=0.0, atol=1e-12):
            continue  # the identity throughout: a joint not listed stays there
        out_of_range |= bool(limits.violations(node, keys_q))
        keep = thin_rotations(keys_t, keys_q, tolerance) if tolerance > 0 else slice(None)
        joints += ["", f"[joints.{node}]", "keys = ["]
        joints += [f"  {{ frame = {int(t)}, quaternion = [{', '.join(f'{v:.12g}' for v in q)}] }},"
                   for t, q in zip(keys_t[keep], quat.same_hemisphere(keys_q[keep]), strict=True)]
        joints.append("]")
    if animation.root is not None or _own_offsets(animation, stature):
        lines += ["", "[offsets]  # each node from its parent, metres"]
        lines += [f"{node} = {_vector(animation.offsets[i])}" for i, node in enumerate(NODES)]
    if animation.root is not None:
        lines += _root_lines(times, animation.root, tolerance, root_tolerance, warnings)
    text = "\n".join(lines + joints) + "\n"
    if out_of_range or (tolerance > 0 and _refused(text)):  # thinning may cross a limit
        lines.insert(4, 'limits = "report"  # measured motion: out-of-range frames warn, '
                        'never refuse')
        text = "\n".join(lines + joints) + "\n"
    return text, warnings


def _refused(text: str) -> bool:
    """Whether ``generate`` would refuse these keys for leaving the anatomical range."""
    try:
        motions.articulations(motions.parse(text))
    except ArmsAnimationError:
        return True
    return False


def save(animation: Animation, path: str | os.PathLike, tolerance: float = 0.0,
         root_tolerance: float = ROOT_TOLERANCE) -> list[str]:
    """Write ``to_toml`` atomically (an existing file is replaced whole or not at all)."""
    target = check_output_path(path, ".toml")
    text, warnings = to_toml(animation, tolerance, root_tolerance)
    write_atomic(target, text)
    return warnings


def _root_lines(times: np.ndarray, root: np.ndarray, tolerance: float, root_tolerance: float,
                warnings: list[str]) -> list[str]:
    usable = np.all(np.isfinite(root), axis=1)
    if not usable.any():
        warnings.append("root: no frame with a root position; the root stays at the origin")
        return []
    keys_t, keys_p = times[usable], root[usable]
    keep = thin_points(keys_t, keys_p, root_tolerance) if tolerance > 0 else slice(None)
    lines = ["", "[root]  # the position of back, metres, lab frame; linear between keys",
             "keys = ["]
    lines += [f"  {{ frame = {int(t)}, position = {_vector(p)} }},"
              for t, p in zip(keys_t[keep], keys_p[keep], strict=True)]
    return lines + ["]"]


def _name(name: str) -> str:
    """A fitted recording's name is its path: the motion is named by the file's stem."""
    if "/" in name or "\\" in name or name.lower().endswith(".c3d"):
        name = Path(name.replace("\\", "/")).stem
    return name.strip() or "motion"


def _stature(value: float) -> float | None:
    try:
        return check_stature(value)
    except ArmsAnimationError:
        return None


def _own_offsets(animation: Animation, stature: float | None) -> bool:
    return stature is None or not np.allclose(animation.offsets, stature_offsets(stature),
                                              rtol=0.0, atol=1e-12)


def _vector(values: np.ndarray) -> str:
    return "[" + ", ".join(f"{v:.9f}".rstrip("0").rstrip(".") or "0" for v in values) + "]"


def _string(text: str) -> str:
    return json.dumps(text, ensure_ascii=False)  # JSON's escapes are TOML's
