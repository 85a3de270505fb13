"""What every export shares: the file's axes, the Euler sequence, a gap carried over.

The files are Y up (the convention of BVH, Blender's default BVH import and
OpenSim): a lab with Z up is written with its (x, y, z) as (x, z, -y); a lab
that is already Y up as it is. The model's own neutral pose (Z up, facing +Y)
is turned the same way, so the rest pose stands up, facing -Z.

Rotations are written as intrinsic Y-Z-X Euler angles, ``R = Ry(a) Rz(b) Rx(c)``
(BVH channels ``Yrotation Zrotation Xrotation``): heading first, hinges (X)
last, so neither a walk's heading, a knee nor an arm hanging down sits at the
sequence's singular middle angle of 90 degrees.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import quaternion as quat
from ..errors import ArmsAnimationError
from ..pipeline import Animation
from ..skeleton import LABELS, NODES

SEQUENCE = "YZX"
_AXES = {"X": 0, "Y": 1, "Z": 2}
# the model's neutral frame (Z up, +Y forward) in the file's (Y up, -Z forward)
MODEL_TO_FILE = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def lab_to_file(screen: tuple[str, str]) -> np.ndarray:
    """The rotation taking lab coordinates to the file's: the lab's vertical to +Y.

    The lab's X_SCREEN axis stays the file's X; Z completes a right-handed frame.
    """
    x, up = (_axis(name) for name in screen)
    if abs(float(x @ up)) > 0.5:
        raise ArmsAnimationError(f"screen axes {screen[0]} and {screen[1]} are not two "
                                 "different axes")
    return np.stack((x, up, np.cross(x, up)))


def _axis(name: str) -> np.ndarray:
    text = str(name).strip().upper()
    sign = -1.0 if text.startswith("-") else 1.0
    letter = text.lstrip("+-")
    if letter not in _AXES:
        raise ArmsAnimationError(f"screen axis {name!r} is not one of +X -X +Y -Y +Z -Z")
    axis = np.zeros(3)
    axis[_AXES[letter]] = sign
    return axis


@dataclass(frozen=True)
class FileMotion:
    """An animation in the file's frame, gaps carried: what the text writers print."""

    root: np.ndarray  # (frames, 3) metres: back's position
    angles: np.ndarray  # (frames, 15, 3) degrees: (a, b, c) of R = Ry(a) Rz(b) Rx(c)
    offsets: np.ndarray  # (15, 3) metres, in the file's frame
    positions: np.ndarray  # (frames, 15, 3) metres, NaN where the fit left a joint out
    warnings: tuple[str, ...]


def file_motion(animation: Animation) -> FileMotion:
    """Turn the animation into the file's frame; a left-out sample keeps the last good pose."""
    if animation.frames == 0:
        raise ArmsAnimationError(f"{animation.name}: the motion has no frames to write")
    lab = lab_to_file(animation.screen)
    frames = animation.frames
    art = np.asarray(animation.articulations, dtype=float)
    root = np.zeros((frames, 3)) if animation.root is None else np.asarray(animation.root, float)
    valid = np.ones((frames, len(NODES)), bool) if animation.valid is None \
        else np.asarray(animation.valid, bool)
    good = valid & np.isfinite(art).all(axis=2)
    matrices = quat.to_matrix(np.where(good[..., None], art, [1.0, 0.0, 0.0, 0.0]))
    # R' = M R M^T for every joint (the neutral pose turned upright) ...
    turned = MODEL_TO_FILE @ matrices @ MODEL_TO_FILE.T
    # ... and the root from the model's frame to the lab's, then the file's
    turned[:, 0] = lab @ matrices[:, 0] @ MODEL_TO_FILE.T
    angles = np.degrees(euler_yzx(turned))
    root_good = good[:, 0] & np.isfinite(root).all(axis=1)
    root_file = np.where(root_good[:, None], root, 0.0) @ lab.T
    angles, root_file, carried = _carry(angles, root_file, good, root_good)
    positions = np.asarray(animation.positions, float) @ lab.T
    positions = np.where(valid[..., None], positions, np.nan)
    warnings = tuple(animation.warnings)
    if carried:
        warnings += (f"{', '.join(carried)}: left out by the fit, written as the last good "
                     "pose (these formats have no gaps)",)
    return FileMotion(root_file, angles, np.asarray(animation.offsets, float) @ MODEL_TO_FILE.T,
                      positions, warnings)


def euler_yzx(r: np.ndarray) -> np.ndarray:
    """``(..., 3)`` radians (a, b, c) with ``r = Ry(a) Rz(b) Rx(c)``, read off the matrix."""
    a = np.arctan2(-r[..., 2, 0], r[..., 0, 0])
    b = np.arctan2(r[..., 1, 0], np.hypot(r[..., 0, 0], r[..., 2, 0]))
    c = np.arctan2(-r[..., 1, 2], r[..., 1, 1])
    return np.stack((a, b, c), axis=-1)


def matrix_yzx(angles_deg: np.ndarray) -> np.ndarray:
    """The inverse of ``euler_yzx`` (degrees in): for tests and the readers' check."""
    a, b, c = np.moveaxis(np.radians(angles_deg), -1, 0)
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    return np.stack((
        np.stack((ca * cb, -ca * sb * cc + sa * sc, ca * sb * sc + sa * cc), -1),
        np.stack((sb, cb * cc, -cb * sc), -1),
        np.stack((-sa * cb, sa * sb * cc + ca * sc, -sa * sb * sc + ca * cc), -1),
    ), -2)


def _carry(angles, root, good, root_good):
    """Fill each joint's bad frames with its last good value (the first good one before it)."""
    carried = []
    for joint in range(good.shape[1]):
        ok = good[:, joint]
        if ok.all():
            continue
        carried.append(f"{LABELS[joint]} {int((~ok).sum())} frames")
        angles[:, joint] = _last_good(angles[:, joint], ok)
    if not root_good.all():
        root = _last_good(root, root_good)
    return angles, root, carried


def _last_good(values: np.ndarray, ok: np.ndarray) -> np.ndarray:
    if not ok.any():
        return np.zeros_like(values)
    index = np.where(ok, np.arange(len(ok)), -1)
    np.maximum.accumulate(index, out=index)
    index[index < 0] = int(np.argmax(ok))  # before the first good frame: the first good one
    return values[index]
