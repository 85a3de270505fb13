"""Numbers to text fast: fixed-point fields assembled from digit tables with numpy.

Python's ``%`` formatting costs about half a microsecond a number, so 100,000
frames of 48 numbers would take seconds. Here each number becomes a 16-byte
slot, two 64-bit words read from tables: the sign and whole digits
right-aligned in the first, the point, the decimals and the separator in the
second. The bytes a number does not use hold a pad byte, which one numpy pass
deletes (``bytes.translate`` is as fast but holds Python's lock, and the
writers print on every core). The text is what ``'%.{d}f' % value`` gives (but
never ``-0``); a non-finite value is an empty field. Writers print block by
block, so memory stays a small multiple of one block's text.
"""

from __future__ import annotations

import functools
import queue
from dataclasses import dataclass

import numpy as np

from ..errors import ArmsAnimationError

BLOCK = 8192  # rows per block the writers hand over: large enough for numpy
CELLS = 1 << 16  # numbers formatted at a time: each working array stays in the cache
MAX_DECIMALS = 6
LIMIT = 1e7  # whole parts have at most seven digits
PAD = b"\0"  # a byte no number's text holds: the unused bytes of a slot, deleted at the end


@dataclass(frozen=True)
class _Tables:
    """Little-endian words of text keyed by the digits they spell (``PAD`` where unused)."""

    whole: np.ndarray  # u8, w + 10000 * negative (w < 10000): the sign and w, right-aligned
    high: np.ndarray  # u8, h + 1000 * negative (0 < h < 1000): bytes 0-3, right-aligned
    low: np.ndarray  # u8, w < 10000: four zero-padded digits in bytes 4-7
    point: dict[int, np.ndarray]  # decimals 1-4 -> u8, f < 10**d: "." and d digits
    tail: dict[int, np.ndarray]  # 1-3 -> u8, f < 10**k: k digits in bytes 4-6


def _words(texts: list[bytes], width: int = 8) -> np.ndarray:
    return np.frombuffer(b"".join(t.ljust(width, PAD) for t in texts), dtype="<u8")


@functools.cache
def _tables() -> _Tables:
    """Built on the first write, not at import."""
    whole = [((b"-" if negative else b"") + b"%d" % w).rjust(8, PAD)
             for negative in (0, 1) for w in range(10000)]
    high = [((b"-" if negative else b"") + b"%d" % h).rjust(4, PAD) if h else b""
            for negative in (0, 1) for h in range(1000)]
    low = [PAD * 4 + b"%04d" % w for w in range(10000)]
    point = {d: _words([b".%0*d" % (d, f) for f in range(10 ** d)]) for d in range(1, 5)}
    tail = {k: _words([PAD * 4 + b"%0*d" % (k, f) for f in range(10 ** k)]) for k in (1, 2, 3)}
    return _Tables(_words(whole), _words(high), _words(low), point, tail)


def rows(values: np.ndarray, decimals, sep: bytes = b"\t", end: bytes = b"\n") -> bytes:
    """Each row of ``values`` (rows, columns) as one line; ``decimals`` (0-6) per column.

    ``sep`` and ``end`` are one byte each (a tab, a space or a comma; a newline).
    Values must stay below ten million in magnitude (the writers' units do).
    """
    return b"".join(pieces(values, decimals, sep, end))


