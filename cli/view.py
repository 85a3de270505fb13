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

from ..core.counts import counted
from .fit import add_options as add_fit_options
from .fit import options_from


def add(commands) -> None:
    p = commands.add_parser("view", help="write one offline HTML page showing a C3D file")
    p.add_argument("file", help="a C3D file: a recording, a fitted file, a generate output")
    p.add_argument("--output", "-o", metavar="PAGE.html",
                   help="the page to write (default: the file's name with .html, here)")
    p.add_argument("--open", action="store_true", help="open the page in a web browser")
    p.add_argument("--fit", action="store_true",
                   help="fit the model to the recording and show the fit with it")
    add_fit_options(p.add_argument_group("fit options (with --fit; as for the fit command)"))
    p.set_defaults(run=run, angles=True)  # the page shows the fit's angles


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
    print(f"{output}: {counted(scene.frames, 'frame')} at {scene.rate:g} Hz, "
          + ", ".join(f"{len(g.labels)} {g.name}" for g in scene.groups)
          + (f", {len(scene.plates)} force plate(s)" if scene.plates else "")
          + (f", {len(scene.curves)} angle curves" if scene.curves else ""))
    return None


def _fit(recording, args: argparse.Namespace):
    """The fit command's core call, and Plug-in Gait's angles of the fitted tree."""
    from ..core.angles import animation_angles
    from ..core.fit import fit

    result = fit(recording, options_from(args))
    for warning in result.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    animation = result.animation
    return animation, animation_angles(animation)


def _open(output: Path) -> bool:
    import webbrowser

    try:
        return bool(webbrowser.open(output.as_uri()))
    except webbrowser.Error:
        return False


def _version() -> str:
    from ..core.version import version

    return version()
