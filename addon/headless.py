"""The headless render (``scripts/render_frames.py``): options, checks, then Blender.

Every option is checked, and the motion evaluated by the core, before
anything is built or written: bad input is one ``error: ...`` line on stderr
and exit status 2, with nothing written.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from ..core.errors import ArmsAnimationError

ENGINES = ("WORKBENCH", "CYCLES", "EEVEE")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, not argparse's usage block
        raise ArmsAnimationError(message)


def parser() -> argparse.ArgumentParser:
    p = _Parser(prog="render_frames.py", description="Render the model's animation headless.")
    p.add_argument("--motion", default="bending",
                   help="bending, lifting or the path of a motion file (default bending)")
    p.add_argument("--frames", help="frames to render: 1,67,108 or 1-125 (default all)")
    p.add_argument("--out", help="directory for one PNG per frame (default out/)")
    p.add_argument("--engine", default="WORKBENCH", type=str.upper, choices=ENGINES)
    p.add_argument("--resolution", default="640x480", help="WIDTHxHEIGHT (default 640x480)")
    p.add_argument("--video", help="also render the whole animation to this H.264 .mp4 file")
    p.add_argument("--save", help="also save the scene to this .blend file")
    p.add_argument("--stature", type=float, help="body height in metres (default 1.75)")
    p.add_argument("--clamp", action="store_true",
                   help="clamp keys outside the anatomical range instead of refusing")
    return p


def parse_resolution(text: str) -> tuple[int, int]:
    match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not match or not all(4 <= int(v) <= 16384 for v in match.groups()):
        raise ArmsAnimationError(f"--resolution: {text!r} is not WIDTHxHEIGHT (4-16384 pixels)")
    return int(match[1]), int(match[2])


def parse_frames(text: str | None, last: int) -> list[int]:
    """``1,67,108``, ``1-125`` or a mix, each within 1..last; None means every frame."""
    if text is None:
        return list(range(1, last + 1))
    frames: list[int] = []
    for part in text.split(","):
        match = re.fullmatch(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?", part)
        if not match:
            raise ArmsAnimationError(f"--frames: {part.strip()!r} is not a frame or a range a-b")
        start, end = int(match[1]), int(match[2] or match[1])
        if start > end:
            raise ArmsAnimationError(f"--frames: range {part.strip()} runs backwards")
        for frame in (start, end):
            if not 1 <= frame <= last:
                raise ArmsAnimationError(f"--frames: frame {frame} is outside 1..{last}")
        frames += [f for f in range(start, end + 1) if f not in frames]
    return frames


def _source(motion: str) -> str:
    from ..core.motion import BUILTIN

    if motion.lower() in BUILTIN:
        return motion.lower()
    if not Path(motion).exists() and Path(motion).suffix == "" and "/" not in motion:
        raise ArmsAnimationError(f"--motion: unknown motion {motion!r} "
                                 f"(expected {', '.join(BUILTIN)} or a motion file)")
    return motion


def _file_target(path: str, option: str) -> Path:
    from .render import writable_dir

    target = Path(path).expanduser().absolute()
    if target.is_dir():
        raise ArmsAnimationError(f"{option}: {target} is a directory")
    writable_dir(target.parent)
    return target


def _stem(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]+", "_", name).strip("_") or "motion"


def main(argv: list[str]) -> int:
    """Run the script with ``argv`` (the options only); returns the exit status."""
    try:
        plan = _plan(argv)
    except ArmsAnimationError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    try:
        _run(*plan)
    except (ArmsAnimationError, OSError, RuntimeError) as error:
        print(f"error: {error}".splitlines()[0], file=sys.stderr)
        return 1
    return 0


def _plan(argv: list[str]):
    from ..core.pipeline import build
    from .render import writable_dir

    options = parser().parse_args(argv)
    resolution = parse_resolution(options.resolution)
    source = _source(options.motion)
    animation = build(source, stature=options.stature, clamp=options.clamp)
    frames = parse_frames(options.frames, animation.frames)
    if options.out is None and options.video is None and options.save is None:
        options.out = "out"
    out = writable_dir(options.out) if options.out is not None else None
    video = _file_target(options.video, "--video") if options.video else None
    if video is not None and (resolution[0] % 2 or resolution[1] % 2):
        raise ArmsAnimationError("--video: H.264 needs an even width and height")
    save = _file_target(options.save, "--save") if options.save else None
    return options, animation, frames, resolution, out, video, save


def _run(options, animation, frames, resolution, out, video, save) -> None:
    import bpy

    from .build import apply_animation, create_model
    from .render import configure, render_frames, render_video

    for warning in animation.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.resolution_x, scene.render.resolution_y = resolution
    create_model(scene, animation.stature)
    apply_animation(scene, animation)  # the one the checks already built
    configure(scene, options.engine, resolution)
    stem = _stem(animation.name)
    if out is not None:
        def progress(k: int, n: int, path: Path) -> None:
            print(f"frame {k} of {n}: {path}", flush=True)

        render_frames(scene, frames, out, stem, progress)
    if video is not None:
        print(f"video: {render_video(scene, video)}", flush=True)
    if save is not None:
        scene.render.filepath = f"//{stem}_####"
        bpy.ops.wm.save_as_mainfile(filepath=str(save), check_existing=False)
        print(f"saved: {save}", flush=True)
