"""Markers stuck on the segments of a generated motion: recordings whose joint centres are known.

A marker is a point fixed in a segment's frame: the segment of a node turns
with that node's global rotation and sits at that node's position (the pelvis
is ``back``'s, the thigh ``left_hip``'s, the shank ``left_knee``'s ...).
"""

from __future__ import annotations

import ezc3d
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


def write_labelled(path, points: np.ndarray, fps: float, labels, up: str = "+Z") -> None:
    """Write ``points`` (frames, n, 3) metres as another system's C3D, through ezc3d: labels
    longer than our writer's 16 characters ("Skeleton_LShoulder1"), millimetres, NaN gaps
    (ezc3d marks them invalid), ``up`` as POINT:Y_SCREEN."""
    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [float(fps)]
    c3d["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = list(labels)
    c3d.add_parameter("POINT", "X_SCREEN", ["+X"])
    c3d.add_parameter("POINT", "Y_SCREEN", [up])
    data = np.ones((4, points.shape[1], points.shape[0]))
    data[:3] = np.transpose(points * 1000.0, (2, 1, 0))
    c3d["data"]["points"] = data
    c3d.write(str(path))
