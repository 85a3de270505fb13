"""Render settings and loops shared by the render operator and scripts/render_frames.py."""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager, nullcontext
from pathlib import Path

import bpy

from ..core.errors import ArmsAnimationError
from ..core.paths import check_output_dir
from . import compat
from .options import CONTAINERS, ENGINES, RESOLUTION
from .quiet import without_gpu_noise
from .stage import reframe


def configure(scene: bpy.types.Scene, engine: str = "WORKBENCH",
              resolution: tuple[int, int] | None = None) -> None:
    """Engine (WORKBENCH, CYCLES or EEVEE), resolution at 100 %, plain opaque colours."""
    if engine not in ENGINES:
        raise ArmsAnimationError(f"unknown engine {engine!r} (expected {', '.join(ENGINES)})",
                                 option="engine")
    scene.render.engine = compat.engine_id(engine)
    if engine == "CYCLES":
        scene.cycles.samples = min(scene.cycles.samples, 64)
        scene.cycles.device = "CPU"
    if resolution is not None:
        scene.render.resolution_x, scene.render.resolution_y = resolution
        scene.render.resolution_percentage = 100
        reframe(scene)
    scene.render.film_transparent = False
    shading = scene.display.shading  # Workbench: the materials' own colours, studio light
    shading.light, shading.color_type = "STUDIO", "MATERIAL"
    scene.view_settings.view_transform = "Standard"  # plain colours, not AgX/Filmic's


_PREVIEW_SETTINGS = (
    ("render", ("engine", "resolution_x", "resolution_y", "resolution_percentage",
                "film_transparent")),
    ("display.shading", ("light", "color_type")),
    ("view_settings", ("view_transform", "look")),
)


def _owner(scene: bpy.types.Scene, path: str):
    owner = scene
    for name in path.split("."):
        owner = getattr(owner, name)
    return owner


@contextmanager
def preview(scene: bpy.types.Scene) -> Iterator[None]:
    """A quick Workbench render at the add-on's resolution; the scene's settings come back."""
    saved = [(path, name, getattr(_owner(scene, path), name))
             for path, names in _PREVIEW_SETTINGS for name in names]
    configure(scene, "WORKBENCH", RESOLUTION)
    try:
        yield
    finally:
        for path, name, value in saved:
            try:
                setattr(_owner(scene, path), name, value)
            except (TypeError, ValueError):  # a look the view transform no longer offers
                pass
        reframe(scene)


def render_still(scene: bpy.types.Scene, frame: int, path: str | Path) -> Path:
    """Render ``frame`` to the PNG ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    compat.use_image_output(scene.render.image_settings, "PNG")
    scene.frame_set(frame)
    previous, scene.render.filepath = scene.render.filepath, str(path)
    try:
        with without_gpu_noise(), bpy.context.temp_override(scene=scene):
            bpy.ops.render.render(write_still=True, scene=scene.name)
    finally:
        scene.render.filepath = previous
    if not path.is_file():
        raise ArmsAnimationError(f"{path}: Blender did not write the image")
    return path


def render_frames(scene: bpy.types.Scene, frames: Iterable[int], out_dir: str | Path,
                  stem: str, progress: Callable[[int, int, Path], None] | None = None
                  ) -> list[Path]:
    """One PNG per frame, ``<stem>_<frame:04d>.png`` in ``out_dir``."""
    frames = list(frames)
    written = []
    for k, frame in enumerate(frames, start=1):
        path = render_still(scene, frame, Path(out_dir) / f"{stem}_{frame:04d}.png")
        written.append(path)
        if progress is not None:
            progress(k, len(frames), path)
    return written


def render_video(scene: bpy.types.Scene, path: str | Path) -> Path:
    """The scene's frame range as H.264 video at ``path``; the extension picks the container."""
    path = Path(path).absolute()
    container = CONTAINERS.get(path.suffix.lower())
    if container is None:
        raise ArmsAnimationError(f"{path}: a video file name must end in "
                                 f"{', '.join(CONTAINERS)}", option="video")
    if scene.render.resolution_x % 2 or scene.render.resolution_y % 2:
        raise ArmsAnimationError("H.264 video needs an even width and height",
                                 option="resolution")
    settings = scene.render
    compat.use_video_output(settings.image_settings)
    settings.ffmpeg.format = container
    settings.ffmpeg.codec = "H264"
    settings.ffmpeg.constant_rate_factor = "MEDIUM"
    settings.ffmpeg.audio_codec = "NONE"
    path.parent.mkdir(parents=True, exist_ok=True)
    previous = settings.filepath
    with tempfile.TemporaryDirectory(dir=path.parent, prefix=".render-") as work:
        settings.filepath = str(Path(work) / "video")  # Blender appends range and extension
        try:
            with without_gpu_noise(), bpy.context.temp_override(scene=scene):
                bpy.ops.render.render(animation=True, scene=scene.name)
        finally:
            settings.filepath = previous
            compat.use_image_output(settings.image_settings, "PNG")
        made = sorted(Path(work).iterdir())
        if len(made) != 1:
            raise ArmsAnimationError(f"{path}: Blender did not write the video")
        shutil.move(str(made[0]), path)
    return path


def render_output(scene: bpy.types.Scene, animation: bool = False, quick: bool = True) -> str:
    """Render the current frame (or the frame range) to the scene's output path.

    ``quick``: a Workbench preview at the add-on's resolution (``preview``);
    otherwise the scene's own engine and resolution.
    """
    if scene.camera is None:
        raise ArmsAnimationError("the scene has no camera: create the model first")
    settings = scene.render
    if animation:
        target = bpy.path.abspath(settings.filepath)
    elif settings.is_movie_format:
        raise ArmsAnimationError("the output format is a video: render the animation, "
                                 "or choose an image format for a still")
    else:
        target = bpy.path.abspath(settings.frame_path(frame=scene.frame_current))
    folder = Path(target) if target.endswith(("/", os.sep)) else Path(target).parent
    check_output_dir(folder)
    previous = settings.filepath
    if not animation:
        settings.filepath = target  # a still is written to the path as it stands
    try:
        with preview(scene) if quick else nullcontext(), without_gpu_noise(), \
                bpy.context.temp_override(scene=scene):
            bpy.ops.render.render(animation=animation, write_still=not animation,
                                  scene=scene.name)
    finally:
        settings.filepath = previous
    return target

