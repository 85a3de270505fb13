"""The headless render: a checked plan in, a scene built and rendered in Blender.

The command line (``arms-animation render``, ``scripts/render_frames.py``)
checks every option and evaluates the motion first, then hands over a
``RenderPlan``; nothing here parses options or decides an exit status. This
module imports without ``bpy``: only ``run_plan`` loads Blender.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ..core.pipeline import Animation


@dataclass(frozen=True)
class RenderPlan:
    """What to render, every path checked: PNGs into ``out``, a ``video``, a ``.blend``."""

    animation: Animation  # evaluated by the core already
    frames: tuple[int, ...]  # scene frame numbers for the PNGs
    resolution: tuple[int, int]
    engine: str = "WORKBENCH"
    view: str | None = None  # where the camera looks from (None: the default)
    out: Path | None = None  # the folder of one PNG a frame
    video: Path | None = None
    video_range: tuple[int, int] | None = None  # first and last frame of the video
    save: Path | None = None  # the .blend to save the scene to


def stem(name: str) -> str:
    """A motion's name as the start of a file name: ``bending_0067.png``."""
    return re.sub(r"[^A-Za-z0-9_-]+", "_", name).strip("_") or "motion"


def run_plan(plan: RenderPlan, say: Callable[[str], None] = lambda line: None) -> None:
    """Build the scene in Blender and write what the plan says; ``say`` each file written."""
    import bpy

    from .build import apply_animation, create_model
    from .render import configure, render_frames, render_video
    from .stage import reframe

    animation = plan.animation
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.resolution_x, scene.render.resolution_y = plan.resolution
    create_model(scene, animation.stature, animation.offsets)
    apply_animation(scene, animation)  # the one the checks already built
    configure(scene, plan.engine, plan.resolution)
    reframe(scene, plan.view)
    name = stem(animation.name)
    if plan.out is not None:
        render_frames(scene, plan.frames, plan.out, name,
                      lambda k, n, path: say(f"frame {k} of {n}: {path}"))
    if plan.video is not None:
        first, last = plan.video_range or (scene.frame_start, scene.frame_end)
        whole = scene.frame_start, scene.frame_end
        scene.frame_start, scene.frame_end = first, last
        try:
            path = render_video(scene, plan.video)
        finally:
            scene.frame_start, scene.frame_end = whole
        say(f"video: {path} (frames {first}-{last})")
    if plan.save is not None:
        scene.render.filepath = f"//{name}_####"
        bpy.ops.wm.save_as_mainfile(filepath=str(plan.save), check_existing=False)
        say(f"saved: {plan.save}")
