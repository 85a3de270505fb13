"""Two C3D files side by side: joint-angle and joint-position differences.

Each file becomes a ``Trial``: its Plug-in Gait angle outputs and, where it
has them, its 15 joint centres. A file that carries any angle point under a
Plug-in Gait label (ours with angles, a Nexus output) is read as it is, and
holds those outputs only; any other is fitted on the way with the default
options and holds the tree's outputs (Plug-in Gait's definitions, the tree's
segments for the markers': ``core/angles.py``). An output one file does not
hold has no difference: it is shown as such, never as 0. Curves are compared over time
normalised to 0-100 % of each file (or over the frames both files number
alike), or per gait cycle between EVENT foot strikes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .angles import ANGLE_LABELS, animation_angles
from .c3d import Recording, read_c3d
from .errors import ArmsAnimationError
from .marker_sets import joint_centres
from .plugin_gait.outputs import ABS_ANKLE, OUTPUTS, SIDES
from .plugin_gait.tree import segment_node
from .skeleton import INDEX, LABELS, MAIN_CHILD
from .subject import body_frame
from .vertical import decide, screen

SAMPLES = 101  # 0, 1, ..., 100 % of a file or a cycle
SAME_ROOT = 0.1  # m: roots closer than this (median) are one place; trials walk metres apart


@dataclass(frozen=True)
class Trial:
    path: str
    rate: float
    first_frame: int
    angles: dict[str, np.ndarray]  # the outputs it holds -> (frames, 3) degrees, NaN = missing
    angles_from: str  # "the file's own angle points" or "fitted (marker set ...)"
    positions: np.ndarray | None  # (frames, 15, 3) metres, NaN = missing; None: not known
    space: tuple[str, str, str] | None  # ("model" | "lab", X_SCREEN, Y_SCREEN) of positions
    strikes: dict[str, np.ndarray]  # "Left" / "Right" -> 0-based frames of foot strikes
    events: int | None = None  # events in the file's EVENT group; None: it has no EVENT group

    @property
    def frames(self) -> int:
        return next(iter(self.angles.values())).shape[0]


def trial(path: str) -> Trial:
    """Read (and, for a recording without our angle points, fit) one C3D file."""
    recording = read_c3d(path)
    if recording.frames < 2:
        raise ArmsAnimationError(f"{path}: {recording.frames} frame(s); nothing to compare")
    positions = _own_centres(recording)
    own = [label for label in ANGLE_LABELS if _is_angle(recording, label)]
    if own:
        angles = {label: recording.degrees(label) for label in own}
        source = "the file's own angle points"
        if positions is None:
            positions = _measured_centres(recording)
    else:
        from .fit import fit  # the heavy path, only for a recording without our angles
        from .fit_options import FitOptions

        with np.errstate(invalid="ignore", divide="ignore"):  # gaps are NaN, said in the table
            # with the angles: Plug-in Gait's from its markers where the file has them,
            # the tree's for the rest, as the fitted file's angle points are made
            result = fit(recording, FitOptions(angles=True))
        animation = result.animation
        points = result.angles
        angles = dict(points.values) if points is not None and points.values \
            else animation_angles(animation)
        if animation.valid is not None:
            angles = _masked(angles, np.asarray(animation.valid, dtype=bool))
        pig = result.report.plugin_gait
        marked = len(pig.from_markers) if pig is not None else 0
        source = f"fitted (marker set {result.centres.marker_set}" + (
            f"; {marked} Plug-in Gait outputs from its markers)" if marked else ")")
        if positions is None:
            positions = np.asarray(result.centres.positions, dtype=float)
    space = None
    if positions is not None:
        still = np.nanmax(np.abs(positions[:, INDEX["back"]]), initial=0.0) < 1e-9
        space = ("model" if still else "lab", *_screen(recording, positions))
    events = len(recording.events()) if "EVENT" in recording.parameters else None
    return Trial(str(path), recording.rate, recording.first_frame, angles, source, positions,
                 space, foot_strikes(recording), events)


def _is_angle(recording: Recording, label: str) -> bool:
    return label in recording.labels and recording.types[recording.labels.index(label)] == "angle"


def _own_centres(recording: Recording) -> np.ndarray | None:
    """Our 15 joint-centre points (a file we wrote, or a fitted one), metres; else None."""
    if not all(label in recording.labels for label in LABELS):
        return None
    return np.stack([recording.point(label) for label in LABELS], axis=1)


def _measured_centres(recording: Recording) -> np.ndarray | None:
    try:
        return np.asarray(joint_centres(recording).positions, dtype=float)
    except ArmsAnimationError:  # no usable marker set: the angles alone are compared
        return None


def _segment_nodes() -> dict[str, tuple[str, ...]]:
    """label -> the tree's nodes whose segments the output measures (not the progression)."""
    out = {}
    for side, letter in SIDES:
        for output in OUTPUTS:
            out[output.label(letter)] = tuple(segment_node(name, side) for name in
                                              (output.parent, output.child)
                                              if name != "progression")
        out[f"{letter}{ABS_ANKLE}"] = (f"{side}_knee", f"{side}_ankle")
    return out


