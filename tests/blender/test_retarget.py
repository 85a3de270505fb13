"""The Plug-in Gait walk retargeted onto characters rigged the way Rigify and Mixamo name
their bones: each mapped segment points the way the take's does in every frame."""

from __future__ import annotations

import math

import numpy as np
import pytest

bpy = pytest.importorskip("bpy", reason="bpy is not installed")

from folders import SAMPLES  # noqa: E402

from arms_animation.addon.export import sample_positions  # noqa: E402
from arms_animation.core.skeleton import INDEX, MAIN_CHILD  # noqa: E402

PIG = SAMPLES / "PiG_Motion-FlatFoot-Full.c3d"
SEGMENTS = ("left_hip", "left_knee", "right_hip", "right_knee",
            "left_shoulder", "left_elbow", "right_shoulder", "right_elbow")
TOLERANCE = 5.0  # degrees


def import_take(scene) -> bpy.types.Object:
    assert bpy.ops.arms_animation.import_recording(filepath=str(PIG)) == {"FINISHED"}
    return bpy.context.view_layer.objects.active


def metarig(location=(2.0, 0.0, 0.0)) -> bpy.types.Object:
    bpy.ops.object.armature_human_metarig_add()
    rig = bpy.context.view_layer.objects.active
    rig.location = location
    return rig


# Mixamo's names and T-pose (centimetres, Y up, facing +Z), as its FBX brings them in:
# the armature object turned +90 degrees about X and scaled 0.01.
def _mixamo_bones(prefix: str = "mixamorig:"):
    spine = [("Hips", None, (0, 100, 0), (0, 110, 0)), ("Spine", "Hips", (0, 110, 0), (0, 122, 0)),
             ("Spine1", "Spine", (0, 122, 0), (0, 135, 0)),
             ("Spine2", "Spine1", (0, 135, 0), (0, 150, 0)),
             ("Neck", "Spine2", (0, 150, 0), (0, 160, 0)),
             ("Head", "Neck", (0, 160, 0), (0, 178, 0))]
    bones = [(f"{prefix}{n}", p and f"{prefix}{p}", h, t) for n, p, h, t in spine]
    for side, x in (("Left", 1), ("Right", -1)):
        chain = [("Shoulder", "Spine2", (6, 145, -1), (17, 145, -1)),
                 ("Arm", "Shoulder", (17, 145, -1), (44, 145, -2)),
                 ("ForeArm", "Arm", (44, 145, -2), (70, 145, -1)),
                 ("Hand", "ForeArm", (70, 145, -1), (80, 145, 0)),
                 ("UpLeg", "Hips", (9, 95, 0), (9, 52, 1)),
                 ("Leg", "UpLeg", (9, 52, 1), (9, 8, -3)),
                 ("Foot", "Leg", (9, 8, -3), (9, 1, 10)),
                 ("ToeBase", "Foot", (9, 1, 10), (9, 1, 18))]
        for name, parent, head, tail in chain:
            parent = parent if parent in ("Spine2", "Hips") else f"{side}{parent}"
            bones.append((f"{prefix}{side}{name}", f"{prefix}{parent}",
                          (x * head[0], *head[1:]), (x * tail[0], *tail[1:])))
    return bones


def mixamo_rig(scene, prefix: str = "mixamorig:") -> bpy.types.Object:
    data = bpy.data.armatures.new("Armature")
    rig = bpy.data.objects.new("Armature", data)
    scene.collection.objects.link(rig)
    bpy.context.view_layer.objects.active = rig
    bpy.ops.object.mode_set(mode="EDIT")
    for name, parent, head, tail in _mixamo_bones(prefix):
        bone = data.edit_bones.new(name)
        bone.head, bone.tail = head, tail
        if parent:
            bone.parent = data.edit_bones[parent]
    bpy.ops.object.mode_set(mode="OBJECT")
    rig.rotation_euler = (math.pi / 2, 0.0, 0.0)
    rig.scale = (0.01, 0.01, 0.01)
    rig.location = (-2.0, 1.0, 0.0)
    return rig


