"""``fit ... --plot DIR``: the two pictures a biomechanist looks at first.

``error.png``: each joint's distance between the fitted tree and the measured
joint centre over time (where the fit is off, and when). ``sticks.png``: the
fitted tree over the measured centres in a few frames, from the side and from
the front (whether the error is a posture or a noise). Drawn with matplotlib's
Agg canvas, headless, imported only here (an optional extra).
"""

from __future__ import annotations

import io
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..core.errors import ArmsAnimationError
from ..core.paths import make_output_dir, write_atomic
from ..core.skeleton import INDEX, LABELS, NODES, PARENT_INDEX, side
from ..core.vertical import MODEL_UP, axis

GROUPS = (
    ("legs", ("left_hip", "left_knee", "left_ankle", "right_hip", "right_knee", "right_ankle")),
    ("trunk and head", ("back", "neck", "head")),
    ("arms", ("left_shoulder", "left_elbow", "left_wrist",
              "right_shoulder", "right_elbow", "right_wrist")),
)
_SIDE_COLOUR = {-1: "#1f5fbf", 0: "#333333", 1: "#c8321e"}  # left blue, right red
_SHADES = {"hip": 0, "knee": 1, "ankle": 2, "shoulder": 0, "elbow": 1, "wrist": 2,
           "back": 0, "neck": 1, "head": 2}
_PALETTE = {-1: ("#0b3c8c", "#2f7fd8", "#79b4f0"), 1: ("#8c1b0b", "#d8452f", "#f09379"),
            0: ("#222222", "#7a5a00", "#2e8b57")}
STRIP = 6  # frames in the stick-figure strip
UNMEASURED = "#999999"  # the segments the fit placed without a measurement


def write_plots(folder: str | os.PathLike, fitted: np.ndarray, measured: np.ndarray,
                fps: float, *, first_frame: int = 1, up: str = MODEL_UP,
                title: str = "") -> list[Path]:
    """``error.png`` and ``sticks.png`` in ``folder``; both ``(frames, 15, 3)`` metres, NaN gaps.

    ``up`` is the lab's vertical as the fit decided it (the animation's screen),
    the same one the angles are measured against.
    """
    axis(up)  # refused before anything is drawn
    canvas, figure_type = figure_classes()
    target = make_output_dir(folder, option="plot")
    fitted, measured = np.asarray(fitted, float), np.asarray(measured, float)
    error_mm = 1000.0 * np.linalg.norm(fitted - measured, axis=-1)
    written = []
    for name, figure in (("error.png", _error_figure(figure_type, error_mm, fps, first_frame,
                                                     title)),
                         ("sticks.png", _stick_figure(figure_type, fitted, measured, fps,
                                                      first_frame, up, title))):
        written.append(save_png(canvas, figure, target / name))
    return written


def check_matplotlib() -> None:
    """Refuse, in one line, before any work, when matplotlib is not installed."""
    figure_classes()


def figure_classes():
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        raise ArmsAnimationError("plots need matplotlib, which is not installed: "
                                 "pip install 'arms-animation[plot]'") from None
    return FigureCanvasAgg, Figure


def _error_figure(figure_type, error_mm: np.ndarray, fps: float, first_frame: int, title: str):
    time = np.arange(error_mm.shape[0]) / fps
    figure = figure_type(figsize=(11, 8.5), dpi=110, layout="constrained")
    axes = figure.subplots(len(GROUPS), 1, sharex=True)
    top = np.nanmax(error_mm) if np.isfinite(error_mm).any() else 1.0
    for ax, (group, nodes) in zip(axes, GROUPS, strict=True):
        for node in nodes:
            series = error_mm[:, INDEX[node]]
            if not np.isfinite(series).any():
                continue
            rmse = np.sqrt(np.nanmean(series ** 2))
            ax.plot(time, series, color=_colour(node), lw=1.3,
                    ls="--" if side(node) > 0 else "-",
                    label=f"{LABELS[INDEX[node]]}  RMSE {rmse:.1f}")
        ax.set_title(group, loc="left", fontsize=11)
        ax.set_ylabel("error (mm)")
        ax.set_ylim(0, top * 1.05)
        ax.grid(alpha=0.3)
        if ax.lines:
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9, frameon=False,
                      title="joint  (mm)", title_fontsize=9)
    axes[-1].set_xlabel(f"time (s) from frame {first_frame}")
    figure.suptitle(_titled(title, "distance from the fitted tree to each measured joint "
                            f"centre ({rmse_summary(error_mm)})"), fontsize=12)
    return figure


