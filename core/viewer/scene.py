"""What the viewer draws, gathered from a recording (and its fit) into typed arrays.

Markers, the model outputs a recording carries (Plug-in Gait's segment axes
and centre of mass), our joint centres with the tree's segments between them,
the angle points as curves, EVENT's foot strikes and offs, force plates.
Positions stay in the lab's axes (metres, NaN for a gap); ``lab_to_world``
turns them so the lab's vertical (POINT:Y_SCREEN) is the page's up.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace

import numpy as np

from ..skeleton import DESCRIPTIONS, LABELS, PARENT_INDEX, side
from ..skeleton import NODES as TREE_NODES
from .plates import ForcePlate, force_plates

MARKERS, OUTPUTS, JOINTS, FITTED = "markers", "model outputs", "joint centres", "fitted joints"
# Plug-in Gait's segment points (origin, anterior, lateral, proximal) and centre of mass.
_PIG_OUTPUT = re.compile(r"(HED|PEL|TRX|[LR](CL|FE|FO|HN|HU|RA|TI|TO))[OALP]|CentreOfMass\w*")
_AXES = {"X": 0, "Y": 1, "Z": 2}


@dataclass(frozen=True)
class PointGroup:
    """Points drawn alike: ``positions`` (frames, n, 3) metres in the lab, NaN for a gap;
    ``segments`` (i, j, side) joins point i to j (side -1 left, +1 right, 0 midline)."""

    name: str
    labels: tuple[str, ...]
    positions: np.ndarray
    segments: tuple[tuple[int, int, int], ...] = ()
    descriptions: tuple[str, ...] = ()  # POINT:DESCRIPTIONS, shown with the label on hover


@dataclass(frozen=True)
class Curve:
    """One angle point: ``values`` (frames, 3) in ``unit``, NaN for a gap."""

    label: str
    unit: str
    group: str
    values: np.ndarray


@dataclass(frozen=True)
class Event:
    context: str
    label: str
    frame: int  # index into the frames (0 = the first frame of the file)


@dataclass(frozen=True)
class Scene:
    title: str
    rate: float
    first_frame: int
    frames: int
    lab_to_world: np.ndarray  # (3, 3): world = lab_to_world @ lab, world Z up
    groups: tuple[PointGroup, ...]
    curves: tuple[Curve, ...]
    events: tuple[Event, ...]
    plates: tuple[ForcePlate, ...]
    warnings: tuple[str, ...]


def lab_to_world(x_screen: str, y_screen: str) -> np.ndarray:
    """Rows: the lab axes that become the page's right (X), depth (Y) and up (Z)."""
    right, up = _axis(x_screen, np.array([1.0, 0, 0])), _axis(y_screen, np.array([0, 0, 1.0]))
    if abs(float(right @ up)) > 0.5:  # the same axis twice: pick any horizontal one
        right = np.roll(np.abs(up), 1) * 1.0
    depth = np.cross(up, right)
    return np.stack([right, depth, up])


def _axis(text: str, default: np.ndarray) -> np.ndarray:
    key = (text or "").strip().upper()
    sign = -1.0 if key.startswith("-") else 1.0
    name = key.lstrip("+-")
    if name not in _AXES:
        return default
    vector = np.zeros(3)
    vector[_AXES[name]] = sign
    return vector


def scene_of(recording, fitted=None, fitted_angles: dict[str, np.ndarray] | None = None,
             title: str | None = None) -> Scene:
    """The scene of ``recording``; ``fitted``: an Animation fitted to it, drawn on top."""
    warnings = list(recording.warnings)
    frames = recording.frames
    markers, outputs, joints = [], [], []
    for k, (label, kind) in enumerate(zip(recording.labels, recording.types, strict=True)):
        if kind != "marker":
            continue
        if label.upper() in _TREE_LABELS:
            joints.append(k)
        elif _PIG_OUTPUT.fullmatch(label):
            outputs.append(k)
        else:
            markers.append(k)
    groups = [_group(MARKERS, recording, markers), _group(OUTPUTS, recording, outputs)]
    joint_group = _group(JOINTS, recording, joints)
    groups.append(replace(joint_group, segments=_tree_segments(joint_group.labels)))
    if fitted is not None:
        positions = _frames(np.asarray(fitted.positions, dtype=float), frames)
        if fitted.valid is not None:
            positions = np.where(_frames(fitted.valid, frames)[..., None], positions, np.nan)
        groups.append(PointGroup(FITTED, LABELS, positions, _tree_segments(LABELS),
                                 DESCRIPTIONS))
    up = lab_to_world(recording.x_screen, recording.y_screen)[2]
    curves = [Curve(label, unit, "recording", recording.points[:, k])
              for k, (label, kind, unit) in enumerate(zip(recording.labels, recording.types,
                                                          recording.units, strict=True))
              if kind == "angle"]
    curves += [Curve(label, "deg", "fit", _frames(values, frames))
               for label, values in (fitted_angles or {}).items()]
    return Scene(
        title=title or recording.path, rate=recording.rate, first_frame=recording.first_frame,
        frames=frames, lab_to_world=lab_to_world(recording.x_screen, recording.y_screen),
        groups=tuple(g for g in groups if g.labels), curves=tuple(curves),
        events=_events(recording), plates=force_plates(recording, up, warnings),
        warnings=tuple(warnings))


_TREE_LABELS = {label.upper(): k for k, label in enumerate(LABELS)}


def _group(name: str, recording, indices: list[int]) -> PointGroup:
    return PointGroup(name, tuple(recording.labels[k] for k in indices),
                      recording.points[:, indices],
                      descriptions=tuple(recording.descriptions[k] for k in indices))


def _tree_segments(labels: tuple[str, ...]) -> tuple[tuple[int, int, int], ...]:
    """The tree's parent-child segments among ``labels`` (ours, in any order or case)."""
    where = {label.upper(): k for k, label in enumerate(labels)}
    segments = []
    for node, (label, parent) in enumerate(zip(LABELS, PARENT_INDEX, strict=True)):
        if parent < 0 or label not in where or LABELS[parent] not in where:
            continue
        segments.append((where[LABELS[parent]], where[label], side(TREE_NODES[node])))
    return tuple(segments)


def _frames(values: np.ndarray, frames: int) -> np.ndarray:
    """``values`` cut or padded (NaN / False) to ``frames`` rows."""
    values = np.asarray(values)
    if len(values) >= frames:
        return values[:frames]
    pad = np.zeros if values.dtype == bool else (lambda shape: np.full(shape, np.nan))
    return np.concatenate([values, pad((frames - len(values), *values.shape[1:]))])


def _events(recording) -> tuple[Event, ...]:
    """EVENT's events within the file's frames, at seconds * rate + 1 (Vicon's numbering)."""
    out = []
    for context, label, seconds in recording.events():
        frame = int(round(seconds * recording.rate)) + 1 - recording.first_frame
        if 0 <= frame < recording.frames:
            out.append(Event(context, label, frame))
    return tuple(sorted(out, key=lambda e: e.frame))
