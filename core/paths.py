"""Checks on where output goes, made before any work so a typo costs nothing."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .errors import ArmsAnimationError


def check_output_path(path: str | os.PathLike, suffix: str = ".c3d") -> Path:
    """Refuse an output path whose directory is missing or not writable, or a wrong suffix."""
    target = Path(path)
    if target.suffix.lower() != suffix:
        raise ArmsAnimationError(f"{target}: the output file name must end in {suffix}")
    if target.is_dir():
        raise ArmsAnimationError(f"{target}: is a directory; give a file name ending in {suffix}")
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise ArmsAnimationError(f"{target}: the output directory {folder} does not exist")
    check_writable(folder, target)
    if target.exists() and not os.access(target, os.W_OK):
        raise ArmsAnimationError(f"{target}: the existing file is not writable")
    return target


def check_writable(folder: Path, target: str | os.PathLike) -> None:
    """Refuse a directory we cannot create files in; ``target`` is named in the message.

    A real probe: permission bits say nothing to root or on a read-only mount.
    """
    try:
        handle, probe = tempfile.mkstemp(prefix=".arms-animation-", dir=folder)
        os.close(handle)
        os.unlink(probe)
    except OSError as error:
        raise ArmsAnimationError(
            f"{target}: the output directory {folder} is not writable ({error.strerror})"
        ) from None


def check_output_dir(path: str | os.PathLike, *, option: str | None = None) -> Path:
    """``path`` (absolute) as a directory we may write into; it need not exist yet.

    Missing directories are made later, by whoever writes; here the nearest
    existing ancestor must be a directory we can create files in.
    """
    target = Path(path).expanduser().absolute()
    probe = target
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise ArmsAnimationError(f"{target}: {probe} is not a directory", option=option)
    try:
        check_writable(probe, target)
    except ArmsAnimationError as error:
        raise ArmsAnimationError(str(error), option=option) from None
    return target


def check_output_file(path: str | os.PathLike, suffixes: tuple[str, ...], *,
                      option: str | None = None) -> Path:
    """``path`` (absolute) as a file we may write, named with one of ``suffixes``.

    Its directory need not exist yet (see ``check_output_dir``).
    """
    target = Path(path).expanduser().absolute()
    if target.suffix.lower() not in suffixes:
        raise ArmsAnimationError(f"{target}: the file name must end in {' or '.join(suffixes)}",
                                 option=option)
    if target.is_dir():
        raise ArmsAnimationError(f"{target}: is a directory", option=option)
    check_output_dir(target.parent, option=option)
    if target.exists() and not os.access(target, os.W_OK):
        raise ArmsAnimationError(f"{target}: the existing file is not writable", option=option)
    return target
