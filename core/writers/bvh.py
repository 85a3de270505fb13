"""An ``Animation`` as BVH (Biovision hierarchy): the tree, its offsets, a pose a frame.

One ROOT ``back`` with position and rotation channels, the other 14 joints
with rotation channels, each leaf closed by an End Site (toe, fingertip, top
of the head) so feet, hands and head have a direction. The file is Y up, in
metres, rotations ``Yrotation Zrotation Xrotation`` (``axes``): Blender's BVH
import with its default settings puts every joint where the fit put it.
"""

from __future__ import annotations

import os
from itertools import chain

import numpy as np

from ..pipeline import Animation
from ..skeleton import CHILDREN, INDEX, NODES
from . import text
from .axes import MODEL_TO_FILE, FileMotion, file_motion
from .parallel import in_order
from .stream import write_blocks

CHANNELS = "Yrotation Zrotation Xrotation"
DECIMALS = 6  # micrometres and micro-degrees

# End Sites, fractions of stature in the model's neutral frame (Z up, +Y forward),
# after Winter's segment lengths: the toe 0.75 of a foot (0.152 H) ahead of the
# ankle at the floor, a hand (0.108 H) past the wrist, the head's top above the eye.
END_SITES = {
    "left_ankle": (0.0, 0.114, -0.039),
    "right_ankle": (0.0, 0.114, -0.039),
    "left_wrist": (0.0, 0.108, 0.0),
    "right_wrist": (0.0, 0.108, 0.0),
    "head": (0.0, 0.0, 0.064),
}


def write_bvh(path: str | os.PathLike, animation: Animation) -> tuple[str, ...]:
    """Write ``animation`` to ``path`` (whole or not at all); the warnings to show."""
    motion = file_motion(animation)
    write_blocks(path, chunks(animation, motion))
    return motion.warnings


def chunks(animation: Animation, motion: FileMotion):
    """The file's bytes: the hierarchy, then the motion block by block."""
    yield hierarchy(motion.offsets, animation.stature).encode("ascii")
    yield (f"MOTION\nFrames: {animation.frames}\n"
           f"Frame Time: {1.0 / animation.fps:.9f}\n").encode("ascii")

    def block_text(block) -> list[bytes]:
        values = np.concatenate((block.root, block.angles.reshape(-1, 3 * len(NODES))), axis=1)
        return text.pieces(values, DECIMALS, b" ")

    yield from chain.from_iterable(in_order(block_text, motion.blocks()))


def hierarchy(offsets: np.ndarray, stature: float) -> str:
    """The HIERARCHY section: joints in the C3D point order, so channels follow it too."""
    lines = ["HIERARCHY"]

    def joint(name: str, depth: int) -> None:
        pad = "  " * depth
        x, y, z = offsets[INDEX[name]]
        if depth == 0:
            lines.append(f"ROOT {name}")
        else:
            lines.append(f"{pad}JOINT {name}")
        lines.append(f"{pad}{{")
        lines.append(f"{pad}  OFFSET {x:.6f} {y:.6f} {z:.6f}")
        if depth == 0:
            lines.append(f"{pad}  CHANNELS 6 Xposition Yposition Zposition {CHANNELS}")
        else:
            lines.append(f"{pad}  CHANNELS 3 {CHANNELS}")
        for child in CHILDREN[name]:
            joint(child, depth + 1)
        if name in END_SITES:
            ex, ey, ez = MODEL_TO_FILE @ (np.array(END_SITES[name]) * stature)
            lines.extend([f"{pad}  End Site", f"{pad}  {{",
                          f"{pad}    OFFSET {ex:.6f} {ey:.6f} {ez:.6f}", f"{pad}  }}"])
        lines.append(f"{pad}}}")

    joint(NODES[0], 0)
    return "\n".join(lines) + "\n"