def rmse_summary(error_mm: np.ndarray) -> str:
    """Both RMSE figures, named as ``fit`` prints them: the 12 limb joints' (the fit's target,
    ``rmse_mm`` in the report and ``summary.csv``) and every joint's (``rmse_all_mm``)."""
    from ..core.fit import LIMB_JOINTS

    def rmse(values: np.ndarray) -> str:
        values = values[np.isfinite(values)]
        return f"{round(float(np.sqrt(np.mean(values ** 2))), 3):.2f}" if values.size else "-"

    limbs = error_mm[:, [INDEX[node] for node in LIMB_JOINTS]]
    return f"RMSE {rmse(limbs)} mm over the limb joints, {rmse(error_mm)} mm over all"


def _stick_figure(figure_type, fitted: np.ndarray, measured: np.ndarray, fps: float,
                  first_frame: int, up: str, title: str):
    body = measured if np.isfinite(measured).any() else fitted
    vertical, sign = axis(up)
    forward, lateral = _horizontal(body, vertical, sign)
    frames = _strip_frames(fitted)
    figure = figure_type(figsize=(2.3 * max(len(frames), 1) + 1, 8), dpi=110,
                         layout="constrained")
    axes = figure.subplots(2, max(len(frames), 1), squeeze=False)
    reach = _reach(fitted, measured, frames, (forward[0], lateral[0]))
    heights = sign * np.concatenate((fitted[frames, :, vertical], measured[frames, :, vertical]))
    heights = heights[np.isfinite(heights)]
    low, high = (heights.min(), heights.max()) if heights.size else (0.0, 1.0)
    for row, (view, (horizontal, h_sign, h_name)) in enumerate((("side", forward),
                                                                ("front", lateral))):
        for column, frame in enumerate(frames):
            ax = axes[row, column]
            centre = _centre(fitted[frame], measured[frame], horizontal)
            seen = np.isfinite(measured[frame]).all(axis=1)
            for points, style in ((fitted[frame], "tree"), (measured[frame], "measured")):
                h = h_sign * (points[:, horizontal] - centre)
                v = sign * points[:, vertical]
                _draw(ax, h, v, style, seen)
            ax.set_xlim(-reach, reach)
            ax.set_ylim(low - 0.08, high + 0.08)
            ax.set_aspect("equal", adjustable="box")
            if column:
                ax.tick_params(labelleft=False)
            ax.grid(alpha=0.25)
            ax.tick_params(labelsize=8)
            if row == 0:
                ax.set_title(f"frame {first_frame + frame}\n{frame / fps:.2f} s", fontsize=9)
            ax.set_xlabel(f"{h_name} (m)", fontsize=8)
        axes[row, 0].set_ylabel(f"{view} view: lab {'+' if sign > 0 else '-'}"
                                f"{'XYZ'[vertical]} up (m)", fontsize=9)
    handles = [_legend_handle(style) for style in ("tree", "measured", "unmeasured")]
    figure.legend(handles=handles, loc="outside lower center", ncols=3, frameon=False,
                  fontsize=9)
    figure.suptitle(_titled(title, "fitted tree (lines) over the measured joint centres "
                            "(rings); left blue, right red"), fontsize=11)
    return figure


def _draw(ax, h: np.ndarray, v: np.ndarray, style: str, seen: np.ndarray) -> None:
    """The tree's segments (grey and dashed where the child was not measured: the fit's
    guess, not a measurement), or the measured centres as rings."""
    if style == "tree":
        for child, parent in enumerate(PARENT_INDEX):
            if parent < 0:
                continue
            if seen[child]:
                ax.plot(h[[parent, child]], v[[parent, child]],
                        color=_SIDE_COLOUR[side(NODES[child])], lw=2.2, solid_capstyle="round")
            else:
                ax.plot(h[[parent, child]], v[[parent, child]], color=UNMEASURED, lw=1.6,
                        ls="--")
        ax.plot(h, v, "o", ms=2.5, color="#111111")
    else:
        colours = [_SIDE_COLOUR[side(node)] for node in NODES]
        ax.scatter(h, v, s=34, facecolors="none", edgecolors=colours, linewidths=1.0)


