"""``demo --out DIR``: both paper animations as C3D files."""

from __future__ import annotations

import argparse

from .generate import write


def add(commands) -> None:
    p = commands.add_parser("demo", help="write both paper animations as C3D files")
    p.add_argument("--out", default="out", help="directory for bending.c3d and lifting.c3d")
    p.add_argument("--stature", type=float, help="body height in metres (default 1.75)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from ..core.motion import BUILTIN
    from ..core.paths import make_output_dir
    from ..core.pipeline import build

    for name in BUILTIN:  # every check first: a bad --stature makes no folder
        build(name, stature=args.stature)
    out = make_output_dir(args.out, option="out")  # one level, never a tree: typos cost nothing
    for name in BUILTIN:
        write(name, out / f"{name}.c3d", args.stature)
