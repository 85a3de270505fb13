"""``render``: the model's animation rendered headless (``scripts/render_frames.py`` too).

Every option is checked, and the motion evaluated by the core, before
anything is built or written: bad input is one ``error: ...`` line on stderr
and exit status 2, with nothing written. The options are parsed without
``bpy``; a Python without it is told in one line what to install. The render
itself is the add-on's (``addon.headless.run_plan``).
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Sequence
from pathlib import Path

from ..addon.options import CONTAINERS, DEFAULT_VIEW, ENGINES, RESOLUTION, VIEWS
from ..core.errors import ArmsAnimationError


def add(commands) -> None:
    p = commands.add_parser("render", help="render the animation to PNG frames or a video "
                            "(needs the blender extra: bpy)")
    add_options(p)
    p.set_defaults(run=run)


def add_options(p: argparse.ArgumentParser) -> argparse.ArgumentParser:
    p.add_argument("--motion", default="bending",
                   help="bending, lifting (any case), the path of a motion file or of a "
                   "C3D file of ours (fit's output) (default bending)")
    p.add_argument("--frames", help="frames to render: 1,67,108 or 1-125 (default all); with "
                   "--video, one range a-b")
    p.add_argument("--out", help="directory for one PNG per frame, named MOTION_FRAME.png "
                   "(e.g. bending_0067.png); default out/ when neither --video nor --save "
                   "is given")
    p.add_argument("--engine", default="WORKBENCH", type=str.upper, choices=ENGINES)
    p.add_argument("--resolution", default="{}x{}".format(*RESOLUTION),
                   help="WIDTHxHEIGHT (default {}x{})".format(*RESOLUTION))
    p.add_argument("--view", default=DEFAULT_VIEW, choices=tuple(VIEWS),
                   help=f"where the camera looks from (default {DEFAULT_VIEW})")
    p.add_argument("--video", help="also render the frames to this H.264 video file; the "
                   f"extension picks the container ({', '.join(CONTAINERS)})")
    p.add_argument("--save", help="also save the scene to this .blend file")
    p.add_argument("--stature", type=float,
                   help="body height in metres (default: the motion file's, else 1.75)")
    p.add_argument("--clamp", action="store_true",
                   help="clamp keys outside the anatomical range instead of refusing")
    return p


def main(argv: Sequence[str]) -> int:
    """``scripts/render_frames.py OPTIONS``: the same command; returns the exit status."""
    from . import main as arms_animation

    return arms_animation(["render", *argv])


def run(args: argparse.Namespace) -> None:
    from ..addon.headless import run_plan

    require_blender()
    plan = make_plan(args)
    for warning in plan.animation.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    try:
        run_plan(plan, say=lambda line: print(line, flush=True))
    except RuntimeError as error:  # Blender's own failure: one line, exit 1 (nothing to fix)
        print(f"error: {error}".splitlines()[0], file=sys.stderr)
        raise SystemExit(1) from None


def require_blender() -> None:
    """Refuse, in one line, a Python without ``bpy`` or a Blender older than 4.2."""
    try:
        import bpy
    except ImportError:
        raise ArmsAnimationError(
            "rendering needs Blender: run the script inside Blender (blender -b -P ...) or "
            "install the bpy module (pip install 'arms-animation[blender]', Python 3.11)"
        ) from None
    from ..addon.compat import check_blender

    check_blender(bpy.app.version)


def make_plan(options: argparse.Namespace):
    """Check every option and build the animation: nothing is written yet."""
    from ..addon.headless import RenderPlan
    from ..core.fitted import load_motion
    from ..core.paths import check_output_dir, check_output_file
    from ..core.pipeline import build

    resolution = parse_resolution(options.resolution)
    animation = build(load_motion(options.motion), stature=options.stature, clamp=options.clamp)
    first, last = animation.first_frame, animation.first_frame + animation.frames - 1
    frames = parse_frames(options.frames, last, first)
    out = options.out
    if out is None and options.video is None and options.save is None:
        out = "out"
    video = video_range = save = None
    if out is not None:
        out = _parent_exists(check_output_dir(out, option="out"), "out")
    if options.video is not None:
        video = _parent_exists(
            check_output_file(options.video, tuple(CONTAINERS), option="video"), "video")
        if resolution[0] % 2 or resolution[1] % 2:
            raise ArmsAnimationError("H.264 needs an even width and height", option="video")
        if frames != list(range(frames[0], frames[-1] + 1)):
            raise ArmsAnimationError("give --frames as one range a-b (a video cannot skip "
                                     "frames)", option="video")
        video_range = (frames[0], frames[-1])
    if options.save is not None:
        save = _parent_exists(check_output_file(options.save, (".blend",), option="save"),
                              "save")
    return RenderPlan(animation, tuple(frames), resolution, options.engine, options.view,
                      out, video, video_range, save)


def parse_resolution(text: str) -> tuple[int, int]:
    match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not match or not all(4 <= int(v) <= 16384 for v in match.groups()):
        raise ArmsAnimationError(f"--resolution: {text!r} is not WIDTHxHEIGHT (4-16384 pixels)")
    return int(match[1]), int(match[2])


def parse_frames(text: str | None, last: int, first: int = 1) -> list[int]:
    """``1,67,108``, ``1-125`` or a mix, each within first..last; None means every frame.

    ``first`` is the motion's first frame (a saved fit keeps its recording's), so
    ``--frames`` names the frames the C3D file and the Blender scene number alike.
    """
    if text is None:
        return list(range(first, last + 1))
    frames: list[int] = []
    for part in text.split(","):
        match = re.fullmatch(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?", part)
        if not match:
            raise ArmsAnimationError(f"--frames: {part.strip()!r} is not a frame or a range a-b")
        start, end = int(match[1]), int(match[2] or match[1])
        if start > end:
            raise ArmsAnimationError(f"--frames: range {part.strip()} runs backwards")
        for frame in (start, end):
            if not first <= frame <= last:
                raise ArmsAnimationError(f"--frames: frame {frame} is outside {first}..{last}")
        frames += [f for f in range(start, end + 1) if f not in frames]
    return frames


def _parent_exists(path: Path, option: str) -> Path:
    """Refuse a missing folder above ``path``, as ``generate --output`` does.

    ``--out DIR`` itself may be made (one level), but a typo must not create a tree.
    """
    if not path.parent.is_dir():
        raise ArmsAnimationError(f"{path}: the output directory {path.parent} does not exist",
                                 option=option)
    return path
