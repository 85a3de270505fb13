"""An imported take onto the user's own character: keys on the character's own bones.

Each mapped bone of the character is turned so that its segment (from its
head to the head of the bone mapped to the next node, the thigh from hip to
knee) points the way the take's segment does, and rolls with it: the take's
rotation of a node, expressed in the character's rest frame, times the
fixed arc that lays the character's rest segment on ours. So rest poses may
differ (a T-pose, an A-pose, our arms-down neutral) and segment directions
still match in every frame. Bones the map leaves out ride with the nearest
mapped bone above them (they keep their rest pose relative to it). On a
generated Rigify rig the FK controls are keyed and the limbs switched to FK
(``IK_FK`` = 1), so its deforming bones follow them.

The character faces its own forward at the start and walks along it (or,
``follow_take``, the way the take walks in the world); the root travels the
take's distance scaled by the ratio of the legs (thigh plus shin), its
height is the take's above the lab's floor (z = 0) scaled the same way,
above the character's lowest bone. Everything is checked before anything is
written, so a refusal changes nothing.
"""

from __future__ import annotations

from dataclasses import dataclass

import bpy
import numpy as np

from ..core import quaternion as quat
from ..core.bone_maps import BUILT_IN, BoneMap, best_map, bone_map, closest_map, resolve
from ..core.errors import ArmsAnimationError
from ..core.model import evaluate
from ..core.skeleton import INDEX, MAIN_CHILD, PARENT_INDEX
from . import compat
from .armature import RECORDING_KEY, is_model, rest_heads
from .export import CHANNEL, motion_from_fcurves
from .keying import write_keys

RETARGET_KEY = "arms_animation_retarget"  # custom property on the baked action: its source
_Z = np.array([0.0, 0.0, 1.0])
# The joints whose parent segment a leaf bone (foot, hand, head) keeps its rest angle to.
_LEAF_PARENT = {"left_ankle": "left_knee", "right_ankle": "right_knee", "left_wrist": "left_elbow",
                "right_wrist": "right_elbow", "head": "neck"}


@dataclass(frozen=True)
class Retargeted:
    """What a retarget made: the action on the character, and the turn and scale it used."""

    action: bpy.types.Action
    bone_map: str
    bones: dict[str, str]  # node -> the character's bone
    turn: np.ndarray  # (3, 3) world directions of the take -> world directions of the character
    scale: float  # the character's legs over the take's
    frames: np.ndarray  # the keyed frame numbers


def retarget(scene: bpy.types.Scene, source: bpy.types.Object, target: bpy.types.Object,
             bone_map_name: str | BoneMap = "AUTO", follow_take: bool = False) -> Retargeted:
    """Bake ``source`` (an Arms Animation model) onto the armature ``target``; the bone map
    is AUTO, a built-in map's name, a map file's path or a ``BoneMap`` already read."""
    chosen, bones = _check(source, target, bone_map_name)
    frames = _frames(scene, source)
    bpy.context.view_layer.update()  # matrix_world after a move or a turn
    articulations, root = take_motion(source, frames)
    place, turns = evaluate(articulations, _offsets(source), root)
    plan = _Plan.of(source, target, bones, place, turns, follow_take)
    rotations, location = plan.keys()
    action = _write(target, source, bones, frames, rotations, location, plan.root_bone)
    return Retargeted(action, chosen.name, bones, plan.turn, plan.scale, frames)


