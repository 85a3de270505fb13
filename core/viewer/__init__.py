"""An offline HTML viewer of any C3D file and its fit: one page, no server, no network.

:mod:`.scene` gathers what is drawn, :mod:`.plates` reads the force plates,
:mod:`.page` writes the page around the script and style kept beside them.
"""

from .page import build_page
from .plates import SUPPORTED_TYPES, ForcePlate
from .scene import Scene, scene_of

__all__ = ["ForcePlate", "SUPPORTED_TYPES", "Scene", "build_page", "scene_of"]
