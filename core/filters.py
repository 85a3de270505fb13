"""Gap filling and the zero-lag Butterworth low-pass of gait labs, in numpy alone.

Blender ships numpy and not scipy, and the fit runs there too, so these are
written here and held against ``scipy.signal`` (``butter``, ``sosfiltfilt``) in
the tests. Both work along axis 0 (frames) of any array and leave NaN (a gap)
where they cannot do better.
"""

from __future__ import annotations

import numpy as np

from .errors import ArmsAnimationError

_BLOCK = 64  # samples per block of the recursion: a 64x64 product per block, few Python steps


def fill_gaps(values: np.ndarray, longest: int) -> tuple[np.ndarray, int]:
    """Interpolate (linearly) every gap of at most ``longest`` frames between two samples.

    Gaps at the start or end, and longer ones, stay NaN. Returns the filled copy
    and how many samples were filled.
    """
    values = np.array(values, dtype=float)
    if longest <= 0 or values.shape[0] < 3:
        return values, 0
    flat = values.reshape(values.shape[0], -1)
    frames = np.arange(flat.shape[0])
    filled = 0
    for column in flat.T:  # columns (joint coordinates), never frames
        missing = np.isnan(column)
        if not missing.any() or missing.all():
            continue
        known = np.flatnonzero(~missing)
        # the length of the gap each missing frame lies in: next known minus previous known - 1
        after = np.searchsorted(known, frames)
        inside = missing & (after > 0) & (after < len(known))
        span = np.zeros(len(column), dtype=int)
        span[inside] = known[after[inside]] - known[after[inside] - 1] - 1
        chosen = inside & (span <= longest)
        column[chosen] = np.interp(frames[chosen], known, column[known])
        filled += int(chosen.sum())
    return values, filled


def butterworth(cutoff: float, rate: float, order: int = 4) -> np.ndarray:
    """A digital low-pass Butterworth as second-order sections ``(order // 2, 6)``.

    The analogue prototype's poles, pre-warped so the -3 dB point lands on
    ``cutoff`` (Hz), mapped by the bilinear transform (as ``scipy.signal.butter``
    does); each section has unit gain at 0 Hz.
    """
    if not (np.isfinite(cutoff) and 0 < cutoff < rate / 2):
        raise ArmsAnimationError(
            f"low-pass cut-off {cutoff:g} Hz must lie between 0 and half the frame rate "
            f"({rate / 2:g} Hz)", option="lowpass")
    if order < 2 or order % 2:
        raise ArmsAnimationError(f"filter order {order} must be even", option="lowpass")
    warped = 2.0 * rate * np.tan(np.pi * cutoff / rate)
    k = np.arange(1, order // 2 + 1)
    analogue = warped * np.exp(1j * np.pi * (2 * k + order - 1) / (2 * order))  # upper half
    pole = (2.0 * rate + analogue) / (2.0 * rate - analogue)
    a = np.stack((np.ones(len(k)), -2.0 * pole.real, np.abs(pole) ** 2), axis=1)
    gain = a.sum(axis=1) / 4.0  # b = gain (1, 2, 1): unit gain at 0 Hz
    return np.concatenate((gain[:, None] * np.array([1.0, 2.0, 1.0]), a), axis=1)


def lowpass(values: np.ndarray, cutoff: float, rate: float, order: int = 4) -> np.ndarray:
    """Zero-lag Butterworth (forward, then backward), each run between gaps on its own.

    The edges are padded as ``scipy.signal.sosfiltfilt`` pads them (an odd
    reflection of 3 x (2 x sections + 1) samples, less on a shorter run) and each
    pass starts from the filter's steady state at the first sample, so a
    recording does not swing at its ends.
    """
    sos = butterworth(cutoff, rate, order)
    values = np.array(values, dtype=float)
    flat = values.reshape(values.shape[0], -1)
    finite = np.isfinite(flat)
    groups: dict[bytes, list[int]] = {}  # columns with the same gaps go together
    for c, packed in enumerate(np.packbits(finite, axis=0).T):
        groups.setdefault(packed.tobytes(), []).append(c)
    for columns in groups.values():
        edges = np.flatnonzero(np.diff(np.concatenate(([0], finite[:, columns[0]], [0]))))
        for start, stop in zip(edges[::2], edges[1::2], strict=True):
            if stop - start > 1:
                flat[start:stop, columns] = _filtfilt(sos, flat[start:stop, columns])
    return values


def _filtfilt(sos: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``sosfiltfilt`` of ``(n, channels)``: odd padding, steady-state start, two passes."""
    pad = min(3 * (2 * len(sos) + 1), len(x) - 1)
    ext = np.concatenate((2 * x[0] - x[pad:0:-1], x, 2 * x[-1] - x[-2 : -pad - 2 : -1]))
    zi = _steady_state(sos)
    y = _sosfilt(sos, ext, zi[:, :, None] * ext[0])
    y = _sosfilt(sos, y[::-1], zi[:, :, None] * y[-1])[::-1]
    return y[pad : len(y) - pad]


def _steady_state(sos: np.ndarray) -> np.ndarray:
    """Each section's state ``(sections, 2)`` after a long unit step (``sosfilt_zi``)."""
    zi = np.empty((len(sos), 2))
    scale = 1.0
    for s, (b0, b1, b2, _, a1, a2) in enumerate(sos):
        # (I - A) z = B for A = [[-a1, 1], [-a2, 0]], B = (b1 - a1 b0, b2 - a2 b0)
        u, v = b1 - a1 * b0, b2 - a2 * b0
        z0 = (u + v) / (1.0 + a1 + a2)
        zi[s] = scale * np.array([z0, v - a2 * z0])
        scale *= (b0 + b1 + b2) / (1.0 + a1 + a2)
    return zi


def _sosfilt(sos: np.ndarray, x: np.ndarray, zi: np.ndarray) -> np.ndarray:
    """Run the sections over ``(n, channels)`` from states ``zi`` ``(sections, 2, channels)``.

    Each section is the state-space recursion ``z' = A z + B x``, ``y = C z + D x``,
    computed a block of samples at a time: within a block the output is a
    matrix product (the impulse response's Toeplitz matrix on the input, plus
    the state's free response), so Python steps once per block, not per sample.
    """
    y = x
    for s, (b0, b1, b2, _, a1, a2) in enumerate(sos):
        A = np.array([[-a1, 1.0], [-a2, 0.0]])
        B = np.array([b1 - a1 * b0, b2 - a2 * b0])
        n = min(_BLOCK, len(y))
        powers = [np.eye(2)]
        for _ in range(n):
            powers.append(A @ powers[-1])
        free = np.array([p[0] for p in powers[:n]])  # C A^i: (n, 2)
        impulse = np.concatenate(([b0], [free[i - 1] @ B for i in range(1, n)]))
        toeplitz = np.tril(impulse[np.subtract.outer(np.arange(n), np.arange(n)).clip(0)])
        carry = np.stack([powers[n - 1 - k] @ B for k in range(n)], axis=1)  # (2, n)
        z = zi[s]
        out = np.empty_like(y)
        for start in range(0, len(y), n):
            block = y[start : start + n]
            m = len(block)
            if m < n:  # the last, shorter block: the same matrices cut to size
                out[start:] = toeplitz[:m, :m] @ block + free[:m] @ z
                break
            out[start : start + n] = toeplitz @ block + free @ z
            z = powers[n] @ z + carry @ block
        y = out
    return y