def _check(source, target, name: str | BoneMap) -> tuple[BoneMap, dict[str, str]]:
    """The map and its bones on the target, or one line saying what is wrong."""
    if source is None or not is_model(source):
        raise ArmsAnimationError("the source must be an imported take (an Arms Animation "
                                 "model)", option="source")
    if target is None or target.type != "ARMATURE":
        what = "nothing" if target is None else f"{target.name!r} ({target.type.lower()})"
        raise ArmsAnimationError(f"the target must be an armature, not {what}", option="target")
    if target == source or is_model(target):
        raise ArmsAnimationError(f"the target {target.name!r} is an Arms Animation model: "
                                 "choose the character's armature", option="target")
    names = [bone.name for bone in target.data.bones]
    if isinstance(name, BoneMap):
        chosen = name
    elif name.strip().upper() == "AUTO":
        found = best_map(names)
        if found is not None:
            chosen = found[1]
        else:  # most of one map's bones: say which it lacks; else nothing to go by
            _, chosen, count = closest_map(names)
            if count * 2 < len(chosen.bones):
                raise ArmsAnimationError(
                    f"armature {target.name!r} has no recognisable bones (none of the "
                    f"{', '.join(BUILT_IN)} maps finds its bones): give a bone map file",
                    option="bone_map")
    else:
        chosen = bone_map(name)
    bones = resolve(chosen, names)
    missing = [bone for node, bone in chosen.bones if node not in bones]
    if not bones:
        raise ArmsAnimationError(f"armature {target.name!r} has none of the bones the bone map "
                                 f"{chosen.name!r} names (such as {chosen.bones[0][1]!r}): "
                                 "choose the map of its rig", option="bone_map")
    if missing:
        raise ArmsAnimationError(f"armature {target.name!r} lacks bones the bone map "
                                 f"{chosen.name!r} names: {', '.join(missing)}",
                                 option="bone_map")
    chain = _ancestors(target)
    for node, child in MAIN_CHILD.items():  # a segment's end must ride on its bone
        if node in bones and child in bones and bones[node] not in chain[bones[child]]:
            raise ArmsAnimationError(f"in armature {target.name!r} the bone {bones[child]!r} "
                                     f"({child}) is not below {bones[node]!r} ({node})",
                                     option="bone_map")
    return chosen, bones


def _ancestors(target) -> dict[str, set[str]]:
    out = {}
    for bone in target.data.bones:
        out[bone.name] = {parent.name for parent in bone.parent_recursive}
    return out


def _frames(scene, source) -> np.ndarray:
    """The take's own frames (its import's range), else the scene's."""
    from .recording import TIMING_KEY

    if TIMING_KEY in source:
        _, first, count = source[TIMING_KEY]
        first, count = int(first), int(count)
    else:
        first, count = scene.frame_start, scene.frame_end - scene.frame_start + 1
    if count < 2:
        said = "one frame" if count == 1 else "no frame"
        raise ArmsAnimationError(f"the take {source.name!r} has {said}: a retarget needs a "
                                 "motion of at least two frames", option="source")
    return np.arange(first, first + count, dtype=float)