def worst_angles(scene, take, rig, done) -> dict[str, float]:
    """The largest angle (degrees), over every frame, between each mapped segment of the
    character and the take's segment turned by the retarget's one fixed turn."""
    ours = sample_positions(scene, take, done.frames)
    worst = dict.fromkeys(SEGMENTS, 0.0)
    for k, frame in enumerate(done.frames):
        scene.frame_set(int(frame))
        world = np.array(rig.matrix_world)
        head = {n: world[:3, :3] @ np.array(rig.pose.bones[b].head) + world[:3, 3]
                for n, b in done.bones.items()}
        for node in SEGMENTS:
            theirs = head[MAIN_CHILD[node]] - head[node]
            mine = done.turn @ (ours[k, INDEX[MAIN_CHILD[node]]] - ours[k, INDEX[node]])
            cosine = theirs @ mine / np.linalg.norm(theirs) / np.linalg.norm(mine)
            worst[node] = max(worst[node], math.degrees(math.acos(min(1.0, cosine))))
    return worst


def test_the_walk_onto_the_rigify_metarig_points_every_segment_the_takes_way(rigify):
    take = import_take(rigify)
    rig = metarig()
    bpy.context.view_layer.objects.active = take
    assert bpy.ops.arms_animation.retarget(target=rig.name, bone_map="RIGIFY_METARIG") == {
        "FINISHED"}
    from arms_animation.addon.retarget import retarget

    actions = len(bpy.data.actions)
    done = retarget(rigify, take, rig, "RIGIFY_METARIG")  # the same bake, to read its turn
    assert len(bpy.data.actions) == actions  # a second retarget replaces the first one's keys
    assert np.allclose(done.turn[2], (0, 0, 1), atol=1e-9)  # only about the vertical
    worst = worst_angles(rigify, take, rig, done)
    assert max(worst.values()) < TOLERANCE, worst
    assert len(done.frames) == 315 and rig.animation_data.action is done.action


def test_the_walk_onto_a_generated_rigify_rig_moves_its_deforming_bones_the_takes_way(rigify):
    """Rigify's basic human metarig, generated: the FK controls keyed, the limbs set to FK,
    its ORG- bones (which the DEF- bones follow) point the take's way."""
    import dataclasses

    take = import_take(rigify)
    bpy.ops.object.armature_basic_human_metarig_add()
    meta = bpy.context.view_layer.objects.active
    meta.select_set(True)
    bpy.ops.pose.rigify_generate()
    rig = bpy.data.objects["rig"]
    from arms_animation.addon.retarget import retarget

    done = retarget(rigify, take, rig)  # AUTO: the generated rig's FK controls
    assert done.bone_map == "Rigify rig (FK controls)"
    assert rig.pose.bones["thigh_parent.L"]["IK_FK"] == 1.0
    org = {node: "ORG-" + bone.replace("_fk", "") for node, bone in done.bones.items()
           if node in SEGMENTS or node.endswith(("ankle", "wrist"))}
    worst = worst_angles(rigify, take, rig, dataclasses.replace(done, bones=org))
    assert max(worst.values()) < TOLERANCE, worst


def test_the_walk_onto_a_mixamo_rig_points_every_segment_the_takes_way(scene):
    take = import_take(scene)
    rig = mixamo_rig(scene)
    from arms_animation.addon.retarget import retarget

    done = retarget(scene, take, rig)  # AUTO: recognised by its names
    assert done.bone_map == "Mixamo"
    worst = worst_angles(scene, take, rig, done)
    assert max(worst.values()) < TOLERANCE, worst
    # the character walks along its own forward (-Y here), as far as its legs take it
    scene.frame_set(int(done.frames[0]))
    start = np.array(rig.matrix_world @ rig.pose.bones["mixamorig:Hips"].head)
    scene.frame_set(int(done.frames[-1]))
    end = np.array(rig.matrix_world @ rig.pose.bones["mixamorig:Hips"].head)
    ours = sample_positions(scene, take, done.frames[[0, -1]])[:, INDEX["back"]]
    walked = np.linalg.norm((ours[1] - ours[0])[:2])
    assert end[1] - start[1] < -0.9 * done.scale * walked
    assert abs(end[0] - start[0]) < 0.2 * abs(end[1] - start[1])