_SEGMENT_NODES = _segment_nodes()


def _masked(angles: dict[str, np.ndarray], valid: np.ndarray) -> dict[str, np.ndarray]:
    """NaN where an output rests on a segment whose joint centres are missing."""
    out = {}
    for label, values in angles.items():
        good = np.ones(len(valid), dtype=bool)
        for node in _SEGMENT_NODES[label]:
            good &= valid[:, INDEX[node]]
            if node in MAIN_CHILD:
                good &= valid[:, INDEX[MAIN_CHILD[node]]]
        out[label] = np.where(good[:, None], values, np.nan)
    return out


def _screen(recording: Recording, positions: np.ndarray) -> tuple[str, str]:
    """The lab's screen axes, the vertical decided as the fit decides it."""
    up, _ = decide(recording.y_screen, None, positions)
    return screen(recording.x_screen, up)


def foot_strikes(recording: Recording) -> dict[str, np.ndarray]:
    """EVENT "Foot Strike" frames per context ("Left", "Right"), 0-based, in the file's range.

    The frame numbers come from the reader (``Recording.event_frames``); frames
    outside the file's are dropped.
    """
    out: dict[str, list[int]] = {"Left": [], "Right": []}
    for context, label, number in recording.event_frames():
        side = context.capitalize()
        if label.lower() != "foot strike" or side not in out:
            continue
        frame = number - recording.first_frame
        if 0 <= frame < recording.frames:
            out[side].append(frame)
    return {side: np.array(sorted(set(frames)), dtype=int) for side, frames in out.items()}


# --- the comparison ---------------------------------------------------------------------------

def compare(a: Trial, b: Trial, *, frames_as_is: bool = False, cycles: bool = False) -> dict:
    """The differences as plain data (what the command line writes as JSON).

    ``{"angles": {label: {"rms_deg": [x, y, z]}}, "positions": {LABEL: {"rmse_mm": e}}, ...}``;
    positions only when both files have joint centres, and ``positions_as``
    says how they were compared (as they stand, or after aligning the root);
    the outputs either file holds, ``None`` where no sample is valid in both
    (an output the other file does not hold among them).
    """
    if frames_as_is:
        first = max(a.first_frame, b.first_frame)
        last = min(a.first_frame + a.frames, b.first_frame + b.frames) - 1
        if last < first:
            raise ArmsAnimationError(
                f"{a.path} (frames {a.first_frame}..{a.first_frame + a.frames - 1}) and {b.path} "
                f"(frames {b.first_frame}..{b.first_frame + b.frames - 1}) have no frame in "
                "common", option="frames_as_is")
        cut_a = slice(first - a.first_frame, last + 1 - a.first_frame)
        cut_b = slice(first - b.first_frame, last + 1 - b.first_frame)
        time = f"frames {first}..{last}, as numbered in both files"
    else:
        cut_a = cut_b = None
        time = "time normalised to 0-100 % of each file"
    result = {
        "files": [a.path, b.path],
        "time": time,
        "angles_from": [a.angles_from, b.angles_from],
        "angles": _angle_rms(a, b, cut_a, cut_b),
    }
    if a.positions is not None and b.positions is not None:
        pa, pb = _on(a.positions, cut_a), _on(b.positions, cut_b)
        result["positions_as"], pa, pb = _comparable(pa, pb, a.space == b.space)
        result["positions"] = _position_rmse(pa, pb)
    if cycles:
        result["cycles"] = _per_cycle(a, b)
    return result


