"""The one error type users see: a message that names what is wrong and where."""


class ArmsAnimationError(Exception):
    """Bad input (a file, a joint, a key, a value); shown as one line, no traceback."""
