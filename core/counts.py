"""A count and its noun as a person writes it: "1 frame", "2 frames"."""

from __future__ import annotations


def counted(number: int, noun: str, plural: str | None = None) -> str:
    """``number`` and ``noun``, the noun plural unless the number is one."""
    return f"{number} {noun if number == 1 else plural or noun + 's'}"
