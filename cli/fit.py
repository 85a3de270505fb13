"""``fit RECORDING.c3d --output FITTED.c3d``: the model fitted to a recording of markers.

Prints the short table of the fit (marker set, frames, per-joint error,
segments); ``--report`` writes the same as JSON. With ``--output-dir`` the
same options fit many recordings (``batch``); ``--motion-out`` and ``--plot``
live in ``fit_extras``.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from dataclasses import replace
from pathlib import Path

from ..core.counts import counted
from ..core.coverage import HALF
from ..core.errors import ArmsAnimationError
from ..core.fit_options import FitOptions
from ..core.fit_report import FitReport
from ..core.mapping import HIPS
from ..core.marker_sets import MARKER_SETS
from . import batch, fit_extras
from .marker_list import listing


def add(commands) -> None:
    p = commands.add_parser("fit", help="fit the model to a C3D recording of markers")
    p.add_argument("recording", nargs="*",
                   help="the C3D recording (with --output-dir: files, directories, globs)")
    p.add_argument("--output", "-o", metavar="FITTED.c3d",
                   help="the fitted C3D file: our 15 joints in the recording's lab frame")
    add_options(p)
    p.add_argument("--report", metavar="REPORT.json", help="also write the report as JSON")
    p.add_argument("--angles", action="store_true",
                   help="also write Plug-in Gait's 26 angle outputs into the fitted C3D: "
                   "from its markers where the recording has them, else from the fitted "
                   "tree's segments (docs/plug-in-gait.md)")
    add_keep_options(p)
    fit_extras.add_arguments(p)
    batch.add_arguments(p)
    p.set_defaults(run=run)


def add_options(p) -> None:
    """The fit's own options, shared by every command that fits (fit, view, export)."""
    p.add_argument("--markers", default="auto", metavar="auto|NAME|MAP.toml",
                   help="which markers make the joint centres: auto (from the labels), a "
                   f"marker set ({', '.join(MARKER_SETS)}), or a mapping file "
                   "(docs/marker-sets.md); fit --markers list prints every set and what it "
                   "requires")
    p.add_argument("--hips", choices=HIPS, default=None,
                   help="functional: measure the hip centres from the pelvis and thigh "
                   "markers' motion (SCoRE or a sphere fit); regression: the marker set's rule "
                   "(default: the mapping file's choice, else regression, OptiTrack's "
                   "clusters functional)")
    p.add_argument("--functional-trial", metavar="FILE.c3d",
                   help="with --hips functional: measure the hips over this calibration trial "
                   "of the same subject (default: over the recording itself)")
    p.add_argument("--static", metavar="STATIC.c3d",
                   help="take the subject's offsets from this standing trial of the subject")
    p.add_argument("--marker-diameter", type=_millimetres, metavar="MM",
                   help="marker diameter in mm (default: the file's PROCESSING value)")
    p.add_argument("--refine", action="store_true",
                   help="refine the closed form by least squares (slower, a little closer)")
    p.add_argument("--fill-gaps", type=int, default=0, metavar="N",
                   help="interpolate gaps of at most N frames in the joint centres")
    p.add_argument("--lowpass", type=float, default=0.0, metavar="HZ",
                   help="zero-lag 4th-order Butterworth low-pass of the joint centres "
                   "(6 is a usual choice for walking)")
    p.add_argument("--clamp", action="store_true",
                   help="limit articulations to the anatomical ranges (reported either way)")
    p.add_argument("--subject", metavar="FILE.vsk",
                   help="the subject's measurements from a Vicon subject file")
    p.add_argument("--measurements", type=_measurements, metavar="NAME=VALUE,...",
                   help="subject measurements over every other source, PROCESSING's names in "
                   "mm or radians (LLegLength=940,RLegLength=938)")
    p.add_argument("--calibration", action="store_true",
                   help="the recording is a standing trial: compute its static offsets, print "
                   "them and write them to the fitted file's PROCESSING group")
    p.add_argument("--foot-flat", action="store_true",
                   help="the subject's foot-flat option, where static offsets are computed "
                   "(with --calibration or --static)")


def add_keep_options(p) -> None:
    """What of the recording the fitted C3D keeps (fit and its batches: the commands that
    write one)."""
    p.add_argument("--no-recording", dest="keep_recording", action="store_false",
                   help="write our points alone: leave out the recording's markers, analog "
                   "channels and force platforms, which the fitted C3D keeps by default")
    p.add_argument("--keep-outputs", action="store_true",
                   help="also keep the recording's own model outputs (its angles, forces, "
                   "moments, powers, Plug-in Gait's segment points such as PELO)")


def keep_from(args: argparse.Namespace):
    """The fitted file's ``KeepOptions`` as the command line gave them."""
    from ..core.writers.kept_recording import KeepOptions

    return KeepOptions(recording=args.keep_recording, outputs=args.keep_outputs)


