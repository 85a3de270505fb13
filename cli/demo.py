"""``demo --out DIR``: both paper animations as C3D files."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..core.errors import ArmsAnimationError
from .generate import write


def add(commands) -> None:
    p = commands.add_parser("demo", help="write both paper animations as C3D files")
    p.add_argument("--out", default="out", help="directory for bending.c3d and lifting.c3d")
    p.add_argument("--stature", type=float, help="body height in metres (default 1.75)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from ..core.motion import BUILTIN
    from ..core.pipeline import build

    out = Path(args.out)
    for name in BUILTIN:  # every check first: a bad --stature makes no folder
        build(name, stature=args.stature)
    if out.exists() and not out.is_dir():
        raise ArmsAnimationError(f"{out}: is a file, not a directory for the demo's files")
    if not out.parent.is_dir():  # one level is made, never a tree (a typo must cost nothing)
        raise ArmsAnimationError(f"{out}: its parent directory {out.parent} does not exist")
    try:
        out.mkdir(exist_ok=True)
    except OSError as error:
        raise ArmsAnimationError(f"{out}: cannot create the output directory "
                                 f"({error.strerror or error})") from None
    for name in BUILTIN:
        write(name, out / f"{name}.c3d", args.stature)
