"""Numbers to text fast: fixed-point fields assembled from digit tables with numpy.

Python's ``%`` formatting costs about half a microsecond a number, so 100,000
frames of 48 numbers would take seconds. Here each number becomes a 16-byte
slot (sign and up to seven whole digits, point, up to six decimals, the
separator) filled four bytes at a time from tables of digit groups; the bytes
a number does not use hold a pad byte, which one pass deletes. The text is what
``'%.{d}f' % value`` gives (but never ``-0``); a non-finite value is an empty
field. Writers call ``rows`` block by block, so memory stays a small multiple
of one block's text.
"""

from __future__ import annotations

import functools

import numpy as np

from ..errors import ArmsAnimationError

BLOCK = 8192  # rows per block the writers hand over: large enough for numpy
CELLS = 1 << 16  # numbers formatted at a time: each working array stays in the cache
MAX_DECIMALS = 6
LIMIT = 1e7  # whole parts have at most seven digits


PAD = b"\0"  # a byte no number's text holds: the unused bytes of a slot, deleted at the end


def _table(texts: list[bytes]) -> np.ndarray:
    return np.frombuffer(b"".join(texts), dtype="<u4")


@functools.cache
def _tables():
    """The digit tables, built on the first write (not at import: a third of a second)."""
    low, high = _whole_tables()
    point3 = _table([b".%03d" % i for i in range(1000)])
    digits3 = _table([b"%03d" % i + PAD for i in range(1000)])
    return low, high, point3, digits3


def _whole_tables():
    """The four bytes of the low and high whole digits, padded on the left with ``PAD``.

    Keyed by ``low + 10000 * (negative + 2 * has_high)`` and ``high + 1000 * negative``:
    without high digits the low word carries the sign (or, from 1000 up, the high
    word's last byte does: ``high[1000]``); with them the low word is zero-padded.
    """
    low = []
    for has_high in (0, 1):
        for negative in (0, 1):
            for value in range(10000):
                if has_high or (negative and value >= 1000):
                    low.append(b"%04d" % value)
                else:
                    low.append(((b"-" if negative else b"") + b"%d" % value).rjust(4, PAD))
    high = [((b"-" if negative else b"") + (b"%d" % value if value else b"")).rjust(4, PAD)
            for negative in (0, 1) for value in range(1000)]
    return _table(low), _table(high)


def _masks(places: np.ndarray, sep: bytes, end: bytes) -> tuple[np.ndarray, np.ndarray]:
    """Per column, the slot's bytes kept (AND) and its separator (OR), as two 64-bit words.

    A slot: whole digits and sign in bytes 0-7, the point in 8, decimals from 9,
    then the separator (byte 8 without decimals); bytes after it are dropped.
    """
    columns = len(places)
    keep = np.zeros((columns, 16), np.uint8)
    mark = np.zeros((columns, 16), np.uint8)
    stop = np.where(places > 0, 9 + places, 8)
    for column in range(columns):
        keep[column, :stop[column]] = 0xFF
        mark[column, stop[column]] = (end if column == columns - 1 else sep)[0]
    return keep.view(np.uint64), mark.view(np.uint64)


def rows(values: np.ndarray, decimals, sep: bytes = b"\t", end: bytes = b"\n") -> bytes:
    """Each row of ``values`` (rows, columns) as one line; ``decimals`` (0-6) per column.

    ``sep`` and ``end`` are one byte each (a tab, a space or a comma; a newline).
    Values must stay below ten million in magnitude (the writers' units do).
    A block is formatted a few thousand numbers at a time: the twenty-odd passes
    over its working arrays then run in the cache (1.5x faster at 105 columns).
    """
    values = np.asarray(values, dtype=float)
    columns = values.shape[1]
    places = np.broadcast_to(np.asarray(decimals, dtype=np.int64), (columns,))
    masks = _masks(places, sep, end)
    step = max(1, CELLS // max(columns, 1))
    return b"".join(_rows(values[start:start + step], places, masks)
                    for start in range(0, len(values), step))


def _rows(values: np.ndarray, places: np.ndarray, masks) -> bytes:
    _LOW, _HIGH, _POINT3, _DIGITS3 = _tables()
    count, columns = values.shape
    finite = np.isfinite(values)
    magnitude = np.abs(values)
    all_finite = bool(finite.all())
    if not all_finite:
        magnitude[~finite] = 0.0
    if magnitude.size and magnitude.max() >= LIMIT:
        raise ArmsAnimationError(f"a value of {magnitude.max():g} is too large to write "
                                 f"(the limit is {LIMIT:g})")
    scale = (10.0 ** places)
    product = magnitude * scale
    scaled = np.rint(product)
    # A product that lands on a half exactly may stand for a value just above or below it
    # (1.05 is 1.05000000000000004): those few rounded as printf does, from the exact value.
    half = np.abs(product - scaled) == 0.5
    if half.any():
        for i, j in np.argwhere(half):
            scaled[i, j] = float(f"{magnitude[i, j]:.{places[j]}f}".replace(".", ""))
    whole = np.floor(scaled / scale)  # exact: integers over a power of ten
    fraction = (scaled - whole * scale) * (10.0 ** (MAX_DECIMALS - places))
    negative = (values < 0) & (scaled > 0)
    slots = np.empty((count, columns, 4), dtype="<u4")
    sign_word = negative & (whole >= 1000.0)  # a four-digit negative's sign: high[1000]
    wide = np.nonzero((whole >= 10000.0).any(axis=0))[0]  # columns with five digits or more
    if len(wide):
        high = np.zeros(whole.shape, dtype=np.intp)
        high[:, wide] = np.floor(whole[:, wide] / 10000.0)
        low = (whole - high * 10000.0).astype(np.intp)
        has_high = high > 0
        sign_word &= ~has_high
        slots[..., 0] = _HIGH[np.where(has_high | sign_word, high + 1000 * negative, 0)]
        key = low + 10000 * (negative + 2 * has_high)
    else:
        slots[..., 0] = np.where(sign_word, _HIGH[1000], _HIGH[0])
        key = whole.astype(np.intp)
        np.add(key, 10000, out=key, where=negative)
    slots[..., 1] = _LOW[key]
    upper = np.floor(fraction / 1000.0)
    slots[..., 2] = _POINT3[upper.astype(np.intp)]
    slots[..., 3] = _DIGITS3[(fraction - upper * 1000.0).astype(np.intp)]
    words = slots.view(np.uint64)  # (count, columns, 2): a slot is two words
    keep, mark = masks
    words &= keep
    if not all_finite:
        words[~finite] = 0  # an empty field: the separator alone
    words |= mark
    return words.tobytes().translate(None, PAD)