def _on(values: np.ndarray, cut: slice | None, start: int = 0, stop: int | None = None):
    """``values`` over common frames (``cut``), else resampled to 0-100 % of [start, stop]."""
    if cut is not None:
        return values[cut]
    stop = values.shape[0] - 1 if stop is None else stop
    return resample(values, start, stop)


def resample(values: np.ndarray, start: int = 0, stop: int | None = None) -> np.ndarray:
    """(frames, ...) linearly onto ``SAMPLES`` points from frame ``start`` to ``stop``; a gap
    stays a gap (NaN next to a sample makes the interpolated sample NaN)."""
    stop = values.shape[0] - 1 if stop is None else stop
    at = np.linspace(start, stop, SAMPLES)
    low = np.clip(np.floor(at).astype(int), 0, values.shape[0] - 1)
    high = np.clip(low + 1, 0, values.shape[0] - 1)
    w = (at - low).reshape((-1,) + (1,) * (values.ndim - 1))
    return values[low] * (1 - w) + values[high] * w


def _rms(differences: np.ndarray, axis: int = 0) -> np.ndarray:
    squares = np.where(np.isfinite(differences), differences ** 2, 0.0)
    counts = np.sum(np.isfinite(differences), axis=axis)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(counts > 0, np.sqrt(np.sum(squares, axis=axis) / np.maximum(counts, 1)),
                        np.nan)


def _number(value: float) -> float | None:
    return None if not np.isfinite(value) else round(float(value), 6)


def held(a: Trial, b: Trial) -> tuple[str, ...]:
    """The outputs either file holds, in Plug-in Gait's order."""
    return tuple(label for label in ANGLE_LABELS if label in a.angles or label in b.angles)


def _angle_rms(a: Trial, b: Trial, cut_a, cut_b, spans=None) -> dict:
    out = {}
    for label in held(a, b):
        if label not in a.angles or label not in b.angles:
            out[label] = {"rms_deg": [None, None, None]}
            continue
        if spans is None:
            x, y = _on(a.angles[label], cut_a), _on(b.angles[label], cut_b)
        else:
            x, y = (resample(t.angles[label], *span) for t, span in zip((a, b), spans,
                                                                         strict=True))
        difference = (x - y + 180.0) % 360.0 - 180.0  # 179 and -179 are 2 apart
        rms = _rms(difference)
        out[label] = {"rms_deg": [_number(v) for v in rms]}
    return out


def _comparable(pa: np.ndarray, pb: np.ndarray, same_space: bool):
    """How two files' joint centres compare, in words, and the positions to compare.

    As they stand only where the roots run together (the same trial fitted
    twice, or both at our model's origin); else the distance between where
    two trials walked would swamp how: each file is then taken into its own
    root frame (origin BACK, z toward NECK, x from LHJC to RHJC).
    """
    apart = np.linalg.norm(pa[:, INDEX["back"]] - pb[:, INDEX["back"]], axis=-1)
    apart = apart[np.isfinite(apart)]
    if same_space and apart.size and np.median(apart) < SAME_ROOT:
        return (f"as they stand: the roots run together (median {np.median(apart) * 1000:.0f} mm "
                "apart: the same trial, or both at our model's origin)"), pa, pb
    return ("after aligning the root: each file's joint centres in its own root frame (origin "
            "BACK, z toward NECK, x from LHJC to RHJC), as the files' roots do not run "
            "together"), _in_root_frame(pa), _in_root_frame(pb)


def _in_root_frame(p: np.ndarray) -> np.ndarray:
    """(samples, 15, 3) joint centres relative to BACK, in the axes of the trunk's root."""
    frame = body_frame(p[:, INDEX["back"]], p[:, INDEX["neck"]], p[:, INDEX["left_hip"]],
                       p[:, INDEX["right_hip"]])  # columns x, y, z per sample
    return (p - p[:, INDEX["back"]][:, None]) @ frame  # rows: R^T (p - back)