def test_a_saved_user_map_drives_a_rig_with_its_own_names(scene, tmp_path):
    from arms_animation.core.bone_maps import BUILT_IN, BoneMap, save

    take = import_take(scene)
    rig = mixamo_rig(scene, prefix="char_")
    own = BoneMap("char", tuple((node, bone.replace("mixamorig:", "char_"))
                                for node, bone in BUILT_IN["MIXAMO"].bones))
    save(own, tmp_path / "char.toml")
    bpy.context.view_layer.objects.active = take
    assert bpy.ops.arms_animation.retarget(target=rig.name,
                                           bone_map=str(tmp_path / "char.toml")) == {"FINISHED"}
    assert rig.animation_data.action is not None
    from arms_animation.addon.retarget import retarget

    worst = worst_angles(scene, take, rig, retarget(scene, take, rig, str(tmp_path / "char.toml")))
    assert max(worst.values()) < TOLERANCE, worst


def _state(scene):
    return (sorted(a.name for a in bpy.data.actions),
            sorted((o.name, o.animation_data.action.name if o.animation_data
                    and o.animation_data.action else None) for o in scene.objects),
            sorted((o.name, b.name, b.rotation_mode, tuple(b.rotation_quaternion))
                   for o in scene.objects if o.type == "ARMATURE" for b in o.pose.bones))


def _refused(scene, **settings) -> str:
    before = _state(scene)
    with pytest.raises(RuntimeError) as error:
        bpy.ops.arms_animation.retarget(**settings)
    assert _state(scene) == before  # nothing changed
    message = str(error.value).strip()
    assert "\n" not in message and "Traceback" not in message
    return message


def test_an_armature_with_no_recognisable_bones_is_refused_in_one_line(scene):
    take = import_take(scene)
    data = bpy.data.armatures.new("Plain")
    rig = bpy.data.objects.new("Plain", data)
    scene.collection.objects.link(rig)
    bpy.context.view_layer.objects.active = rig
    bpy.ops.object.mode_set(mode="EDIT")
    data.edit_bones.new("Bone").tail = (0, 0, 1)
    bpy.ops.object.mode_set(mode="OBJECT")
    message = _refused(scene, source=take.name, target=rig.name)
    assert "no recognisable bones" in message and "'Plain'" in message


def test_a_bone_map_naming_bones_the_rig_lacks_is_refused_naming_them(scene):
    take = import_take(scene)
    rig = mixamo_rig(scene)
    bpy.context.view_layer.objects.active = rig
    bpy.ops.object.mode_set(mode="EDIT")
    rig.data.edit_bones.remove(rig.data.edit_bones["mixamorig:LeftForeArm"])
    bpy.ops.object.mode_set(mode="OBJECT")
    for bone_map in ("MIXAMO", "AUTO"):  # AUTO: the map that finds most of its bones
        message = _refused(scene, source=take.name, target=rig.name, bone_map=bone_map)
        assert "mixamorig:LeftForeArm" in message and "lacks" in message


def test_a_take_of_one_frame_is_refused(scene):
    import dataclasses

    from arms_animation.addon.recording import add_recording_model
    from arms_animation.core.pipeline import build

    one = build("lifting")
    one = dataclasses.replace(one, articulations=one.articulations[:1],
                              positions=one.positions[:1], root=one.positions[:1, 0])
    take = add_recording_model(scene, one, {}, "still", "still.c3d")
    rig = mixamo_rig(scene)
    message = _refused(scene, source=take.name, target=rig.name)
    assert "has one frame" in message
