"""The headless retarget: a checked plan in, the character's .blend with the take baked out.

The command line (``arms-animation retarget``) checks every option and fits
the take first, then hands over a ``RetargetPlan``; nothing here parses
options or decides an exit status. The character is opened (a ``.blend``) or
imported into an empty scene by Blender's own importers (FBX, glTF), the take
comes in as the add-on's importer brings it, ``retarget`` bakes it, and the
scene is saved. Every refusal (no such armature, a bone map the rig lacks, a
take of one frame) comes before the save, so no file is written then. This
module imports without ``bpy``: only ``run_plan`` loads Blender.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from ..core.bone_maps import BoneMap
from ..core.errors import ArmsAnimationError
from ..core.fit import FitResult

# A character file's suffix -> the bundled add-on and its ``bpy.ops.import_scene`` operator.
IMPORTERS = {".fbx": ("io_scene_fbx", "fbx"), ".glb": ("io_scene_gltf2", "gltf"),
             ".gltf": ("io_scene_gltf2", "gltf")}
CHARACTER_SUFFIXES = (".blend", *IMPORTERS)


@dataclass(frozen=True)
class RetargetPlan:
    """What to bake and where, every path checked and the take already fitted."""

    take: Path  # the C3D file the fit came from (it names the take)
    fitted: FitResult
    character: Path  # a .blend, .fbx, .glb or .gltf
    output: Path  # the .blend to write
    armature: str | None = None  # the character's armature (None: the file's only one)
    bone_map: BoneMap | None = None  # None: recognised from the rig's bone names (AUTO)
    follow_take: bool = False


@dataclass(frozen=True)
class RetargetDone:
    """What was written, as the Retarget operator reports it, and the bake's own time."""

    output: Path
    take: str
    armature: str
    bone_map: str
    frames: int
    bones: int
    scale: float
    seconds: float  # the retarget alone (not Blender's start, the fit, loading nor saving)

    def line(self) -> str:
        return (f"{self.output}: {_shown(self.take)} onto {_shown(self.armature)} "
                f"({_shown(self.bone_map)}): {self.frames} frames, {self.bones} bones, legs "
                f"x{self.scale:.2f}")


def _shown(name: str) -> str:
    """A name from a file as it is, unless a control character in it would break the line."""
    return name if name.isprintable() else repr(name)


def run_plan(plan: RetargetPlan) -> RetargetDone:
    """Load the character, bring the take in, bake it onto the armature, save the scene."""
    import bpy

    from .recording import add_take
    from .retarget import retarget

    scene = load_character(plan.character)
    target = choose_armature(scene, plan.character, plan.armature)
    take = add_take(scene, plan.fitted, plan.take)
    start = time.perf_counter()
    done = retarget(scene, take, target, plan.bone_map or "AUTO", plan.follow_take)
    seconds = time.perf_counter() - start
    with _quiet_stdout():
        bpy.ops.wm.save_as_mainfile(filepath=str(plan.output), check_existing=False)
    return RetargetDone(plan.output, take.name, target.name, done.bone_map, len(done.frames),
                        len(done.bones), done.scale, seconds)


def load_character(path: Path):
    """The scene holding the character: its .blend opened, or its FBX or glTF imported into
    an empty scene; a file Blender cannot read refused in one line."""
    import bpy

    suffix = path.suffix.lower()
    try:
        with _quiet_stdout():
            if suffix == ".blend":
                bpy.ops.wm.open_mainfile(filepath=str(path), load_ui=False)
            else:
                import addon_utils

                module, operator = IMPORTERS[suffix]
                bpy.ops.wm.read_factory_settings(use_empty=True)
                if not addon_utils.check(module)[1]:
                    addon_utils.enable(module, default_set=False)
                getattr(bpy.ops.import_scene, operator)(filepath=str(path))
    except RuntimeError as error:
        raise ArmsAnimationError(f"{path}: Blender could not read the character: "
                                 f"{_first_line(error)}", option="character") from None
    return bpy.context.scene


def choose_armature(scene, path: Path, name: str | None):
    """The armature named ``name``, or the scene's only one (a take of ours is none)."""
    from .armature import is_model

    armatures = sorted((obj for obj in scene.objects
                        if obj.type == "ARMATURE" and not is_model(obj)), key=lambda o: o.name)
    names = ", ".join(repr(obj.name) for obj in armatures) or "none"
    if name is not None:
        found = next((obj for obj in armatures if obj.name == name), None)
        if found is None:
            raise ArmsAnimationError(f"{path}: no armature named {name!r} in the scene "
                                     f"{scene.name!r} (its armatures: {names})",
                                     option="armature")
        return found
    if not armatures:
        raise ArmsAnimationError(f"{path}: the scene {scene.name!r} holds no armature",
                                 option="character")
    if len(armatures) > 1:
        raise ArmsAnimationError(f"{path}: the scene {scene.name!r} holds {len(armatures)} "
                                 f"armatures ({names}): choose one", option="armature")
    return armatures[0]


def _first_line(error: Exception) -> str:
    """Blender's message in a line: a Python importer's is the last line of its traceback."""
    lines = [line.strip() for line in str(error).splitlines() if line.strip()] or ["failed"]
    return lines[-1] if "Traceback" in str(error) else lines[0]


@contextmanager
def _quiet_stdout() -> Iterator[None]:
    """Blender's own chatter while it reads and writes files ("Read blend: ...") kept off
    standard output, where the command says one line."""
    try:
        sys.stdout.flush()
        saved = os.dup(1)
        devnull = os.open(os.devnull, os.O_WRONLY)
    except (OSError, ValueError):  # no usable stdout: nothing to keep clean
        yield
        return
    os.dup2(devnull, 1)
    os.close(devnull)
    try:
        yield
    finally:
        try:
            sys.stdout.flush()
        except (OSError, ValueError):
            pass
        os.dup2(saved, 1)
        os.close(saved)
