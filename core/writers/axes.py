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

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from .. import quaternion as quat
from ..counts import counted
from ..errors import ArmsAnimationError
from ..pipeline import Animation
from ..skeleton import LABELS, NODES
from .parallel import in_order
from .text import BLOCK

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
class Block:
    """Frames ``start`` to ``start + len(root)`` in the file's frame, gaps carried."""

    start: int
    root: np.ndarray  # (n, 3) metres: back's position
    angles: np.ndarray  # (n, 15, 3) degrees: (a, b, c) of R = Ry(a) Rz(b) Rx(c)
    positions: np.ndarray  # (n, 15, 3) metres, NaN where the fit left a joint out


@dataclass(frozen=True)
class FileMotion:
    """An animation as the text writers print it, turned into the file's frame block by
    block (a long recording never sits in memory twice)."""

    animation: Animation
    lab: np.ndarray  # (3, 3): lab -> file
    offsets: np.ndarray  # (15, 3) metres, in the file's frame
    warnings: tuple[str, ...]
    good: np.ndarray  # (frames, 15): a sample fitted and its articulation finite

    def blocks(self, size: int = BLOCK) -> Iterator[Block]:
        a = self.animation
        valid, good = _valid(a), self.good
        root = np.zeros((a.frames, 3)) if a.root is None else np.asarray(a.root, float)
        root_good = good[:, 0] & np.isfinite(root).all(axis=1)
        # before a joint's first good frame: that frame's pose (none at all: the neutral)
        last = np.zeros((len(NODES), 3))
        for joint in range(len(NODES)):
            if good[:, joint].any():
                first = int(np.argmax(good[:, joint]))
                last[joint] = self._angles(first, first + 1)[0, joint]
        last_root = root[int(np.argmax(root_good))] @ self.lab.T if root_good.any() \
            else np.zeros(3)
        previous = None  # the last row written: the outer angles continue from it
        starts = range(0, a.frames, size)
        turned = in_order(lambda start: self._angles(start, min(start + size, a.frames)),
                          starts)
        for start, angles in zip(starts, turned, strict=True):
            stop = min(start + size, a.frames)
            ok = good[start:stop]
            for joint in np.nonzero(~ok.all(axis=0))[0]:
                angles[:, joint], last[joint] = _carry(angles[:, joint], ok[:, joint],
                                                       last[joint])
            if ok.all(axis=0).any():
                keep = ok.all(axis=0)
                last[keep] = angles[-1, keep]
            angles, previous = _continuous(angles, previous)
            moved = root[start:stop] @ self.lab.T
            moved, last_root = _carry(moved, root_good[start:stop], last_root)
            positions = np.asarray(a.positions[start:stop], float) @ self.lab.T
            positions[~valid[start:stop]] = np.nan
            yield Block(start, moved, angles, positions)

    def _angles(self, start: int, stop: int) -> np.ndarray:
        """Degrees (n, 15, 3) of frames ``start:stop``; junk where a sample is not good."""
        q = np.array(self.animation.articulations[start:stop], dtype=float)
        q[~_finite4(q)] = (1.0, 0.0, 0.0, 0.0)
        q /= np.linalg.norm(q, axis=-1, keepdims=True)
        # M R M^T for every joint: the quaternion's vector part turned by M ...
        turned = np.stack((q[..., 0], q[..., 1], q[..., 3], -q[..., 2]), axis=-1)
        # ... but the root goes from the model's frame to the lab's, then the file's
        turned[:, 0] = quat.multiply(quat.multiply(self._lab_q, q[:, 0]), _FILE_TO_MODEL)
        return np.degrees(euler_yzx_q(turned))

    @property
    def _lab_q(self) -> np.ndarray:
        return quat.from_matrix(self.lab)


_FILE_TO_MODEL = quat.from_matrix(MODEL_TO_FILE.T)


def file_motion(animation: Animation) -> FileMotion:
    """The animation ready to write; refuses one with no frames; the gaps' one warning."""
    if animation.frames == 0:
        raise ArmsAnimationError(f"{animation.name}: the motion has no frames to write")
    good = _good(animation)
    bad = (~good).sum(axis=0)
    carried = [f"{LABELS[j]} {counted(int(n), 'frame')}" for j, n in enumerate(bad) if n]
    warnings = tuple(animation.warnings)
    if carried:
        warnings += (f"{', '.join(carried)}: left out by the fit, written as the last good "
                     "pose (these formats have no gaps)",)
    return FileMotion(animation, lab_to_file(animation.screen),
                      np.asarray(animation.offsets, float) @ MODEL_TO_FILE.T, warnings, good)


def _good(animation: Animation) -> np.ndarray:
    """``(frames, 15)``: fitted, and its articulation finite."""
    return _valid(animation) & _finite4(animation.articulations)


def _finite4(q: np.ndarray) -> np.ndarray:
    """All four components finite, written out: numpy's reductions over an axis of four
    cost several times more."""
    finite = np.isfinite(q)
    return finite[..., 0] & finite[..., 1] & finite[..., 2] & finite[..., 3]


def _valid(animation: Animation) -> np.ndarray:
    if animation.valid is None:
        return np.ones((animation.frames, len(NODES)), bool)
    return np.asarray(animation.valid, bool)


def euler_yzx_q(q: np.ndarray) -> np.ndarray:
    """``euler_yzx`` of unit quaternions' matrices, from the five entries it reads."""
    w, x, y, z = np.moveaxis(q, -1, 0)
    r00 = 1.0 - 2.0 * (y * y + z * z)
    r10 = 2.0 * (x * y + w * z)
    r20 = 2.0 * (x * z - w * y)
    r11 = 1.0 - 2.0 * (x * x + z * z)
    r12 = 2.0 * (y * z - w * x)
    return np.stack((np.arctan2(-r20, r00), np.arctan2(r10, np.hypot(r00, r20)),
                     np.arctan2(-r12, r11)), axis=-1)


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


def _continuous(angles: np.ndarray, previous: np.ndarray | None):
    """The outer angles (a, c) without 360-degree jumps from frame to frame (the same
    rotations): a heading that passes 180 goes on to 181, not back to -179."""
    outer = angles[..., ::2]
    if previous is not None:
        outer = np.unwrap(np.concatenate((previous[None], outer)), period=360.0, axis=0)[1:]
    else:
        outer = np.unwrap(outer, period=360.0, axis=0)
    angles[..., ::2] = outer
    return angles, outer[-1]


def _carry(values: np.ndarray, ok: np.ndarray, last: np.ndarray):
    """Each bad row of ``values`` as the last good one before it (``last`` before the block);
    the filled values and the last good row after the block."""
    if ok.all():
        return values, values[-1]
    index = np.where(ok, np.arange(len(ok)), -1)
    np.maximum.accumulate(index, out=index)
    filled = np.where((index >= 0)[:, None], values[np.maximum(index, 0)], last)
    return filled, filled[-1]
