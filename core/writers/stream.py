"""A file written from blocks, whole or not at all: long recordings never sit in memory twice.

The same rule as ``paths.write_atomic`` (a temporary file beside the target,
the ordinary mode, then a rename), fed block by block.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterable
from pathlib import Path

from ..errors import ArmsAnimationError
from ..paths import file_mode


def write_blocks(path: str | os.PathLike, blocks: Iterable[bytes]) -> Path:
    """Write each block of ``blocks`` in turn to ``path``; an existing file is never damaged."""
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    temporary = None
    try:
        handle, temporary = tempfile.mkstemp(prefix=".arms_", suffix=".tmp", dir=folder)
        with os.fdopen(handle, "wb") as stream:
            for block in blocks:
                stream.write(block)
        os.chmod(temporary, file_mode())
        os.replace(temporary, target)
        temporary = None
    except OSError as error:
        if not folder.is_dir():
            raise ArmsAnimationError(f"{target}: the output directory {folder} does not "
                                     "exist") from None
        raise ArmsAnimationError(f"{target}: could not write ({error.strerror or error})") \
            from None
    finally:
        if temporary is not None:
            Path(temporary).unlink(missing_ok=True)
    return target
