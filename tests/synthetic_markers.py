"""Markers stuck on the segments of a generated motion: recordings whose joint centres are known.

A marker is a point fixed in a segment's frame: the segment of a node turns
with that node's global rotation and sits at that node's position (the pelvis
is ``back``'s, the thigh ``left_hip``'s, the shank ``left_knee``'s ...).
"""

from __future__ import annotations

import numpy as np

from arms_animation.core import quaternion as quat
from arms_animation.core.model import evaluate
from arms_animation.core.pipeline import build
from arms_animation.core.skeleton import INDEX

# A star arc of the left hip (flexion, abduction, rotation in turn), the pelvis tilting
# slowly, the knee bending: the kind of functional trial the hip's SCoRE calibration asks.
STAR_ARC = """
name = "star arc"
fps = 50
frames = 200
[joints.back]
keys = [ { frame = 1, flexion = 0 }, { frame = 200, flexion = 20, abduction = 10 } ]
[joints.left_hip]
keys = [
  { frame = 1, flexion = 0 },
  { frame = 25, flexion = 40 },
  { frame = 50, flexion = 0, abduction = 30 },
  { frame = 75, flexion = -15 },
  { frame = 100, abduction = -10, rotation = 20 },
  { frame = 125, flexion = 30, abduction = 20, rotation = -20 },
  { frame = 200, flexion = 0 },
]
[joints.left_knee]
keys = [ { frame = 1, flexion = 0 }, { frame = 100, flexion = 50 }, { frame = 200, flexion = 5 } ]
"""


def generated(tmp_path, text: str = STAR_ARC):
    """The built animation of a motion file's text: (positions, global turns, animation)."""
    path = tmp_path / "motion.toml"
    path.write_text(text)
    animation = build(path)
    places, turns = evaluate(animation.articulations, animation.offsets, animation.root)
    return places, turns, animation


def on_segment(places: np.ndarray, turns: np.ndarray, node: str, local) -> np.ndarray:
    """Markers ``local`` (k, 3) metres fixed in ``node``'s segment: (frames, k, 3) in the lab."""
    local = np.asarray(local, dtype=float)
    frames = len(places)
    turn = np.broadcast_to(turns[:, INDEX[node], None], (frames, len(local), 4))
    return quat.rotate(turn, np.broadcast_to(local, (frames, *local.shape))) + places[
        :, INDEX[node], None]
