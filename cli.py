"""Command line: ``arms-animation generate | info | demo`` (also ``python -m arms_animation``).

Bad input ends with one line ``error: ...`` on stderr and exit 2, never a
traceback, and no output file created or changed.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from .core.errors import ArmsAnimationError

EXIT_BAD_INPUT = 2


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2, like every other bad input
        self.exit(EXIT_BAD_INPUT, f"error: {message} (see {self.prog} --help)\n")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="arms-animation",
        description="The 15-joint hierarchical human model of Skublewska-Paszowska and Smolka "
        "(2014): arm animations with quaternions and SLERP, written as C3D files.",
    )
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    generate = commands.add_parser("generate", help="write a motion to a C3D file")
    generate.add_argument("motion", help="'bending', 'lifting', or the path of a motion file")
    generate.add_argument("--output", "-o", required=True, help="the C3D file to write")
    generate.add_argument("--stature", type=float, help="body height in metres (default: "
                          "the motion file's, else 1.75)")
    generate.add_argument("--fps", type=float, help="frame rate (keys are rescaled in time)")
    generate.add_argument("--frames", type=int, help="frame count (keys are rescaled in time)")
    generate.add_argument("--clamp", action="store_true",
                          help="limit out-of-range keys to the anatomical range, with a warning, "
                          "instead of refusing them")

    info = commands.add_parser("info", help="summarise any C3D file")
    info.add_argument("file", help="a C3D file")

    demo = commands.add_parser("demo", help="write both paper animations as C3D files")
    demo.add_argument("--out", default="out", help="directory for bending.c3d and lifting.c3d")
    demo.add_argument("--stature", type=float, help="body height in metres (default 1.75)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "generate":
            _generate(args.motion, Path(args.output), args.stature, args.fps, args.frames,
                      args.clamp)
        elif args.command == "info":
            from .core.info import format_summary, read_summary

            print(format_summary(read_summary(args.file)))
        else:
            _demo(Path(args.out), args.stature)
    except ArmsAnimationError as error:
        print(f"error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    return 0


def _generate(motion: str, output: Path, stature: float | None, fps: float | None,
              frames: int | None, clamp: bool) -> None:
    from .core.c3d_writer import write_c3d
    from .core.paths import check_output_path
    from .core.pipeline import build

    check_output_path(output)  # before the work, so a typo costs nothing
    animation = build(motion, stature=stature, fps=fps, frames=frames, clamp=clamp)
    for warning in animation.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    write_c3d(output, animation.positions, animation.fps)
    print(f"{output}: {animation.name}, {animation.frames} frames at {animation.fps:g} fps, "
          f"stature {animation.stature:g} m")


def _demo(out: Path, stature: float | None) -> None:
    from .core.motion import BUILTIN

    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise ArmsAnimationError(f"{out}: cannot create the output directory ({error})") from None
    for name in BUILTIN:
        _generate(name, out / f"{name}.c3d", stature, None, None, False)


if __name__ == "__main__":
    sys.exit(main())