def _position_rmse(pa: np.ndarray, pb: np.ndarray) -> dict:
    distance = np.linalg.norm(pa - pb, axis=-1)  # (samples, 15)
    rmse = _rms(distance) * 1000.0
    return {label: {"rmse_mm": _number(rmse[i])} for i, label in enumerate(LABELS)}


def _per_cycle(a: Trial, b: Trial) -> dict:
    """Cycle k of one file against cycle k of the other, per side, each on 0-100 %."""
    out = {}
    for side in ("Left", "Right"):
        spans = []
        for t in (a, b):
            strikes = t.strikes.get(side, np.array([], dtype=int))
            spans.append(list(zip(strikes[:-1], strikes[1:], strict=True)))
        if not spans[0] or not spans[1]:
            raise _no_cycles(a if not spans[0] else b, side)
        rows = []
        for span_a, span_b in zip(spans[0], spans[1], strict=False):
            labels = _angle_rms(a, b, None, None, spans=(span_a, span_b))
            rows.append({
                "frames": [[int(s) + a.first_frame for s in span_a],
                           [int(s) + b.first_frame for s in span_b]],
                "angles": {label: value for label, value in labels.items()
                           if label.startswith(side[0])},
            })
        out[side] = rows
    return out


def _no_cycles(t: Trial, side: str) -> ArmsAnimationError:
    """Why ``t`` has no gait cycle on ``side``, and where foot strikes come from."""
    where = ("no foot strikes to cut gait cycles at: mark them in Vicon Nexus or Mokka, or with "
             "a gait-event detector, and compare again")
    if t.events is None:
        why = f"has no EVENT group, so {where}"
    elif t.events == 0:
        why = f"its EVENT group holds no events, so {where}"
    else:
        why = (f"fewer than two {side.lower()} foot strikes among the {t.events} events of its "
               "EVENT group, so no gait cycle to compare")
    return ArmsAnimationError(f"{t.path}: {why}", option="cycles")


def table(result: dict) -> str:
    """The comparison as text columns: what the command prints."""
    lines = [f"{result['files'][0]}  vs  {result['files'][1]}", result["time"],
             f"angles from: {result['angles_from'][0]} | {result['angles_from'][1]}", "",
             "joint angle RMS difference (deg)   x (sag)  y (fro)  z (tra)",
             "  (-: an output one file does not hold)"]
    for label, value in result["angles"].items():
        lines.append(f"  {label:<32}" + "".join(_cell(v, 9) for v in value["rms_deg"]))
    if "positions" in result:
        lines += ["", "joint centre RMSE (mm)", f"  compared {result['positions_as']}"]
        lines += [f"  {label:<32}{_cell(value['rmse_mm'], 9)}"
                  for label, value in result["positions"].items()]
    for side, rows in result.get("cycles", {}).items():
        for k, row in enumerate(rows, start=1):
            (a0, a1), (b0, b1) = row["frames"]
            lines += ["", f"{side.lower()} cycle {k} (frames {a0}-{a1} vs {b0}-{b1}), RMS (deg)"]
            lines += [f"  {label:<32}" + "".join(_cell(v, 9) for v in value["rms_deg"])
                      for label, value in row["angles"].items()]
    return "\n".join(lines)


def _cell(value: float | None, width: int) -> str:
    return f"{'-':>{width}}" if value is None else f"{value:>{width}.2f}"


def curves(t: Trial, label: str, frames_as_is: bool) -> tuple[np.ndarray, np.ndarray]:
    """What a plot draws for one file: x (frame numbers or 0-100 %) and (n, 3) degrees (NaN
    where the file does not hold the output)."""
    values = t.angles.get(label)
    if values is None:
        values = np.full((t.frames, 3), np.nan)
    if frames_as_is:
        return np.arange(t.first_frame, t.first_frame + t.frames), values
    return np.linspace(0.0, 100.0, SAMPLES), resample(values)

