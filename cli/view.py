"""``view FILE.c3d [--fit] [--output PAGE.html] [--open]``: one offline HTML page of a C3D file.

Any C3D file: a recording, a fitted file, a ``generate`` output. ``--fit``
fits the recording on the way (the ``fit`` options apply) and draws the
fitted skeleton and its angles over the markers. The page needs no server
and makes no request; docs/viewer.md says what it shows and its keys.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add(commands) -> None:
    p = commands.add_parser("view", help="write one offline HTML page showing a C3D file")
    p.add_argument("file", help="a C3D file: a recording, a fitted file, a generate output")
    p.add_argument("--output", "-o", metavar="PAGE.html",
                   help="the page to write (default: the file's name with .html, here)")
    p.add_argument("--open", action="store_true", help="open the page in a web browser")
    p.add_argument("--fit", action="store_true",
                   help="fit the model to the recording and show the fit with it")
    fit = p.add_argument_group("fit options (with --fit; as for the fit command)")
    fit.add_argument("--markers", default="auto", metavar="auto|NAME|MAP.toml",
                     help="which markers make the joint centres (docs/marker-sets.md)")
    fit.add_argument("--static", metavar="STATIC.c3d",
                     help="take the subject's offsets from this standing trial")
    fit.add_argument("--marker-diameter", type=_millimetres, metavar="MM",
                     help="marker diameter in mm (default: the file's PROCESSING value)")
    fit.add_argument("--refine", action="store_true", help="refine by least squares")
    fit.add_argument("--fill-gaps", type=int, default=0, metavar="N",
                     help="interpolate gaps of at most N frames in the joint centres")
    fit.add_argument("--lowpass", type=float, default=0.0, metavar="HZ",
                     help="zero-lag Butterworth low-pass of the joint centres")
    fit.add_argument("--clamp", action="store_true",
                     help="limit articulations to the anatomical ranges")
    p.set_defaults(run=run)


def _millimetres(text: str) -> float:
    from .fit import _millimetres as millimetres

    return millimetres(text)


def run(args: argparse.Namespace) -> int | None:
    from ..core.c3d import read_c3d
    from ..core.paths import check_output_file, write_atomic
    from ..core.viewer import build_page, scene_of

    source = Path(args.file)
    output = check_output_file(args.output or Path(source.name).with_suffix(".html"),
                               (".html", ".htm"), option="output")
    recording = read_c3d(source)
    fitted, angles = _fit(recording, args) if args.fit else (None, None)
    scene = scene_of(recording, fitted, angles, title=source.name)
    for warning in scene.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    write_atomic(output, build_page(scene, _version()))
    if args.open and not _open(output):
        print(f"error: {output} written, but no web browser was found to open it: open "
              f"{output.as_uri()} in one", file=sys.stderr)
        return 2
    print(f"{output}: {scene.frames} frames at {scene.rate:g} Hz, "
          + ", ".join(f"{len(g.labels)} {g.name}" for g in scene.groups)
          + (f", {len(scene.plates)} force plate(s)" if scene.plates else "")
          + (f", {len(scene.curves)} angle curves" if scene.curves else ""))
    return None


def _fit(recording, args: argparse.Namespace):
    """The fit command's core call, and the clinical angles of the fitted articulations."""
    from ..core.angles import clinical_angles
    from ..core.c3d import read_c3d
    from ..core.fit import fit

    static = read_c3d(args.static) if args.static else None
    result = fit(recording, markers=args.markers, static=static,
                 marker_diameter=args.marker_diameter, refine=args.refine,
                 fill_gaps=args.fill_gaps, lowpass=args.lowpass, clamp=args.clamp)
    for warning in result.report.get("warnings", ()):
        print(f"warning: {warning}", file=sys.stderr)
    animation = result.animation
    return animation, clinical_angles(animation.articulations, up=animation.screen[1])


def _open(output: Path) -> bool:
    import webbrowser

    try:
        return bool(webbrowser.open(output.as_uri()))
    except webbrowser.Error:
        return False


def _version() -> str:
    from . import version

    return version()
