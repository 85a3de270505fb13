"""C3D: the format (header, parameter section, processor types), reading and writing.

The format is decoded once, in :mod:`.format`; :mod:`.reader` turns it into a
:class:`Recording`; :mod:`.writer` owns the traps of ezc3d, the writer.
"""

from .reader import Recording, read_c3d
from .writer import write_c3d

__all__ = ["Recording", "read_c3d", "write_c3d"]
