"""A C3D recording on an armature: fit it with the core, build the subject's model, key it.

The model is built from the subject's own offsets and keyed with the fitted
articulations and the measured root, so the armature object keeps the
identity transform and world coordinates are the recording's lab coordinates
in metres. Only on request is a Y-up lab turned Z-up, by +90 degrees about X
on the armature object (the markers, parented to it, turn with it).

Recorded markers (type "marker" only; angles, forces, moments and powers
stay out) may come in as empties in a collection of their own, keyed in bulk
like the bones. A marker is *hidden* (viewport and render) in the frames
where its sample is invalid, rather than held at a position it never had.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path

import bpy
import numpy as np

from ..core.fit_options import FitOptions
from ..core.fit_report import FitReport
from ..core.pipeline import Animation
from ..core.skeleton import NODES
from . import compat, feet, held, placement
from .armature import (
    MODEL_NAME,
    RECORDING_KEY,
    build_armature,
    own_collection,
)
from .export import SCREEN_KEY, sample_positions
from .figure import build_figure
from .keying import key_animation, set_scene_timing, write_keys

REPORT_KEY = "arms_animation_report"  # custom property on the model: the fit's report, JSON
TIMING_KEY = "arms_animation_timing"  # custom property on the model: fps, first frame, frames
MARKER_KEY = "arms_animation_marker"  # custom property on a marker empty: its C3D label
MARKER_SIZE = 0.012  # metres: an empty's display radius, about a 14 mm marker's
Z_UP = (math.pi / 2, 0.0, 0.0)  # Euler XYZ: a Y-up lab's +Y onto Blender's +Z
_CONSTANT = bpy.types.Keyframe.bl_rna.properties["interpolation"].enum_items["CONSTANT"].value


def import_recording(scene: bpy.types.Scene, path: str | Path,
                     options: FitOptions | None = None, *, show_markers: bool = False,
                     z_up: bool = False, follow_camera: bool = False,
                     trim: bool = False):
    """Read, fit (``core.fit.fit``, the entry behind ``arms-animation fit``) and key
    ``path`` as a new model; returns ``(model, FitResult)``.

    The core reads and fits everything before Blender data is touched, so a
    file it refuses changes nothing. The take then stands clear of the user's
    objects, the views turned to its heading (``placement``); ``follow_camera``:
    the stage camera follows its pelvis. Held poses are marked on the timeline;
    ``trim``: the scene's range leaves out the frames where nothing was measured.
    """
    from ..core.c3d import read_c3d
    from ..core.fit import fit

    recording = read_c3d(str(path))
    result = fit(recording, options)
    model = add_take(scene, result, path, recording if show_markers else None, z_up=z_up,
                     follow_camera=follow_camera, trim=trim)
    return model, result


def add_take(scene: bpy.types.Scene, result, path: str | Path, markers=None, *,
             z_up: bool = False, follow_camera: bool = False,
             trim: bool = False) -> bpy.types.Object:
    """A fit already made (a ``FitResult`` of ``path``) as a new take in ``scene``, placed
    and staged as ``import_recording`` places it; ``markers``: the recording whose markers
    come in too (None: none)."""
    model = add_recording_model(scene, result.animation, result.report,
                                name=Path(path).stem, source=str(path))
    if z_up and result.animation.screen[1].upper() == "+Y":  # the file's, or a mapping's up
        model.rotation_euler = Z_UP
    if markers is not None:
        add_markers(model, markers.labels, markers.types, markers.points, markers.first_frame)
    held.mark_held(scene, model, result.animation)
    if trim:
        held.trim(scene, result.animation)
    model[placement.FOLLOW_KEY] = bool(follow_camera)
    placement.place_take(scene, model)
    frame_models(scene)
    return model


def add_recording_model(scene: bpy.types.Scene, animation: Animation,
                        report: FitReport | Mapping | None, name: str,
                        source: str) -> bpy.types.Object:
    """A new model from a fitted animation: armature from its offsets, figure, keys, report
    (a ``FitReport``, or its JSON's contents as read back from a model)."""
    model = build_armature(scene, animation.offsets, animation.stature,
                           name=f"{MODEL_NAME}: {name}")
    model[RECORDING_KEY] = source
    if report is not None:
        model[REPORT_KEY] = (report.to_json() if isinstance(report, FitReport)
                             else json.dumps(dict(report), allow_nan=False))
    model[TIMING_KEY] = [float(animation.fps), int(animation.first_frame), animation.frames]
    model[SCREEN_KEY] = list(animation.screen)
    never = () if animation.valid is None else np.array(NODES)[~animation.valid.any(axis=0)]
    build_figure(model, animation.stature, frozenset(never), feet.foot_height(animation))
    key_animation(scene, model, feet.level_feet(animation))
    view_layer = bpy.context.view_layer
    if view_layer is not None and view_layer.objects.get(model.name) is not None:
        view_layer.objects.active = model
    return model


def report_of(model: bpy.types.Object) -> dict | None:
    """The fit's report stored on an imported model (its JSON's contents), or None for a
    synthetic one."""
    text = model.get(REPORT_KEY)
    return json.loads(text) if text else None


def add_markers(model: bpy.types.Object, labels, types, points: np.ndarray,
                first_frame: int = 1) -> bpy.types.Collection:
    """One empty per point of type "marker", parented to ``model``, in a child collection of
    the model's; location keys at the valid samples, hidden where a sample is invalid."""
    parent = own_collection(model)
    collection = bpy.data.collections.new(f"{model.name} markers")
    (parent.children if parent is not None else bpy.context.scene.collection.children).link(
        collection)
    frames = np.arange(first_frame, first_frame + points.shape[0], dtype=float)
    for index, (label, kind) in enumerate(zip(labels, types, strict=True)):
        if kind == "marker":
            _marker(collection, model, label, frames, points[:, index])
    return collection


def _marker(collection, model, label: str, frames: np.ndarray, samples: np.ndarray) -> None:
    empty = bpy.data.objects.new(label, None)
    empty.empty_display_type = "SPHERE"
    empty.empty_display_size = MARKER_SIZE
    empty[MARKER_KEY] = label
    collection.objects.link(empty)
    empty.parent = model
    valid = np.isfinite(samples).all(axis=1)
    action = bpy.data.actions.new(f"{label} marker")
    bag = compat.channels(empty, action)
    if valid.any():
        for channel in range(3):
            curve = compat.new_fcurve(bag, "location", channel, "Location")
            write_keys(curve, frames[valid], samples[valid, channel])
    if valid.all():
        return
    # one CONSTANT key where the validity changes (and at the first frame)
    change = np.flatnonzero(np.r_[True, valid[1:] != valid[:-1]])
    for path in ("hide_viewport", "hide_render"):
        curve = compat.new_fcurve(bag, path, 0, "Visibility")
        points = curve.keyframe_points
        points.add(len(change))
        co = np.column_stack((frames[change], (~valid[change]).astype(float)))
        points.foreach_set("co", co.astype(np.float32).ravel())
        points.foreach_set("interpolation", np.full(len(change), _CONSTANT, dtype=np.int32))
        curve.update()


def place_beside(synthetic: bpy.types.Object, recording: bpy.types.Object,
                 offset) -> np.ndarray:
    """Stand the synthetic model's root at the recording's root in its first frame, plus
    ``offset`` (metres, world axes), so one render shows both; returns that root.

    The scene takes the recording's rate and a frame range covering both
    (the synthetic motion plays at the recording's rate: one scene, one rate).
    """
    scene = bpy.context.scene
    fps, first, frames = recording[TIMING_KEY]
    first, frames = int(first), int(frames)
    last = max(first + frames - 1, _last_key(synthetic))
    start_frame = min(first, 1)
    set_scene_timing(scene, fps, last - start_frame + 1, start_frame)
    bpy.context.view_layer.update()
    start = sample_positions(scene, recording, np.array([first]))[0, 0]
    synthetic.location = tuple(start + np.asarray(offset, dtype=float))
    frame_models(scene)
    return start


def _last_key(model: bpy.types.Object) -> int:
    """The last keyed frame of a model's action (1 if it has none)."""
    ends = [curve.range()[1] for curve in compat.fcurves(model)]
    return int(round(max(ends))) if ends else 1


def frame_models(scene: bpy.types.Scene) -> None:
    """Camera, light and ground around every model in the scene (``placement.frame_models``)."""
    placement.frame_models(scene)