def take_motion(obj: bpy.types.Object, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The model's articulations (F, 15, 4) and root (F, 3, armature space) from its own
    F-curves, as Blender plays them (keys edited in Blender count)."""
    curves = {}
    for curve in compat.fcurves(obj):
        match = CHANNEL.fullmatch(curve.data_path)
        if match is not None and match[1] in INDEX and not curve.mute:
            curves[(match[1], match[2], curve.array_index)] = curve
    return motion_from_fcurves(obj, curves, frames)


def _offsets(obj) -> np.ndarray:
    heads = rest_heads(obj)
    return heads - heads[np.maximum(PARENT_INDEX, 0)]


def _rotation_part(matrix: np.ndarray) -> np.ndarray:
    """The rotation of a 3x3 matrix with scale (columns normalised)."""
    return matrix / np.linalg.norm(matrix, axis=0, keepdims=True)


def _horizontal(v: np.ndarray) -> np.ndarray:
    v = np.array(v, dtype=float)
    v[..., 2] = 0.0
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


@dataclass
class _Plan:
    """The frames of the character (its rest in world coordinates) and the take's motion."""

    target: bpy.types.Object
    bones: dict[str, str]
    turns: np.ndarray  # (F, 15, 4) the take's global rotations, its armature space
    hips: np.ndarray  # (F, 3) the take's hip midpoint, world
    source_rest_dirs: dict[str, np.ndarray]  # node -> our rest segment, source space
    frame: np.ndarray  # (3, 3) the character's right, forward, up (world)
    heading: np.ndarray  # (4,) about world up: the character's start turned onto its forward
    turn: np.ndarray  # (3, 3)
    scale: float
    floor_source: float
    root_bone: str

    @classmethod
    def of(cls, source, target, bones, place, turns, follow_take) -> _Plan:
        world_s = np.array(source.matrix_world)
        rot_s = _rotation_part(world_s[:3, :3])
        heads = _target_heads(target)
        right = heads[bones["right_hip"]] - heads[bones["left_hip"]]
        right = _horizontal(right)
        frame = np.column_stack((right, np.cross(_Z, right), _Z))
        hips = 0.5 * (place[:, INDEX["left_hip"]] + place[:, INDEX["right_hip"]])
        hips = hips @ world_s[:3, :3].T + world_s[:3, 3]
        rest = {node: _unit(_offsets(source)[INDEX[child]]) for node, child in MAIN_CHILD.items()}
        forward_now = quat.rotate(quat.from_matrix(frame), quat.rotate(turns[:, INDEX["back"]],
                                                                        np.eye(3)[1]))
        if follow_take:  # the character's directions are the take's, in the world
            heading = quat.from_matrix(rot_s @ frame.T)
        else:  # its mean heading over the take onto the character's forward
            heading = quat.arc(_horizontal(np.mean(_horizontal(forward_now), axis=0)), frame[:, 1])
        turn = quat.to_matrix(heading) @ frame @ rot_s.T
        legs = _leg(heads, bones) / _leg_of(source)
        return cls(target, bones, turns, hips, rest, frame, heading, turn, float(legs),
                   float(world_s[2, 3]), bones["back"])

    def deltas(self) -> dict[str, np.ndarray]:
        """Per mapped node, (F, 4) the world turn of its bone from the character's rest."""
        heads = _target_heads(self.target)
        frame_q = quat.from_matrix(self.frame)
        lead = quat.multiply(self.heading, frame_q)  # Hd T
        out = {}
        arcs = {}
        for node, bone in self.bones.items():
            if node in MAIN_CHILD:
                child = self.bones.get(MAIN_CHILD[node])
                end = heads[child] if child else _target_tails(self.target)[bone]
                ours = self.frame @ self.source_rest_dirs[node]
                arcs[node] = quat.arc(_unit(end - heads[bone]), ours)
            elif _LEAF_PARENT.get(node) in arcs:
                arcs[node] = arcs[_LEAF_PARENT[node]]
            else:
                arcs[node] = quat.identity()
            g = self.turns[:, INDEX[node]]
            out[node] = quat.multiply(quat.multiply(quat.multiply(lead, g),
                                                    quat.conjugate(frame_q)), arcs[node])
        return out

    def keys(self) -> tuple[dict[str, np.ndarray], np.ndarray]:
        """Pose rotations (F, 4) per mapped bone and the root bone's pose location (F, 3)."""
        target = self.target
        world_t = np.array(target.matrix_world)
        q_t = quat.from_matrix(_rotation_part(world_t[:3, :3]))
        deltas = {node: quat.multiply(quat.multiply(quat.conjugate(q_t), d), q_t)
                  for node, d in self.deltas().items()}  # into armature space
        by_bone = {bone: node for node, bone in self.bones.items()}
        rotations = {}
        for node, bone in self.bones.items():
            data = target.data.bones[bone]
            rest = quat.from_matrix(np.array(data.matrix_local)[:3, :3])
            above = next((by_bone[p.name] for p in data.parent_recursive if p.name in by_bone),
                         None)
            relative = deltas[node] if above is None else quat.multiply(
                quat.conjugate(deltas[above]), deltas[node])
            pose = quat.multiply(quat.multiply(quat.conjugate(rest), relative), rest)
            rotations[bone] = quat.same_hemisphere(pose / np.linalg.norm(pose, axis=-1,
                                                                         keepdims=True))
        # the root: the character's hip midpoint follows the take's, scaled
        heads = _target_heads(target)
        hips_rest = 0.5 * (heads[self.bones["left_hip"]] + heads[self.bones["right_hip"]])
        travel = (self.hips - self.hips[0]) @ self.turn.T * self.scale
        path = hips_rest + travel
        path[:, 2] = _target_floor(target) + self.scale * (self.hips[:, 2] - self.floor_source)
        root = self.bones["back"]
        root_delta_w = quat.multiply(quat.multiply(q_t, deltas["back"]), quat.conjugate(q_t))
        head_w = path + quat.rotate(root_delta_w, heads[root] - hips_rest)
        inverse = np.linalg.inv(world_t)
        head_arm = head_w @ inverse[:3, :3].T + inverse[:3, 3]
        data = target.data.bones[root]
        location = (head_arm - np.array(data.head_local)) @ np.array(data.matrix_local)[:3, :3]
        return rotations, location


def _unit(v: np.ndarray) -> np.ndarray:
    return np.asarray(v, dtype=float) / np.linalg.norm(v)


def _target_heads(target) -> dict[str, np.ndarray]:
    world = np.array(target.matrix_world)
    return {b.name: world[:3, :3] @ np.array(b.head_local) + world[:3, 3]
            for b in target.data.bones}


def _target_tails(target) -> dict[str, np.ndarray]:
    world = np.array(target.matrix_world)
    return {b.name: world[:3, :3] @ np.array(b.tail_local) + world[:3, 3]
            for b in target.data.bones}


def _target_floor(target) -> float:
    """The character's lowest rest bone end, world z: where its soles are."""
    ends = [*_target_heads(target).values(), *_target_tails(target).values()]
    return float(min(end[2] for end in ends))


def _leg(heads, bones) -> float:
    """Mean thigh plus shin of the character (world metres)."""
    total = []
    for side in ("left", "right"):
        hip, knee = heads[bones[f"{side}_hip"]], heads[bones[f"{side}_knee"]]
        ankle = bones.get(f"{side}_ankle")
        total.append(np.linalg.norm(knee - hip) + (np.linalg.norm(heads[ankle] - knee)
                                                   if ankle else np.linalg.norm(knee - hip)))
    return float(np.mean(total))


def _leg_of(source) -> float:
    offsets = _offsets(source) * np.linalg.norm(np.array(source.matrix_world)[:3, 0])
    return float(np.mean([np.linalg.norm(offsets[INDEX[f"{s}_knee"]])
                          + np.linalg.norm(offsets[INDEX[f"{s}_ankle"]])
                          for s in ("left", "right")]))


def _write(target, source, bones, frames, rotations, location, root_bone) -> bpy.types.Action:
    """One key per frame on the mapped bones (and the root's location), in a new action, or
    in the one an earlier retarget made, cleared (the character's own actions are kept)."""
    data = target.animation_data
    action = data.action if data is not None else None
    if action is None or RETARGET_KEY not in action:
        action = bpy.data.actions.new(f"{source.name} on {target.name}")
    action.name = f"{source.name} on {target.name}"
    action[RETARGET_KEY] = source.get(RECORDING_KEY, source.name)
    bag = compat.channels(target, action)
    compat.clear(bag)
    if any("_fk" in bone for bone in bones.values()):  # a Rigify rig's FK controls: limbs to FK
        for pbone in target.pose.bones:
            if "IK_FK" in pbone.keys():
                pbone["IK_FK"] = 1.0
    for bone, values in rotations.items():
        target.pose.bones[bone].rotation_mode = "QUATERNION"
        path = f'pose.bones["{bpy.utils.escape_identifier(bone)}"].rotation_quaternion'
        for channel in range(4):
            write_keys(compat.new_fcurve(bag, path, channel, bone), frames, values[:, channel])
    path = f'pose.bones["{bpy.utils.escape_identifier(root_bone)}"].location'
    for channel in range(3):
        write_keys(compat.new_fcurve(bag, path, channel, root_bone), frames, location[:, channel])
    return action