def _legend_handle(style: str):
    from matplotlib.lines import Line2D

    if style == "tree":
        return Line2D([], [], color="#333333", lw=2.2, marker="o", ms=2.5, label="fitted tree")
    if style == "unmeasured":
        return Line2D([], [], color=UNMEASURED, lw=1.6, ls="--",
                      label="segment to a joint not measured in that frame")
    return Line2D([], [], ls="none", marker="o", ms=6, mfc="none", mec="#333333",
                  label="measured joint centre")


def _horizontal(points: np.ndarray, vertical: int, sign: float):
    """The side view's and front view's horizontal axes, each as (axis, sign, name).

    The lateral axis is the one closer to the hips' left-to-right line (so the
    side view looks along it), forward the other one, signed so the subject
    faces right in the side view and its right is on the viewer's left in the
    front view.
    """
    others = [axis for axis in range(3) if axis != vertical]
    hips = points[:, INDEX["right_hip"]] - points[:, INDEX["left_hip"]]
    hips = hips[np.all(np.isfinite(hips), axis=1)]
    across = np.median(hips, axis=0) if len(hips) else np.full(3, np.nan)
    if not np.all(np.isfinite(across)) or not np.any(across[others]):
        across = np.zeros(3)
        across[others[0]] = 1.0
    lateral = max(others, key=lambda axis: abs(across[axis]))
    forward = next(axis for axis in others if axis != lateral)
    up = np.zeros(3)
    up[vertical] = sign
    facing = np.cross(up, across)  # right-handed lab: up x right = forward
    f_sign = 1.0 if facing[forward] >= 0 else -1.0
    l_sign = -1.0 if across[lateral] >= 0 else 1.0
    return ((forward, f_sign, f"lab {'+' if f_sign > 0 else '-'}{'XYZ'[forward]}"),
            (lateral, l_sign, f"lab {'+' if l_sign > 0 else '-'}{'XYZ'[lateral]}"))


def _strip_frames(fitted: np.ndarray) -> list[int]:
    """``STRIP`` frames spread over the trial, among those with the whole tree fitted."""
    whole = np.flatnonzero(np.all(np.isfinite(fitted), axis=(1, 2)))
    if whole.size == 0:
        whole = np.flatnonzero(np.any(np.isfinite(fitted[..., 0]), axis=1))
    if whole.size == 0:
        return []
    picks = np.linspace(0, whole.size - 1, min(STRIP, whole.size)).round().astype(int)
    return [int(whole[i]) for i in picks]


def _centre(fitted: np.ndarray, measured: np.ndarray, horizontal: int) -> float:
    values = np.concatenate((fitted[:, horizontal], measured[:, horizontal]))
    values = values[np.isfinite(values)]
    return float((values.min() + values.max()) / 2) if values.size else 0.0


def _reach(fitted: np.ndarray, measured: np.ndarray, frames: Sequence[int],
           horizontals: Sequence[int]) -> float:
    """Half the widest horizontal extent in any panel, so every panel has one scale."""
    widest = 0.2
    for frame in frames:
        for horizontal in horizontals:
            values = np.concatenate((fitted[frame, :, horizontal], measured[frame, :, horizontal]))
            values = values[np.isfinite(values)]
            if values.size:
                widest = max(widest, float(values.max() - values.min()) / 2 + 0.08)
    return widest


def _titled(title: str, words: str) -> str:
    return f"{title}: {words}" if title else words[0].upper() + words[1:]


def _colour(node: str) -> str:
    return _PALETTE[side(node)][_SHADES[node.removeprefix("left_").removeprefix("right_")]]


def save_png(canvas_type, figure, path: Path) -> Path:
    """The figure drawn as PNG, then written whole or not at all (``write_atomic``)."""
    canvas_type(figure)
    image = io.BytesIO()
    figure.savefig(image, format="png")
    return write_atomic(path, image.getvalue())
