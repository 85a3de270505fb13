"""Blender's harmless GPU noise kept out of the user's terminal.

A headless render (no display, an EGL context) makes Blender's C code print
``EGL Error (0x3009): EGL_BAD_MATCH ...`` three times on the first render: it
tries surface types the offscreen context does not offer, then renders fine.
Those lines read as failures. Around a render, file descriptor 2 goes through
a pipe; a thread drops the lines known to be that noise and passes every
other line on, in order, as it comes.
"""

from __future__ import annotations

import os
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager

NOISE = (b"EGL Error (0x3009): EGL_BAD_MATCH",)  # the start of each line dropped


@contextmanager
def without_gpu_noise(noise: tuple[bytes, ...] = NOISE) -> Iterator[None]:
    """Filter the process's stderr (C code included) while the block runs."""
    try:
        sys.stderr.flush()
        saved = os.dup(2)
        read, write = os.pipe()
    except (OSError, ValueError):  # no usable stderr (a GUI without a console): nothing to do
        yield
        return
    os.dup2(write, 2)
    os.close(write)
    thread = threading.Thread(target=_pass_on, args=(read, saved, noise), daemon=True)
    thread.start()
    try:
        yield
    finally:
        try:
            sys.stderr.flush()
        except (OSError, ValueError):
            pass
        os.dup2(saved, 2)  # the pipe's last writer closes: the thread reads to its end
        thread.join()
        os.close(read)
        os.close(saved)


def _pass_on(read: int, out: int, noise: tuple[bytes, ...]) -> None:
    pending = b""
    while chunk := os.read(read, 65536):
        pending += chunk
        *lines, pending = pending.split(b"\n")
        _write(out, [line + b"\n" for line in lines if not line.startswith(noise)])
    if pending and not pending.startswith(noise):
        _write(out, [pending])


def _write(out: int, lines: list[bytes]) -> None:
    for line in lines:
        try:
            while line:
                line = line[os.write(out, line):]
        except OSError:  # stderr itself gone: nothing more can be said there
            return