def run(args: argparse.Namespace) -> int | None:
    if args.markers.lower() == "list":
        print(listing())
        return None
    if not args.recording:
        raise ArmsAnimationError("no recording given (or --markers list for the known sets)")
    options = options_from(args)  # every option checked before any file is read
    keep = keep_from(args)
    if args.output_dir:
        return batch.from_args(args, options, keep)
    batch.check_inputs(options)  # a named file that is missing is refused even where unused
    from ..core.fit import fit
    from ..core.paths import check_output_path, write_atomic
    from ..core.writers.c3d import write_animation

    if len(args.recording) > 1:
        raise ArmsAnimationError(f"{len(args.recording)} recordings given: fit one at a time, "
                                 "or give --output-dir for a batch")
    if not args.output:
        many = args.recording[0]
        if os.path.isdir(many) or any(c in many for c in "*?["):
            raise ArmsAnimationError(f"{many}: a directory or a pattern is a batch: give "
                                     "--output-dir DIR (or --output FILE.c3d for one recording)")
        raise ArmsAnimationError("no output file given", option="output")
    if args.jobs != 1 or args.scheduler:
        raise ArmsAnimationError("processes and a Dask scheduler apply only to a batch",
                                 option="output_dir")
    _not_an_input(args)
    output = check_output_path(args.output, option="output")
    if args.report:
        check_output_path(args.report, ".json", option="report")
    fit_extras.check(args)
    result = fit(args.recording[0], options)
    for warning in result.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    said = write_animation(output, result.animation, angles=result.angles or options.angles,
                           keep=keep)
    for warning in said:
        print(f"warning: {warning}", file=sys.stderr)
    if args.report:
        report = replace(result.report, warnings=(*result.report.warnings, *said))
        write_atomic(Path(args.report), report.to_json())
    lines = fit_extras.write(args, result, title=Path(args.recording[0]).name)
    print(table(result.report, output))
    for line in plugin_gait_lines(result.report):
        print(line)
    for line in lines:
        print(line)
    return None



def options_from(args: argparse.Namespace) -> FitOptions:
    """The fit's options as the command line gave them."""
    return FitOptions(markers=args.markers, static=args.static,
                      marker_diameter=args.marker_diameter, refine=args.refine,
                      fill_gaps=args.fill_gaps, lowpass=args.lowpass, clamp=args.clamp,
                      angles=args.angles, subject=args.subject, measurements=args.measurements,
                      calibration=args.calibration, foot_flat=args.foot_flat,
                      hips=args.hips, functional_trial=args.functional_trial)


def _not_an_input(args: argparse.Namespace) -> None:
    """Refuse an output that is one of the inputs: writing it would destroy what it comes from."""
    inputs = {"recording": args.recording[0], "static trial": args.static,
              "subject file": args.subject, "mapping file": args.markers,
              "functional trial": args.functional_trial}
    for option in ("output", "report", "motion_out"):
        target = getattr(args, option, None)
        if not target or not os.path.exists(target):
            continue
        for what, given in inputs.items():
            if given and os.path.isfile(given) and os.path.samefile(target, given):
                raise ArmsAnimationError(f"{target}: is the {what} itself; choose another "
                                         "output file", option=option)


def table(report: FitReport, output: Path | str) -> str:
    """The short table: marker set, frames, per-joint error, segments."""
    options = report.options
    lines = [f"{output}: {report.summary}"]
    if options.fill_gaps:
        lines.append(f"gaps of up to {options.fill_gaps} frames filled: "
                     f"{report.filled_samples} samples")
    if options.lowpass:
        lines.append(f"low-pass {options.lowpass:g} Hz (4th-order zero-lag Butterworth)")
    lines.append(f"{'joint':<6} {'RMSE mm':>8} {'max mm':>8}  rule")
    for label, joint in report.joints.items():
        lines.append(f"{label:<6} {joint.rmse_mm:8.2f} {joint.max_mm:8.2f}  "
                     f"{report.rules.get(label, '')}".rstrip())
    if report.rmse_mm is not None:
        thin = report.measured.count < HALF
        lines.append(f"RMSE {report.rmse_mm:.2f} mm over the limb joints, "
                     f"{report.rmse_all_mm:.2f} mm over all"
                     + (f": over the {report.measured.count} of the 15 joints measured alone,"
                        " the rest are the tree's guess" if thin else ""))
    lines.append(f"{'segment':<10} {'length mm':>10} {'spread mm':>10}")
    for name, segment in report.segments.items():
        spread = segment.spread_mm
        lines.append(f"{name:<10} {segment.length_mm:10.1f} "
                     f"{'-' if spread is None else format(spread, '.1f'):>10}")
    clamped = ", clamped" if options.clamp else ""
    for node, found in report.out_of_range.items():
        lines.append(f"out of range: {node} in {counted(found.frames, 'frame')}{clamped} (first "
                     f"{found.first_frame}: {found.first})")
    if report.left_out:
        lines.append("left out: " + ", ".join(f"{label} {counted(n, 'frame')}"
                                              for label, n in report.left_out.items()))
    return "\n".join(lines)


def plugin_gait_lines(report: FitReport) -> list[str]:
    """Plug-in Gait's angles in a line, and a calibration's static offsets (radians)."""
    pig = report.plugin_gait
    if pig is None:
        return []
    lines = []
    if report.options.angles:
        lines.append(f"angles: {len(pig.from_markers)} Plug-in Gait outputs from markers, "
                     f"{len(pig.from_tree)} from the fitted tree, "
                     f"{26 - len(pig.from_markers) - len(pig.from_tree)} left out")
    if report.options.calibration and pig.static_offsets:
        lines.append("static offsets (rad, written to PROCESSING): " + ", ".join(
            f"{name} {value:.6f}" for name, value in pig.static_offsets.items()))
    return lines


def _measurements(text: str) -> dict[str, float]:
    """``NAME=VALUE,NAME=VALUE`` as a dict of numbers (names are checked by the core)."""
    values = {}
    for item in text.split(","):
        name, sep, value = item.partition("=")
        try:
            number = float(value)
        except ValueError:
            number = math.nan
        if not sep or not name.strip() or not math.isfinite(number):
            raise argparse.ArgumentTypeError(f"{item!r} is not NAME=NUMBER")
        values[name.strip()] = number
    return values


def _millimetres(text: str) -> float:
    """A marker diameter in mm on the command line, in metres for the core."""
    value = float(text)
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not a diameter in mm")
    return value / 1000.0
