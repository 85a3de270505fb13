"""How much of the tree a recording measured: the line that keeps a thin fit from reading as a
good one.

A fit always gives all 15 joints, but where the markers made no joint centre
the tree only guesses it (from its neutral offsets); a small error over the
few joints that were measured says nothing about the others. So every fit
says how many of the 15 were measured and in how many frames, and one that
measured fewer than half warns, whatever its error.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .skeleton import LABELS

HALF = (len(LABELS) + 1) // 2  # 8 of 15: fewer is "fitted little"


@dataclass(frozen=True)
class Coverage:
    """Which of the 15 joints a recording measured, and in how many frames."""

    measured: tuple[str, ...]  # labels of the joints measured in at least one frame
    frames: dict[str, int]  # label -> frames with a measured centre (measured joints only)
    total_frames: int
    whole_frames: int  # frames in which every measured joint is measured

    @property
    def count(self) -> int:
        return len(self.measured)

    def headline(self) -> str:
        """``12 of the 15 joints measured (not guessed), all 12 in 300 of 315 frames``."""
        if not self.count:
            return f"none of the {len(LABELS)} joints measured"
        return (f"{self.count} of the {len(LABELS)} joints measured (not guessed), all"
                f" {self.count} in {self.whole_frames} of {self.total_frames} frames")

    def warning(self) -> str | None:
        """The warning of a fit that measured fewer than half of the joints, else None."""
        if self.count >= HALF:
            return None
        guessed = len(LABELS) - self.count
        return (f"only {self.count} of the {len(LABELS)} joints were measured"
                f" ({' '.join(self.measured) or 'none'}); the other {guessed} are the tree's"
                " guess, so the fitted frames and the RMSE describe those"
                f" {self.count} alone, not a whole fit (is this the right marker set?)")


def coverage(measured: np.ndarray) -> Coverage:
    """The coverage of measured joint centres ``(frames, 15, 3)`` (NaN where not measured)."""
    seen = np.isfinite(np.asarray(measured, dtype=float)).all(axis=2)
    frames = seen.sum(axis=0)
    some = frames > 0
    whole = int(np.count_nonzero(seen[:, some].all(axis=1))) if some.any() else 0
    return Coverage(tuple(label for label, n in zip(LABELS, frames, strict=True) if n),
                    {label: int(n) for label, n in zip(LABELS, frames, strict=True) if n},
                    int(len(seen)), whole)
