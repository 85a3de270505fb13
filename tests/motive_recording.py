"""A synthetic OptiTrack/Motive recording: the baseline set's labels on a generated motion.

Markers are placed where the docs (docs/marker-sets.md, "OptiTrack/Motive")
say the set's placement rules assume them: the four waist markers so that
``back`` is halfway between their front and back pairs, the knee, ankle and
elbow markers 50, 40 and 40 mm lateral of the joint, the two wrist markers
straddling the wrist. The joint centres of the generated motion are the truth.
"""

from __future__ import annotations

import numpy as np
from synthetic_markers import generated, on_segment, write_labelled

# Both hips and both shoulders through several planes, the knees and elbows bending, the
# trunk turning: enough motion for the functional centres, as a range-of-motion take is.
MOTION = """
name = "range of motion"
fps = 60
frames = 240
[joints.back]
keys = [ { frame = 1, flexion = 0 }, { frame = 120, flexion = 15, rotation = 10 },
         { frame = 240, abduction = 5 } ]
[joints.left_hip]
keys = [ { frame = 1, flexion = 0 }, { frame = 40, flexion = 45 },
         { frame = 80, abduction = 30 }, { frame = 120, flexion = -15, rotation = 15 },
         { frame = 160, flexion = 30, abduction = 15, rotation = -20 },
         { frame = 240, flexion = 0 } ]
[joints.right_hip]
keys = [ { frame = 1, flexion = 10 }, { frame = 50, abduction = 35 },
         { frame = 100, flexion = 40, rotation = 20 }, { frame = 150, flexion = -10 },
         { frame = 200, abduction = 30, rotation = -15 }, { frame = 240, flexion = 0 } ]
[joints.left_knee]
keys = [ { frame = 1, flexion = 5 }, { frame = 60, flexion = 60 }, { frame = 240, flexion = 10 } ]
[joints.right_knee]
keys = [ { frame = 1, flexion = 10 }, { frame = 120, flexion = 50 },
         { frame = 240, flexion = 5 } ]
[joints.left_shoulder]
keys = [ { frame = 1, plane = 0, elevation = 20 }, { frame = 60, plane = 0, elevation = 80 },
         { frame = 120, plane = 90, elevation = 70 },
         { frame = 180, plane = 45, elevation = 30, rotation = 30 },
         { frame = 240, plane = 20, elevation = 15 } ]
[joints.right_shoulder]
keys = [ { frame = 1, plane = 90, elevation = 30 }, { frame = 70, plane = 0, elevation = 75 },
         { frame = 140, plane = 60, elevation = 85, rotation = -20 },
         { frame = 240, plane = 10, elevation = 20 } ]
[joints.left_elbow]
keys = [ { frame = 1, flexion = 10 }, { frame = 120, flexion = 70 },
         { frame = 240, flexion = 20 } ]
[joints.right_elbow]
keys = [ { frame = 1, flexion = 30 }, { frame = 120, flexion = 5 },
         { frame = 240, flexion = 60 } ]
"""


def _sided(x: float, y: float, z: float, side: str) -> tuple[float, float, float]:
    """A left-side point (model x: right is +) mirrored for the right side."""
    return (x, y, z) if side == "L" else (-x, y, z)


def placements(offsets: np.ndarray) -> dict[str, tuple[str, tuple[float, float, float]]]:
    """Motive label (without the prefix) -> (the node whose segment carries it, where)."""
    knee_z = offsets[2, 2]  # the knee's offset below the hip
    ankle_z = offsets[3, 2]
    elbow_y, wrist_y = offsets[10, 1], offsets[11, 1]
    head = offsets[8]
    table = {
        "Hip1": ("back", (-0.13, 0.08, 0.0)), "Hip2": ("back", (0.13, 0.08, 0.0)),
        "Hip3": ("back", (-0.05, -0.08, 0.0)), "Hip4": ("back", (0.05, -0.08, 0.0)),
        "Chest1": ("neck", (0.0, -0.09, 0.03)), "Chest2": ("neck", (0.0, 0.10, -0.12)),
        "Chest3": ("neck", (0.06, -0.11, -0.18)),
        "Head1": ("neck", tuple(head + (0.0, 0.0, 0.11))),
        "Head2": ("neck", tuple(head + (0.0, 0.10, 0.02))),
        "Head3": ("neck", tuple(head + (-0.08, 0.0, 0.02))),
    }
    for s, side in (("L", "left"), ("R", "right")):
        shoulder = offsets[9] * (1 if s == "L" else -1)
        table.update({
            f"{s}Shoulder1": ("neck", tuple(shoulder + _sided(0.01, -0.06, 0.03, s))),
            f"{s}Shoulder2": ("neck", tuple(shoulder + _sided(-0.01, 0.0, 0.05, s))),
            f"{s}UArm1": (f"{side}_shoulder",
                          _sided(-0.05, 0.13, 0.02, s)),
            f"{s}UArm2": (f"{side}_shoulder",
                          _sided(-0.04, elbow_y, 0.0, s)),
            f"{s}Hand1": (f"{side}_elbow",
                          _sided(-0.03, wrist_y, 0.0, s)),
            f"{s}Hand2": (f"{side}_elbow",
                          _sided(0.03, wrist_y, 0.0, s)),
            f"{s}Hand3": (f"{side}_elbow",
                          _sided(-0.02, wrist_y + 0.08, 0.0, s)),
            f"{s}Thigh1": (f"{side}_hip",
                           _sided(-0.08, 0.04, -0.2, s)),
            f"{s}Thigh2": (f"{side}_hip",
                           _sided(-0.05, 0.0, knee_z, s)),
            f"{s}Shin1": (f"{side}_knee",
                          _sided(-0.05, 0.05, -0.15, s)),
            f"{s}Shin2": (f"{side}_knee",
                          _sided(-0.04, 0.0, ankle_z, s)),
            f"{s}Foot1": (f"{side}_ankle",
                          _sided(-0.03, 0.15, -0.05, s)),
            f"{s}Foot2": (f"{side}_ankle",
                          _sided(0.0, -0.05, -0.06, s)),
        })
    return table


def write_motive(tmp_path, prefix: str = "Skeleton", seed: int = 3, y_up: bool = True):
    """Write the recording (in a Y-up lab, as Motive exports, unless ``y_up`` is False);
    returns (path, the true joint centres (frames, 15, 3) m in the file's lab, labels)."""
    places, turns, animation = generated(tmp_path, MOTION)
    rng = np.random.default_rng(seed)
    labels, points = [], []
    for name, (node, local) in placements(animation.offsets).items():
        labels.append(f"{prefix}_{name}")
        track = on_segment(places, turns, node, [local])[:, 0]
        track = track + rng.normal(0.0, 0.0005, track.shape)  # half a millimetre of noise
        gap = rng.integers(0, len(track) - 6)
        track[gap:gap + 5] = np.nan  # each marker lost for five frames
        points.append(track)
    points = np.stack(points, axis=1)
    points[100:110] = np.nan  # the subject out of view
    if y_up:  # the model's z (up) becomes the lab's Y, its y (forward) the lab's -Z
        points, places = (np.stack((p[..., 0], p[..., 2], -p[..., 1]), axis=-1)
                          for p in (points, places))
    path = tmp_path / "motive.c3d"
    write_labelled(path, points, animation.fps, labels, "+Y" if y_up else "+Z")
    return path, places, labels
