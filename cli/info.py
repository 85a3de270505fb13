"""``info FILE.c3d``: summarise any C3D file, ours or a real recording."""

from __future__ import annotations

import argparse
import sys


def add(commands) -> None:
    p = commands.add_parser("info", help="summarise any C3D file")
    p.add_argument("file", help="a C3D file")
    p.add_argument("--points", metavar="PATTERN",
                   help="only the points whose label matches PATTERN (a glob such as "
                   "'L*' or '*Angles', case-insensitive)")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object instead of the tables")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from ..core.info import format_summary, read_summary, summary_json

    summary = read_summary(args.file, args.points)
    for warning in summary.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    if args.json:
        import json

        print(json.dumps(summary_json(summary), indent=1))
    else:
        print(format_summary(summary))
