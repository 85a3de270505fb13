"""C3D: the format (header, parameter section, processor types), reading and writing.

Every quirk of the format, and every trap of ezc3d (the writer), is owned by
one module here, so nothing else in the project has to know them.
"""

from .writer import write_c3d

__all__ = ["write_c3d"]
