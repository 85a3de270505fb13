"""``info FILE.c3d``: summarise any C3D file, ours or a real recording."""

from __future__ import annotations

import argparse


def add(commands) -> None:
    p = commands.add_parser("info", help="summarise any C3D file")
    p.add_argument("file", help="a C3D file")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from ..core.info import format_summary, read_summary

    print(format_summary(read_summary(args.file)))
