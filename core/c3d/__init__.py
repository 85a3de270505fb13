"""C3D: the format (header, parameter section, processor types), reading and writing.

The format is decoded once, in :mod:`.format`; :mod:`.reader` turns it into a
:class:`Recording`; :mod:`.ezc3d_traps` has ezc3d (the writer) write the header
and parameters and owns its traps; :mod:`.writer` checks the input, writes the
data block and makes the write atomic. The
writer is imported on first use, so reading (``info``) stays light.
"""

from .reader import Recording, read_c3d

__all__ = ["Recording", "read_c3d", "write_c3d"]


def __getattr__(name: str):
    if name == "write_c3d":
        from .writer import write_c3d

        return write_c3d
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
