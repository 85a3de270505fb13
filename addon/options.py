"""The render options every front end offers (panel, render script, ``arms-animation render``).

Plain data, no ``bpy``: the command line parses its options before Blender loads.
"""

from __future__ import annotations

ENGINES = ("WORKBENCH", "CYCLES", "EEVEE")
# Directions from the figure to the camera (the model faces +Y, its right is +X).
VIEWS = {
    "front": (0.0, 1.0, 0.12),
    "side": (1.0, 0.12, 0.1),  # from the right, a little in front: both arms show
    "three-quarter": (1.0, 0.9, 0.35),
    "top": (0.0, 0.0, 1.0),  # the figure's front at the top of the image
}
DEFAULT_VIEW = "three-quarter"


def enum_id(word: str) -> str:
    """A word's Blender enum identifier, the add-on's one convention: upper case, ``_`` for
    ``-`` (``three-quarter`` -> ``THREE_QUARTER``, ``plug-in-gait`` -> ``PLUG_IN_GAIT``)."""
    return word.upper().replace("-", "_")


def view_word(name: str) -> str:
    """A view's word (``three-quarter``) from itself or from its identifier (``THREE_QUARTER``)."""
    return name.strip().lower().replace("_", "-")


RESOLUTION = (640, 480)  # the quick preview's and the render script's default
# Video containers by file extension (Blender's ffmpeg format ids); the codec is H.264.
CONTAINERS = {".mp4": "MPEG4", ".mkv": "MKV", ".avi": "AVI"}
