"""``compare A.c3d B.c3d``: joint-angle RMS differences (and joint-centre RMSE) of two files.

Any file the reader reads: ours (with or without angles), a fitted recording,
a raw one (fitted on the way with the default options). The work is in
``core/compare.py``; this module checks the outputs first, prints the table,
writes ``--json`` and ``--plot``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

# Plug-in Gait's components: each output's signs are Nexus's (docs/plug-in-gait.md)
_COMPONENTS = ("x: sagittal", "y: frontal", "z: transverse")


def add(commands) -> None:
    # argparse declarations: alike in shape across the commands by nature
    p = commands.add_parser("compare", help="joint-angle and joint-position differences of two "
                            "C3D files")
    p.add_argument("first", metavar="A.c3d")
    p.add_argument("second", metavar="B.c3d")
    p.add_argument("--frames-as-is", action="store_true",
                   help="compare the frames both files number alike, not time normalised to "
                   "0-100 %% of each file")
    p.add_argument("--cycles", action="store_true",
                   help="also compare gait cycle by gait cycle, between the EVENT foot strikes "
                   "of both files")
    p.add_argument("--json", metavar="FILE.json", help="also write the figures as JSON")
    p.add_argument("--plot", metavar="DIR", help="write one PNG per joint into DIR: both files' "
                   "angle curves over each other (needs matplotlib)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from ..core import compare as core
    from ..core.paths import check_output_dir, check_output_file, write_atomic

    json_path = check_output_file(args.json, (".json",), option="json") if args.json else None
    if args.plot:
        from .plots import check_matplotlib

        check_matplotlib()
        plot_dir = check_output_dir(args.plot, option="plot")
    a, b = core.trial(args.first), core.trial(args.second)
    result = core.compare(a, b, frames_as_is=args.frames_as_is, cycles=args.cycles)
    if args.plot:
        written = plot(plot_dir, a, b, args.frames_as_is)
    if json_path is not None:
        write_atomic(json_path, json.dumps(result, indent=2) + "\n")
    print(core.table(result))
    if json_path is not None:
        print(f"{json_path}: the figures as JSON")
    if args.plot:
        print(f"{plot_dir}: {len(written)} plots")


def plot(folder: Path, a, b, frames_as_is: bool) -> list[Path]:
    """One PNG per angle label: the x, y, z curves of both files over each other."""
    from ..core.compare import curves, held
    from ..core.paths import make_output_dir
    from .plots import figure_classes, save_png

    canvas, figure_type = figure_classes()
    folder = make_output_dir(folder, option="plot")
    written = []
    for label in held(a, b):
        rows = 3
        figure = figure_type(figsize=(8, 2.4 * rows + 0.8), dpi=100, layout="constrained")
        axes = figure.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]
        for t, style, name in ((a, "-", "A"), (b, "--", "B")):
            x, values = curves(t, label, frames_as_is)
            for k, ax in enumerate(axes):
                ax.plot(x, values[:, k], style, lw=1.4, label=f"{name}: {Path(t.path).name}")
        for k, ax in enumerate(axes):
            ax.set_ylabel(f"{_COMPONENTS[k]} (deg)", fontsize=8)
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=8, frameon=False)
        axes[-1].set_xlabel("frame" if frames_as_is else "% of each file's duration")
        figure.suptitle(label, fontsize=11)
        written.append(save_png(canvas, figure, folder / f"{label}.png"))
    return written
