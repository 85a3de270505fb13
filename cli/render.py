"""``render``: the model's animation rendered headless, as ``scripts/render_frames.py`` does.

Needs Blender's ``bpy`` module (the ``blender`` extra); without it, one line says so.
"""

from __future__ import annotations

import argparse
import sys

from ..addon import headless


def add(commands) -> None:
    p = commands.add_parser("render", help="render the animation to PNG frames or a video "
                            "(needs the blender extra: bpy)")
    headless.add_options(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    headless.require_blender()
    plan = headless.make_plan(args)
    try:
        headless.run_plan(plan)
    except RuntimeError as error:  # Blender's own failure: one line, exit 1 (nothing to fix)
        print(f"error: {error}".splitlines()[0], file=sys.stderr)
        raise SystemExit(1) from None
