"""Where output goes: one rule, checked before any work so a typo costs nothing.

The rule: an output file's folder must exist; an output folder may be created
(one level) only if its parent exists, so a typo never makes a tree of folders.
Every text or bytes output is written by ``write_atomic``: whole or not at all,
with the mode any ordinary file gets (``0666 & ~umask``), never a temporary left.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .errors import ArmsAnimationError


def check_output_path(path: str | os.PathLike, suffix: str = ".c3d", *,
                      option: str | None = None) -> Path:
    """Refuse an output path whose directory is missing or not writable, or a wrong suffix."""
    return check_output_file(path, (suffix,), option=option, absolute=False)


def check_output_file(path: str | os.PathLike, suffixes: tuple[str, ...], *,
                      option: str | None = None, absolute: bool = True) -> Path:
    """``path`` as a file we may write, named with one of ``suffixes``; its folder must exist."""
    target = Path(path).expanduser()
    if absolute:
        target = target.absolute()
    if target.suffix.lower() not in suffixes:
        raise ArmsAnimationError(f"{target}: the output file name must end in "
                                 f"{' or '.join(suffixes)}", option=option)
    if target.is_dir():
        raise ArmsAnimationError(f"{target}: is a directory; give a file name ending in "
                                 f"{suffixes[0]}", option=option)
    folder = target.parent if str(target.parent) else Path(".")
    _require_dir(folder, target, "the output directory", option)
    check_writable(folder, target, option=option)
    if target.exists() and not os.access(target, os.W_OK):
        raise ArmsAnimationError(f"{target}: the existing file is not writable", option=option)
    return target


def check_output_dir(path: str | os.PathLike, *, option: str | None = None) -> Path:
    """``path`` (absolute) as a folder we may write into: it exists, or its parent does.

    The folder itself is made later (``make_output_dir``), after the work.
    """
    target = Path(path).expanduser().absolute()
    if target.exists() and not target.is_dir():
        raise ArmsAnimationError(f"{target}: exists and is not a directory", option=option)
    existing = target if target.is_dir() else target.parent
    _require_dir(existing, target, "its parent directory", option)
    check_writable(existing, target, option=option)
    return target


def _require_dir(folder: Path, target: Path, role: str, option: str | None) -> None:
    if folder.exists() and not folder.is_dir():
        raise ArmsAnimationError(f"{target}: {role} {folder} is not a directory", option=option)
    if not folder.is_dir():
        raise ArmsAnimationError(f"{target}: {role} {folder} does not exist", option=option)


def make_output_dir(path: str | os.PathLike, *, option: str | None = None) -> Path:
    """The folder ``check_output_dir`` accepted, made if missing (never its parents)."""
    target = check_output_dir(path, option=option)
    try:
        target.mkdir(exist_ok=True)
    except OSError as error:
        raise ArmsAnimationError(f"{target}: cannot create the output directory "
                                 f"({error.strerror or error})", option=option) from None
    return target


def check_writable(folder: Path, target: str | os.PathLike, *,
                   option: str | None = None) -> None:
    """Refuse a directory we cannot create files in; ``target`` is named in the message.

    A real probe: permission bits say nothing to root or on a read-only mount.
    """
    try:
        handle, probe = tempfile.mkstemp(prefix=".arms-animation-", dir=folder)
        os.close(handle)
        os.unlink(probe)
    except OSError as error:
        raise ArmsAnimationError(
            f"{target}: the output directory {folder} is not writable ({error.strerror})",
            option=option) from None


def file_mode() -> int:
    """The mode a new ordinary file gets here: ``0666`` less the umask."""
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


def write_atomic(path: str | os.PathLike, data: str | bytes) -> Path:
    """``data`` into ``path`` whole or not at all (an existing file is never damaged).

    A temporary file beside the target, given the ordinary mode (``mkstemp``
    makes 0600, which nobody else in a shared folder could read), then renamed.
    Text is UTF-8 with the newlines as given.
    """
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    payload = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    temporary = None
    try:
        handle, temporary = tempfile.mkstemp(prefix=".arms_", suffix=".tmp", dir=folder)
        with os.fdopen(handle, "wb") as stream:
            stream.write(payload)
        os.chmod(temporary, file_mode())
        os.replace(temporary, target)
    except OSError as error:
        if temporary is not None:
            Path(temporary).unlink(missing_ok=True)
        if not folder.is_dir():
            raise ArmsAnimationError(f"{target}: the output directory {folder} does not "
                                     "exist") from None
        raise ArmsAnimationError(f"{target}: could not write ({error.strerror or error})") \
            from None
    return target
