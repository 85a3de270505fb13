"""Numbers to text fast: fixed-point fields assembled from digit tables with numpy.

Python's ``%`` formatting costs about half a microsecond a number, so 100,000
frames of 48 numbers would take seconds. Here each number becomes a 16-byte
slot (sign and up to seven whole digits, point, up to six decimals, the
separator) filled four bytes at a time from tables of digit groups; a mask,
also from a table, then keeps each slot's used bytes. The text is what
``'%.{d}f' % value`` gives (but never ``-0``); a non-finite value is an empty
field. Writers call ``rows`` block by block, so memory stays a small multiple
of one block's text.
"""

from __future__ import annotations

import functools

import numpy as np

from ..errors import ArmsAnimationError

BLOCK = 8192  # rows per block: large enough for numpy, small enough for the cache
MAX_DECIMALS = 6
LIMIT = 1e7  # whole parts have at most seven digits


def _table(texts: list[bytes]) -> np.ndarray:
    return np.frombuffer(b"".join(texts), dtype="<u4")


@functools.cache
def _tables():
    """The digit tables, built on the first write (not at import: a third of a second)."""
    low, low_start, high, high_start = _whole_tables()
    point3 = _table([b".%03d" % i for i in range(1000)])
    digits3 = _table([b"%03d " % i for i in range(1000)])
    # the bytes kept of a slot, keyed by ``start * 16 + stop`` (the separator's byte)
    keep = np.array([[start <= i <= stop for i in range(16)] for start in range(17)
                     for stop in range(16)], dtype=bool).view(np.complex128)[:, 0]
    return low, low_start, high, high_start, point3, digits3, keep


def _whole_tables():
    """The four bytes of the low and high whole digits, and where the number starts.

    Keyed by ``low + 10000 * (negative + 2 * has_high)`` and ``high + 1000 * negative``:
    without high digits the low word carries the sign (or, from 1000 up, the high
    word's last byte does); with them the low word is zero-padded.
    """
    low, low_start = [], []
    for has_high in (0, 1):
        for negative in (0, 1):
            for value in range(10000):
                if has_high:
                    text = b"%04d" % value
                elif negative and value >= 1000:
                    text = b"%04d" % value
                else:
                    text = ((b"-" if negative else b"") + b"%d" % value).rjust(4)
                low.append(text)
                used = len(text.lstrip())
                low_start.append(8 - used - (1 if negative and value >= 1000 else 0))
    high, high_start = [], []
    for negative in (0, 1):
        for value in range(1000):
            text = ((b"-" if negative else b"") + (b"%d" % value if value else b"")).rjust(4)
            high.append(text)
            high_start.append(4 - len(text.lstrip()))
    return (_table(low), np.array(low_start, dtype=np.int64), _table(high),
            np.array(high_start, dtype=np.int64))


def rows(values: np.ndarray, decimals, sep: bytes = b"\t", end: bytes = b"\n") -> bytes:
    """Each row of ``values`` (rows, columns) as one line; ``decimals`` (0-6) per column.

    ``sep`` and ``end`` are one byte each (a tab, a space or a comma; a newline).
    Values must stay below ten million in magnitude (the writers' units do).
    """
    _LOW, _LOW_START, _HIGH, _HIGH_START, _POINT3, _DIGITS3, _KEEP = _tables()
    values = np.asarray(values, dtype=float)
    count, columns = values.shape
    places = np.broadcast_to(np.asarray(decimals, dtype=np.int64), (columns,))
    finite = np.isfinite(values)
    magnitude = np.abs(np.where(finite, values, 0.0))
    if magnitude.size and magnitude.max() >= LIMIT:
        raise ArmsAnimationError(f"a value of {magnitude.max():g} is too large to write "
                                 f"(the limit is {LIMIT:g})")
    scale = (10.0 ** places)
    product = magnitude * scale
    scaled = np.rint(product)
    # A product that lands on a half exactly may stand for a value just above or below it
    # (1.05 is 1.05000000000000004): those few rounded as printf does, from the exact value.
    for i, j in np.argwhere(product - np.floor(product) == 0.5):
        scaled[i, j] = float(f"{magnitude[i, j]:.{places[j]}f}".replace(".", ""))
    whole = np.floor(scaled / scale)  # exact: integers over a power of ten
    fraction = (scaled - whole * scale) * (10.0 ** (MAX_DECIMALS - places))
    negative = ((values < 0) & (scaled > 0)).astype(np.intp)
    slots = np.empty((count, columns, 4), dtype="<u4")
    slots[..., 0] = _HIGH[1000]  # "   -": a four-digit negative's sign; else not shown
    wide = np.nonzero((whole >= 10000.0).any(axis=0))[0]  # columns with five digits or more
    if len(wide):
        high = np.zeros(whole.shape, dtype=np.intp)
        high[:, wide] = np.floor(whole[:, wide] / 10000.0)
        low = (whole - high * 10000.0).astype(np.intp)
        has_high = high > 0
        slots[:, wide, 0] = _HIGH[(high + 1000 * negative)[:, wide]]
        key = low + 10000 * (negative + 2 * has_high)
    else:
        key = whole.astype(np.intp) + 10000 * negative
    slots[..., 1] = _LOW[key]
    start = _LOW_START[key]
    if len(wide) and has_high.any():
        start[has_high] = _HIGH_START[(high + 1000 * negative)[has_high]]
    upper = np.floor(fraction / 1000.0)
    slots[..., 2] = _POINT3[upper.astype(np.intp)]
    slots[..., 3] = _DIGITS3[(fraction - upper * 1000.0).astype(np.intp)]
    chars = slots.view(np.uint8).reshape(count, columns, 16)
    stop = np.where(places > 0, 9 + places, 8)  # the separator's byte in the slot
    for column in range(columns):
        chars[:, column, stop[column]] = sep[0]
    chars[:, -1, stop[-1]] = end[0]  # the last separator of each line is the line end
    start[~finite] = 16  # an empty field: the separator alone
    start = np.minimum(start, stop)
    keep = _KEEP[start * 16 + stop].view(bool).reshape(count, columns, 16)
    return chars[keep].tobytes()
