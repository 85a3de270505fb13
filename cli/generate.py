"""``generate MOTION --output FILE.c3d``: a motion (built-in or a file) to C3D."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..core.counts import counted


def add(commands) -> None:
    p = commands.add_parser("generate", help="write a motion to a C3D file")
    p.add_argument("motion", help="'bending', 'lifting', or the path of a motion file")
    p.add_argument("--output", "-o", required=True, help="the C3D file to write")
    p.add_argument("--stature", type=float, help="body height in metres (default: "
                   "the motion file's, else 1.75)")
    p.add_argument("--fps", type=float, help="frame rate (keys are rescaled in time)")
    p.add_argument("--frames", type=int, help="frame count (keys are rescaled in time)")
    p.add_argument("--clamp", action="store_true",
                   help="limit out-of-range keys to the anatomical range, with a warning, "
                   "instead of refusing them")
    p.add_argument("--angles", action="store_true",
                   help="also write Plug-in Gait's 26 angle outputs of the tree (LPelvisAngles ... "
                   "RAbsAnkleAngle, degrees, its definitions and signs) after the 15 joint "
                   "centres")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    write(args.motion, Path(args.output), args.stature, args.fps, args.frames, args.clamp,
          args.angles)


def write(motion: str, output: Path, stature: float | None = None, fps: float | None = None,
          frames: int | None = None, clamp: bool = False, angles: bool = False) -> None:
    from ..core.paths import check_output_path
    from ..core.pipeline import build
    from ..core.writers.c3d import write_animation

    check_output_path(output)  # before the work, so a typo costs nothing
    animation = build(motion, stature=stature, fps=fps, frames=frames, clamp=clamp)
    for warning in animation.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    write_animation(output, animation, angles=angles)
    print(f"{output}: {animation.name}, {counted(animation.frames, 'frame')} at "
          f"{animation.fps:g} fps, "
          f"stature {round(animation.stature, 3):g} m" + (", with joint angles" if angles else ""))
