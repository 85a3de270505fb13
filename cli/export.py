"""``export INPUT --output FILE [--to FORMAT]``: a motion or a recording out to other tools.

INPUT is a built-in motion's name, a motion file, or a C3D file (a recording
of markers, or a fitted file of ours), which is fitted on the way with the
same options as ``fit``. The format is FILE's extension unless ``--to`` says;
both must agree. Everything is checked before the work, so a typo writes nothing.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..core.counts import counted
from ..core.errors import ArmsAnimationError
from . import fit as fit_command

FORMATS = {"bvh": ".bvh", "trc": ".trc", "mot": ".mot", "osim": ".osim", "csv": ".csv"}
WITH_MARKERS = ("trc", "csv")


def add(commands) -> None:
    p = commands.add_parser("export", help="write a motion or a fitted recording as BVH, "
                            "OpenSim (.trc, .mot, .osim) or CSV")
    p.add_argument("input", help="'bending', 'lifting', a motion file, or a C3D recording "
                   "(fitted on the way) or fitted file")
    p.add_argument("--output", "-o", required=True, metavar="FILE",
                   help="the file to write: .bvh, .trc, .mot, .osim or .csv")
    p.add_argument("--to", choices=sorted(FORMATS), help="the format (default: from FILE's "
                   "extension, which must then agree)")
    p.add_argument("--with-markers", action="store_true",
                   help="with a recording, to .trc or .csv: also the recording's own markers")
    motion = p.add_argument_group("a motion (as generate takes it)")
    motion.add_argument("--stature", type=float, help="body height in metres")
    motion.add_argument("--fps", type=float, help="frame rate (keys are rescaled in time)")
    motion.add_argument("--frames", type=int, help="frame count (keys are rescaled in time)")
    recording = p.add_argument_group("a recording (as fit takes it; --clamp also a motion)")
    fit_command.add_options(recording)
    p.set_defaults(angles=False)  # the clinical angles belong to the fitted C3D, not here
    p.set_defaults(run=run)


def choose_format(output: str, to: str | None) -> str:
    """The format from ``--to`` and the file's extension, refusing any disagreement."""
    suffix = Path(output).suffix.lower()
    by_suffix = {v: k for k, v in FORMATS.items()}.get(suffix)
    if to is None and by_suffix is None:
        raise ArmsAnimationError(f"{output}: unknown export format {suffix or '(none)'!r}; "
                                 "name the file .bvh, .trc, .mot, .osim or .csv", option="to")
    if to is not None and suffix != FORMATS[to]:
        raise ArmsAnimationError(f"{output}: the extension {suffix or '(none)'!r} contradicts "
                                 f"the format {to} (expected {FORMATS[to]})", option="to")
    return to or by_suffix


def run(args: argparse.Namespace) -> None:
    from ..core.paths import check_output_file

    kind = choose_format(args.output, args.to)
    output = check_output_file(args.output, (FORMATS[kind],), option="output", absolute=False)
    is_c3d = Path(args.input).suffix.lower() == ".c3d"
    if args.with_markers and not (is_c3d and kind in WITH_MARKERS):
        raise ArmsAnimationError("the recording's markers go only from a C3D file to .trc or "
                                 ".csv", option="with_markers")
    if is_c3d and Path(args.input).resolve() == output.resolve():
        raise ArmsAnimationError(f"{output}: is the input itself", option="output")
    animation, markers = _fitted(args) if is_c3d else (_motion(args), None)
    warnings = write(output, kind, animation, markers)
    for warning in warnings:
        print(f"warning: {warning}", file=sys.stderr)
    print(f"{output}: {counted(animation.frames, 'frame')} at {animation.fps:g} fps as {kind}")


def write(output: Path, kind: str, animation, markers=None) -> tuple[str, ...]:
    """The one core writer of ``kind``; the warnings it gave."""
    if kind == "bvh":
        from ..core.writers.bvh import write_bvh

        return write_bvh(output, animation)
    if kind == "trc":
        from ..core.writers.trc import write_trc

        return write_trc(output, animation, markers)
    if kind == "mot":
        from ..core.writers.mot import write_mot

        return write_mot(output, animation)
    if kind == "osim":
        from ..core.writers.osim import write_osim

        return write_osim(output, animation)
    from ..core.writers.csv import write_csv

    return write_csv(output, animation, markers)


def _motion(args: argparse.Namespace):
    from ..core.pipeline import build

    given = [f"--{o.replace('_', '-')}" for o in ("static", "refine") if getattr(args, o)]
    if given:
        raise ArmsAnimationError(f"{args.input}: {', '.join(given)} apply only to a C3D "
                                 "recording")
    return build(args.input, stature=args.stature, fps=args.fps, frames=args.frames,
                 clamp=args.clamp)


def _fitted(args: argparse.Namespace):
    from ..core.c3d import read_c3d
    from ..core.fit import fit

    if args.stature is not None or args.fps is not None or args.frames is not None:
        raise ArmsAnimationError(f"{args.input}: a stature, rate or frame count applies only "
                                 "to a motion; a recording has its own", option="stature")
    options = fit_command.options_from(args)
    recording = read_c3d(args.input)
    result = fit(recording, options)
    markers = None
    if args.with_markers:  # the recording's markers, not its model outputs nor our labels
        from ..core.skeleton import LABELS

        markers = {label: recording.points[:, k] for k, label in enumerate(recording.labels)
                   if recording.types[k] == "marker" and label.upper() not in LABELS}
    return result.animation, markers
