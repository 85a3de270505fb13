"""What a take did not measure, shown as such: held poses marked on the timeline, and the
frames where the whole body is out of view trimmed from the scene's range on request.

Keys must be numbers, so a joint the fit left out in a frame holds its pose
from the nearest frame (``keying``); a timeline marker says where that starts
(``held: LEJC LWJC``, or ``out of view`` when nothing at all was measured)
and where the measurement resumes. Joints the recording never measured are
not drawn at all (``figure.build_figure``'s ``leave_out``), so they are not
named here.
"""

from __future__ import annotations

import bpy
import numpy as np

from ..core.pipeline import Animation
from ..core.skeleton import LABELS
from .keying import set_scene_timing

MARKER_PREFIX = "Arms Animation"  # timeline markers this add-on made start with it
MAX_MARKERS = 60  # a file whose markers drop in and out every few frames: the first ones
SHORTEST = 3  # frames: a change of what is held shorter than this is not marked


def held_masks(animation: Animation) -> tuple[np.ndarray, np.ndarray]:
    """(F, 15) joints held in each frame (left out there, measured elsewhere) and (F,) frames
    where no joint at all was measured."""
    if animation.valid is None:
        none = np.zeros((animation.frames, 15), dtype=bool)
        return none, none[:, 0]
    valid = np.asarray(animation.valid, dtype=bool)
    measured = valid.any(axis=0)
    return ~valid & measured, ~valid.any(axis=1)


def mark_held(scene: bpy.types.Scene, model: bpy.types.Object, animation: Animation) -> int:
    """Timeline markers where what is held changes (stretches of ``SHORTEST`` frames or more);
    returns how many were made."""
    held, out = held_masks(animation)
    change = np.any(held[1:] != held[:-1], axis=1) | (out[1:] != out[:-1])
    starts = [0, *(np.flatnonzero(change) + 1).tolist()]  # runs of one state, in numpy
    ends = [*starts[1:], len(out)]
    take = model.name.split(": ", 1)[-1]
    made, previous = 0, ""
    for start, end in zip(starts, ends, strict=True):
        words = _words(held[start], bool(out[start]))
        if words == previous or (end - start < SHORTEST and start) or made >= MAX_MARKERS:
            continue
        scene.timeline_markers.new(f"{MARKER_PREFIX}: {take}: {words or 'measured'}",
                                   frame=animation.first_frame + start)
        made += 1
        previous = words
    return made


def _words(row: np.ndarray, gone: bool) -> str:
    if gone:
        return "out of view"
    return "held " + " ".join(np.array(LABELS)[row]) if row.any() else ""


def trim(scene: bpy.types.Scene, animation: Animation) -> tuple[int, int] | None:
    """The scene's range cut to the frames from the first to the last where any joint was
    measured; returns it, or None (nothing to cut, or nothing measured at all)."""
    _, out = held_masks(animation)
    if out.all() or not (out[0] or out[-1]):
        return None
    seen = np.flatnonzero(~out)
    first, last = animation.first_frame + int(seen[0]), animation.first_frame + int(seen[-1])
    set_scene_timing(scene, animation.fps, last - first + 1, first)
    scene.frame_set(first)
    return first, last