def pieces(values: np.ndarray, decimals, sep: bytes = b"\t", end: bytes = b"\n"
           ) -> list[bytes]:
    """``rows`` as the pieces a writer writes one after the other, some ten thousand
    numbers each: every working array stays in the cache, and no copy of the whole
    block's text is made to join them."""
    values = np.asarray(values, dtype=float)
    columns = values.shape[1]
    places = np.broadcast_to(np.asarray(decimals, dtype=np.int64), (columns,))
    layout = _Layout.of(places, sep, end)
    step = max(1, CELLS // max(columns, 1))
    return [_rows(values[start:start + step], layout) for start in range(0, len(values), step)]


class Tables:
    """Blocks of rows to print, ``columns`` wide, each table reused once printed.

    Fresh memory costs the system a page fault every 4 KB: more, on a long
    export, than filling the table. A table is taken by the thread that fills
    it and given back by the one that prints it, so as many exist as are in
    flight at once.
    """

    def __init__(self, columns: int) -> None:
        self.columns = columns
        self._free: queue.SimpleQueue = queue.SimpleQueue()

    def take(self, rows: int) -> np.ndarray:
        """A table of ``rows`` (at most ``BLOCK``) rows, its values unset."""
        try:
            whole = self._free.get_nowait()
        except queue.Empty:
            whole = np.empty((BLOCK, self.columns))
        return whole[:rows]

    def pieces(self, values: np.ndarray, decimals, sep: bytes = b"\t") -> list[bytes]:
        """``pieces`` of a table this gave, which it then takes back."""
        out = pieces(values, decimals, sep)
        if values.base is not None and values.base.shape == (BLOCK, self.columns):
            self._free.put(values.base)
        return out


@dataclass(frozen=True)
class _Layout:
    """Per column: its decimals, its power of ten, its separator's bit in the second word;
    the runs of neighbouring columns with the same decimals."""

    places: np.ndarray
    scale: np.ndarray
    mark: np.ndarray  # u8
    runs: tuple[tuple[slice, int], ...]

    @staticmethod
    def of(places: np.ndarray, sep: bytes, end: bytes) -> _Layout:
        columns = len(places)
        if columns and (places.min() < 0 or places.max() > MAX_DECIMALS):
            raise ValueError(f"decimals must be 0 to {MAX_DECIMALS}")
        byte = np.full(columns, sep[0], np.uint64)
        byte[-1:] = end[0]
        at = np.where(places > 0, places + 1, 0).astype(np.uint64)
        runs, start = [], 0
        for column in range(1, columns + 1):
            if column == columns or places[column] != places[start]:
                runs.append((slice(start, column), int(places[start])))
                start = column
        return _Layout(places, 10.0 ** places, byte << (np.uint64(8) * at), tuple(runs))


def _rows(values: np.ndarray, layout: _Layout) -> bytes:
    t = _tables()
    finite = np.isfinite(values)
    all_finite = bool(finite.all())
    magnitude = np.abs(values)
    if not all_finite:
        magnitude[~finite] = 0.0
    if magnitude.size and magnitude.max() >= LIMIT:
        raise ArmsAnimationError(f"a value of {magnitude.max():g} is too large to write "
                                 f"(the limit is {LIMIT:g})")
    product = magnitude * layout.scale
    scaled = np.rint(product)
    # A product that lands on a half exactly may stand for a value just above or below it
    # (1.05 is 1.05000000000000004): those few rounded as printf does, from the exact value.
    np.subtract(product, scaled, out=product)
    np.abs(product, out=product)
    half = product == 0.5
    if half.any():
        for i, j in np.argwhere(half):
            scaled[i, j] = float(f"{magnitude[i, j]:.{layout.places[j]}f}".replace(".", ""))
    whole = np.divide(scaled, layout.scale, out=product)
    np.floor(whole, out=whole)  # exact: integers over a power of ten
    negative = (values < 0) & (scaled > 0)
    slots = np.empty(values.shape + (2,), dtype=np.uint64)
    key = whole.astype(np.intp)
    key += negative * 10000
    slots[..., 0] = t.whole.take(key, mode="clip")
    wide = np.nonzero(whole.max(axis=0) >= 10000.0)[0]  # columns with five digits or more
    if len(wide):
        slots[:, wide, 0] = _wide(whole[:, wide], negative[:, wide], t)
    for span, d in layout.runs:
        slots[:, span, 1] = _decimals(scaled[:, span], whole[:, span], d, t)
    slots[..., 1] |= layout.mark
    if not all_finite:
        slots[~finite] = (0, 0)
        slots[..., 1] |= layout.mark  # an empty field: the separator alone

    flat = slots.view(np.uint8).reshape(-1)
    return flat[flat != PAD[0]].tobytes()  # numpy lets go of the lock: bytes.translate does not


def _wide(whole: np.ndarray, negative: np.ndarray, t: _Tables) -> np.ndarray:
    """The first word of whole parts that may reach ten thousand (to ten million)."""
    high = np.floor(whole / 10000.0)
    low = (whole - high * 10000.0).astype(np.intp)
    has_high = high > 0
    big = t.high.take((high + 1000.0 * negative).astype(np.intp), mode="clip") | t.low[low]
    return np.where(has_high, big, t.whole.take(low + 10000 * negative, mode="clip"))


def _decimals(scaled: np.ndarray, whole: np.ndarray, d: int, t: _Tables) -> np.ndarray:
    """The second word without its separator: the point and ``d`` decimals (none at 0)."""
    if d == 0:
        return np.zeros(scaled.shape, np.uint64)
    fraction = (scaled - whole * 10.0 ** d).astype(np.intp)
    if d <= 4:
        return t.point[d][fraction]
    first, rest = np.divmod(fraction, 10 ** (d - 3))
    return t.point[3][first] | t.tail[d - 3][rest]
