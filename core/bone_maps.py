"""Which bone of a character's rig stands for each of the tree's 15 nodes.

A node's bone is the one whose head sits at the node's joint and that turns
its segment (the hip's bone is the thigh, the knee's the shin, the ankle's the
foot). The built-in maps follow the names the tools give their bones: Blender's
Rigify (the human metarig, and the generated rig's FK controls), Mixamo
(``mixamorig:Hips``, ``mixamorig:LeftUpLeg`` ...) and MakeHuman's default
skeleton, which MPFB builds (``upperleg01.L`` ...). A user's own map is a small
TOML or JSON file::

    name = "My character"
    [bones]
    back = "pelvis"
    left_hip = "thigh_l"
    ...
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass
from pathlib import Path

from .errors import ArmsAnimationError
from .skeleton import NODES

# The nodes a map must name: the trunk and the four limbs down to the knees and elbows.
REQUIRED = ("back", "left_hip", "left_knee", "right_hip", "right_knee",
            "left_shoulder", "left_elbow", "right_shoulder", "right_elbow")


@dataclass(frozen=True)
class BoneMap:
    """``bones``: (node, bone name) pairs, in the tree's order; nodes left out stay unkeyed."""

    name: str
    bones: tuple[tuple[str, str], ...]

    def as_dict(self) -> dict[str, str]:
        return dict(self.bones)

    def bone(self, node: str) -> str | None:
        return self.as_dict().get(node)


def _sides(trunk: dict[str, str], limb: dict[str, str], left: str, right: str) -> dict[str, str]:
    """Both sides of a limb table whose names take ``{}`` for the side's mark."""
    out = dict(trunk)
    for side, mark in (("left", left), ("right", right)):
        out.update({f"{side}_{joint}": name.format(mark) for joint, name in limb.items()})
    return out


def _built_in(name: str, bones: dict[str, str]) -> BoneMap:
    return BoneMap(name, tuple((node, bones[node]) for node in NODES if node in bones))


BUILT_IN: dict[str, BoneMap] = {
    "RIGIFY_METARIG": _built_in("Rigify metarig", _sides(
        {"back": "spine", "neck": "spine.004", "head": "spine.006"},
        {"hip": "thigh.{}", "knee": "shin.{}", "ankle": "foot.{}", "shoulder": "upper_arm.{}",
         "elbow": "forearm.{}", "wrist": "hand.{}"}, "L", "R")),
    "RIGIFY": _built_in("Rigify rig (FK controls)", _sides(
        {"back": "torso", "neck": "neck", "head": "head"},
        {"hip": "thigh_fk.{}", "knee": "shin_fk.{}", "ankle": "foot_fk.{}",
         "shoulder": "upper_arm_fk.{}", "elbow": "forearm_fk.{}", "wrist": "hand_fk.{}"},
        "L", "R")),
    "MIXAMO": _built_in("Mixamo", _sides(
        {"back": "mixamorig:Hips", "neck": "mixamorig:Neck", "head": "mixamorig:Head"},
        {"hip": "mixamorig:{}UpLeg", "knee": "mixamorig:{}Leg", "ankle": "mixamorig:{}Foot",
         "shoulder": "mixamorig:{}Arm", "elbow": "mixamorig:{}ForeArm",
         "wrist": "mixamorig:{}Hand"}, "Left", "Right")),
    "MPFB": _built_in("MakeHuman / MPFB default skeleton", _sides(
        {"back": "root", "neck": "neck01", "head": "head"},
        {"hip": "upperleg01.{}", "knee": "lowerleg01.{}", "ankle": "foot.{}",
         "shoulder": "upperarm01.{}", "elbow": "lowerarm01.{}", "wrist": "wrist.{}"},
        "L", "R")),
}


def bone_map(name_or_path: str) -> BoneMap:
    """A built-in map by its name (``RIGIFY_METARIG``, ``RIGIFY``, ``MIXAMO``, ``MPFB``) or a
    user's map file (``.toml`` or ``.json``)."""
    key = str(name_or_path).strip()
    if key.upper() in BUILT_IN:
        return BUILT_IN[key.upper()]
    path = Path(key)
    if path.suffix.lower() not in (".toml", ".json"):
        raise ArmsAnimationError(f"unknown bone map {key!r}: expected one of "
                                 f"{', '.join(BUILT_IN)} or a .toml or .json file",
                                 option="bone_map")
    return load(path)


