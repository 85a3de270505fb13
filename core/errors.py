"""The one error type users see: a message that names what is wrong and where."""

from __future__ import annotations


class ArmsAnimationError(Exception):
    """Bad input (a file, a joint, a key, a value); shown as one line, no traceback.

    ``option`` names, in the core's own words (``"clamp"``, ``"stature"``,
    ``"fps"``, ``"frames"`` ...), the setting that would change the outcome or
    that held the bad value. The core never names a command-line flag or a
    Blender control: each front end turns ``option`` into its own hint.
    """

    def __init__(self, message: str, *, option: str | None = None) -> None:
        super().__init__(message)
        self.option = option
