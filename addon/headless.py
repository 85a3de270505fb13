"""The headless render (``scripts/render_frames.py``, ``arms-animation render``): options,
checks, then Blender.

Every option is checked, and the motion evaluated by the core, before
anything is built or written: bad input is one ``error: ...`` line on stderr
and exit status 2, with nothing written. This module imports without
``bpy`` (the command line parses options and says what is missing first);
only ``run_plan`` loads Blender.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from ..core.errors import ArmsAnimationError
from .options import CONTAINERS, DEFAULT_VIEW, ENGINES, RESOLUTION, VIEWS


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, not argparse's usage block
        raise ArmsAnimationError(message)


def add_options(p: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The render options, shared by ``render_frames.py`` and ``arms-animation render``."""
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


def parser() -> argparse.ArgumentParser:
    return add_options(_Parser(prog="render_frames.py",
                               description="Render the model's animation headless."))


def require_blender() -> None:
    """Refuse, in one line, a Python without ``bpy`` or a Blender older than 4.2."""
    try:
        import bpy
    except ImportError:
        raise ArmsAnimationError(
            "rendering needs Blender: run the script inside Blender (blender -b -P ...) or "
            "install the bpy module (pip install 'arms-animation[blender]', Python 3.11)"
        ) from None
    from .compat import check_blender

    check_blender(bpy.app.version)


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


def _stem(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]+", "_", name).strip("_") or "motion"


def main(argv: list[str]) -> int:
    """Run the script with ``argv`` (the options only); returns the exit status."""
    from ..cli import hint

    try:
        require_blender()
        plan = make_plan(parser().parse_args(argv))
    except ArmsAnimationError as error:
        print(f"error: {hint(error)}", file=sys.stderr)
        return 2
    try:
        run_plan(plan)
    except ArmsAnimationError as error:
        print(f"error: {hint(error)}", file=sys.stderr)
        return 1
    except (OSError, RuntimeError) as error:
        print(f"error: {error}".splitlines()[0], file=sys.stderr)
        return 1
    return 0


def make_plan(options: argparse.Namespace) -> dict:
    """Check every option and build the animation: nothing is written yet."""
    from ..core.fitted import load_motion
    from ..core.paths import check_output_dir, check_output_file
    from ..core.pipeline import build

    resolution = parse_resolution(options.resolution)
    animation = build(load_motion(options.motion), stature=options.stature, clamp=options.clamp)
    first = animation.first_frame
    frames = parse_frames(options.frames, first + animation.frames - 1, first)
    if options.out is None and options.video is None and options.save is None:
        options.out = "out"
    plan = {"options": options, "animation": animation, "frames": frames,
            "resolution": resolution, "video": None, "save": None, "out": None,
            "video_range": (first, first + animation.frames - 1)}
    if options.out is not None:
        plan["out"] = _parent_exists(check_output_dir(options.out, option="out"), "out")
    if options.video is not None:
        plan["video"] = _parent_exists(
            check_output_file(options.video, tuple(CONTAINERS), option="video"), "video")
        if resolution[0] % 2 or resolution[1] % 2:
            raise ArmsAnimationError("--video: H.264 needs an even width and height")
        if frames != list(range(frames[0], frames[-1] + 1)):
            raise ArmsAnimationError("--video: give --frames as one range a-b (a video "
                                     "cannot skip frames)")
        plan["video_range"] = (frames[0], frames[-1])
    if options.save is not None:
        plan["save"] = _parent_exists(
            check_output_file(options.save, (".blend",), option="save"), "save")
    return plan


def _parent_exists(path: Path, option: str) -> Path:
    """Refuse a missing folder above ``path``, as ``generate --output`` does.

    ``--out DIR`` itself may be made (one level), but a typo must not create a tree.
    """
    if not path.parent.is_dir():
        raise ArmsAnimationError(f"{path}: the output directory {path.parent} does not exist",
                                 option=option)
    return path


def run_plan(plan: dict) -> None:
    """Build the scene in Blender and write what the plan says, saying where."""
    import bpy

    from .build import apply_animation, create_model
    from .render import configure, render_frames, render_video
    from .stage import reframe

    options, animation = plan["options"], plan["animation"]
    for warning in animation.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.resolution_x, scene.render.resolution_y = plan["resolution"]
    create_model(scene, animation.stature, animation.offsets)
    apply_animation(scene, animation)  # the one the checks already built
    configure(scene, options.engine, plan["resolution"])
    reframe(scene, options.view)
    stem = _stem(animation.name)
    if plan["out"] is not None:
        def progress(k: int, n: int, path: Path) -> None:
            print(f"frame {k} of {n}: {path}", flush=True)

        render_frames(scene, plan["frames"], plan["out"], stem, progress)
    if plan["video"] is not None:
        whole = scene.frame_start, scene.frame_end
        scene.frame_start, scene.frame_end = plan["video_range"]
        try:
            path = render_video(scene, plan["video"])
        finally:
            scene.frame_start, scene.frame_end = whole
        first, last = plan["video_range"]
        print(f"video: {path} (frames {first}-{last})", flush=True)
    if plan["save"] is not None:
        scene.render.filepath = f"//{stem}_####"
        bpy.ops.wm.save_as_mainfile(filepath=str(plan["save"]), check_existing=False)
        print(f"saved: {plan['save']}", flush=True)
