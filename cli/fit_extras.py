"""The fit's optional outputs: ``--motion-out FILE.toml`` and ``--plot DIR``.

Checked before the fit (so a typo or a missing matplotlib costs nothing and
writes nothing), written after it from the one ``FitResult``.
"""

from __future__ import annotations

import argparse
import math

from ..core.errors import ArmsAnimationError
from ..core.paths import check_output_dir, check_output_path


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--motion-out", metavar="FILE.toml",
                   help="also save the fitted animation as a motion file that generate "
                   "reloads (the subject's offsets and root translation included)")
    p.add_argument("--motion-tolerance", type=float, default=0.0, metavar="DEG",
                   help="with --motion-out: thin the keys so SLERP between them stays within "
                   "DEG degrees of the fit at every frame (root within 1 mm); default 0: a key "
                   "at every frame")
    p.add_argument("--plot", metavar="DIR",
                   help="write error.png (per-joint error over time) and sticks.png (the "
                   "fitted tree over the measured joint centres) into DIR (needs matplotlib)")


def check(args: argparse.Namespace) -> None:
    """Refuse unusable outputs before any work."""
    tolerance = args.motion_tolerance
    if not math.isfinite(tolerance) or tolerance < 0:
        raise ArmsAnimationError(f"{tolerance!r} must be a number of degrees >= 0",
                                 option="motion_tolerance")
    if tolerance and not args.motion_out:
        raise ArmsAnimationError("a tolerance applies only to a saved motion file",
                                 option="motion_out")
    if args.motion_out:
        check_output_path(args.motion_out, ".toml", option="motion_out")
    if args.plot:
        from .plots import check_matplotlib

        check_matplotlib()
        check_output_dir(args.plot, option="plot")


def write(args: argparse.Namespace, result, title: str = "") -> list[str]:
    """The motion file and the plots of one ``FitResult``; the lines to print."""
    lines = []
    animation = result.animation
    if args.motion_out:
        from ..core.motion_save import save

        for warning in save(animation, args.motion_out, args.motion_tolerance):
            lines.append(f"warning: {args.motion_out}: {warning}")
        lines.append(f"{args.motion_out}: the fit as a motion file"
                     + (f", keys within {args.motion_tolerance:g} deg"
                        if args.motion_tolerance else ", a key at every frame"))
    if args.plot:
        from .plots import write_plots

        written = write_plots(args.plot, animation.positions, result.centres.positions,
                              animation.fps, first_frame=animation.first_frame,
                              up=animation.screen[1], title=title)
        lines.append(f"{args.plot}: " + ", ".join(path.name for path in written))
    return lines
