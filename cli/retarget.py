"""``retarget TAKE --character CHARACTER --output OUT.blend``: a take baked onto a character.

TAKE is a C3D recording (fitted on the way, with ``fit``'s options) or a
fitted file of ours; CHARACTER a ``.blend`` (opened) or an ``.fbx``, ``.glb``
or ``.gltf`` (imported with Blender's own importers). Every option and file
is checked, and the take fitted, before Blender reads any file; the rig's own
refusals (no recognisable bones, a map's bones it lacks, a take of one frame)
come before the save. Either way: one ``error: ...`` line, exit 2, nothing
written. The bake is the add-on's (``addon.retarget_headless.run_plan``).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from ..core.bone_maps import BUILT_IN, BoneMap
from ..core.errors import ArmsAnimationError
from . import fit as fit_command

if TYPE_CHECKING:
    from ..addon.retarget_headless import RetargetPlan

AUTO = "AUTO"
# The retarget's own settings, in the add-on's words -> this command's (None: TAKE itself).
_OPTIONS = {"source": None, "target": "armature", "bone_map": "bone_map"}


def add(commands) -> None:
    p = commands.add_parser("retarget", help="bake a take onto your own character (a .blend, "
                            "FBX or glTF rig) into a .blend (needs the blender extra: bpy)")
    p.add_argument("take", metavar="TAKE", help="a C3D recording (fitted on the way) or a "
                   "fitted C3D file of ours")
    p.add_argument("--character", required=True, metavar="CHARACTER",
                   help="the character: a .blend (opened), or an .fbx, .glb or .gltf "
                   "(imported into an empty scene)")
    p.add_argument("--output", "-o", required=True, metavar="OUT.blend",
                   help="the .blend to write: the character with the baked action, and the take")
    p.add_argument("--armature", metavar="NAME",
                   help="the character's armature when its scene holds several")
    p.add_argument("--bone-map", default=AUTO,
                   metavar="AUTO|" + "|".join(BUILT_IN) + "|MAP.toml|MAP.json",
                   help="which bone is which node: AUTO (recognised from the rig's names), a "
                   "built-in map, or a bone map file (default AUTO)")
    p.add_argument("--follow-take", action="store_true",
                   help="walk the way the take walks in the world, not along the character's "
                   "own forward")
    fit_command.add_options(p.add_argument_group("a recording (as fit takes it)"))
    p.set_defaults(run=run, angles=False)  # the bake needs no clinical angles


def run(args: argparse.Namespace) -> None:
    from ..addon.retarget_headless import run_plan

    _require_blender()
    plan = make_plan(args)
    try:
        done = run_plan(plan)
    except ArmsAnimationError as error:  # the add-on's setting names, as this command's flags
        raise ArmsAnimationError(str(error), option=_OPTIONS.get(error.option, error.option)
                                 ) from None
    except RuntimeError as error:  # Blender's own failure: one line, exit 1 (nothing to fix)
        print(f"error: {error}".splitlines()[0], file=sys.stderr)
        raise SystemExit(1) from None
    print(done.line())


def make_plan(args: argparse.Namespace) -> RetargetPlan:
    """Every file and option checked (a bone map file read), then the take fitted by the core
    (as ``fit`` and the add-on's importer fit it): nothing is written yet."""
    from ..addon.retarget_headless import CHARACTER_SUFFIXES, RetargetPlan
    from ..core.fit import fit
    from ..core.paths import check_output_file

    take = _existing(args.take, (".c3d",), "the take", None)
    character = _existing(args.character, CHARACTER_SUFFIXES, "the character", "character")
    output = check_output_file(args.output, (".blend",), option="output")
    for what, given in (("character", character), ("take", take)):
        if output.exists() and os.path.samefile(output, given):
            raise ArmsAnimationError(f"{output}: is the {what} itself; choose another output "
                                     "file", option="output")
    options = fit_command.options_from(args)
    bone_map = _bone_map(args.bone_map)
    fitted = fit(take, options)
    for warning in fitted.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    return RetargetPlan(take, fitted, character, output, args.armature, bone_map,
                        args.follow_take)


def _require_blender() -> None:
    """Refuse, in one line, a Python without ``bpy`` or a Blender older than 4.2."""
    try:
        import bpy
    except ImportError:
        raise ArmsAnimationError("retargeting needs Blender: install the bpy module (pip "
                                 "install 'arms-animation[blender]', Python 3.11)") from None
    from ..addon.compat import check_blender

    check_blender(bpy.app.version)


def _bone_map(name: str) -> BoneMap | None:
    """None for AUTO; a built-in map, or a map file read and checked now."""
    from ..core.bone_maps import bone_map

    if name.strip().upper() == AUTO:
        return None
    return bone_map(name)


def _existing(given: str, suffixes: tuple[str, ...], what: str, option: str | None) -> Path:
    path = Path(given).expanduser().absolute()
    if path.suffix.lower() not in suffixes:
        kinds = suffixes[0] if len(suffixes) == 1 else (
            f"{', '.join(suffixes[:-1])} or {suffixes[-1]}")
        raise ArmsAnimationError(f"{given}: {what} must be a {kinds} file", option=option)
    if not path.is_file():
        raise ArmsAnimationError(f"{given}: no such file ({what})", option=option)
    return path