def load(path: str | Path) -> BoneMap:
    """A user's bone map file; refused in one line naming the file and what is wrong."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise ArmsAnimationError(f"{path}: cannot read the bone map: {error.strerror or error}",
                                 option="bone_map") from None
    try:
        data = json.loads(text) if path.suffix.lower() == ".json" else tomllib.loads(text)
    except (ValueError, tomllib.TOMLDecodeError) as error:
        raise ArmsAnimationError(f"{path}: not a valid bone map file: {error}",
                                 option="bone_map") from None
    return from_data(data, str(path))


def from_data(data: object, where: str) -> BoneMap:
    """A map from parsed TOML/JSON: ``name`` (optional) and a ``bones`` table node -> bone."""
    bones = data.get("bones") if isinstance(data, dict) else None
    if not isinstance(bones, dict) or not bones:
        raise ArmsAnimationError(f"{where}: a bone map needs a [bones] table of node = "
                                 "\"bone name\"", option="bone_map")
    unknown = [node for node in bones if node not in NODES]
    if unknown:
        raise ArmsAnimationError(f"{where}: {unknown[0]!r} is not one of the tree's nodes "
                                 f"({', '.join(NODES)})", option="bone_map")
    bad = [node for node, bone in bones.items() if not isinstance(bone, str) or not bone]
    if bad:
        raise ArmsAnimationError(f"{where}: the bone for {bad[0]} must be a bone's name",
                                 option="bone_map")
    missing = [node for node in REQUIRED if node not in bones]
    if missing:
        raise ArmsAnimationError(f"{where}: the bone map names no bone for "
                                 f"{', '.join(missing)}", option="bone_map")
    name = data.get("name", Path(where).stem)
    return BoneMap(str(name), tuple((node, bones[node]) for node in NODES if node in bones))


def save(bone_map_: BoneMap, path: str | Path) -> None:
    """Write a map as TOML (``.json``: JSON) that ``load`` reads back to the same map."""
    path = Path(path)
    if path.suffix.lower() == ".json":
        text = json.dumps({"name": bone_map_.name, "bones": bone_map_.as_dict()}, indent=2)
    else:  # JSON's string escapes are TOML basic strings too
        lines = [f"name = {json.dumps(bone_map_.name)}", "", "[bones]"]
        lines += [f"{node} = {json.dumps(bone)}" for node, bone in bone_map_.bones]
        text = "\n".join(lines)
    path.write_text(text + "\n", encoding="utf-8")


def resolve(bone_map_: BoneMap, bone_names) -> dict[str, str]:
    """Node -> the rig's bone for every node the map names, tolerating another namespace
    before a ``:`` (``mixamorig1:Hips`` for ``mixamorig:Hips``); bones not found left out."""
    names = list(bone_names)
    present = set(names)
    by_tail: dict[str, str] = {}
    for name in names:
        by_tail.setdefault(name.rsplit(":", 1)[-1], name)
    found = {}
    for node, bone in bone_map_.bones:
        if bone in present:
            found[node] = bone
        elif ":" in bone and bone.rsplit(":", 1)[-1] in by_tail:
            found[node] = by_tail[bone.rsplit(":", 1)[-1]]
    return found


def closest_map(bone_names) -> tuple[str, BoneMap, int]:
    """The built-in map that finds the most of its bones in the rig, and how many."""
    names = list(bone_names)
    found = [(len(resolve(m, names)), key, m) for key, m in BUILT_IN.items()]
    count, key, closest = max(found, key=lambda row: row[0])
    return key, closest, count


def best_map(bone_names) -> tuple[str, BoneMap] | None:
    """The built-in map (name, map) that finds every bone it names in the rig, most first;
    None when none does."""
    names = list(bone_names)
    whole = [(len(m.bones), key, m) for key, m in BUILT_IN.items()
             if len(resolve(m, names)) == len(m.bones)]
    if not whole:
        return None
    _, key, found = max(whole)
    return key, found
