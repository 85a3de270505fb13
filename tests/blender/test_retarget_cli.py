"""``arms-animation retarget`` as users run it (a subprocess with the venv's Python): the
Plug-in Gait walk onto a Rigify metarig's .blend, a Mixamo-named FBX and a metarig in
glTF; the saved character's bones move as the Retarget operator moves them in Blender;
bad input is one line, exit 2, no file."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest

bpy = pytest.importorskip("bpy", reason="bpy is not installed")

from folders import SAMPLES, snapshot  # noqa: E402
from test_retarget import _refused, import_take, metarig, mixamo_rig  # noqa: E402

PIG = SAMPLES / "PiG_Motion-FlatFoot-Full.c3d"
CLOSE = 1e-4  # metres: the same bake, in another process (float32 keys either way)


def retarget(*args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "arms_animation", "retarget", *map(str, args)],
                          capture_output=True, text=True, timeout=300)


def save_scene(path) -> None:
    bpy.ops.wm.save_as_mainfile(filepath=str(path), copy=True)


def export_fbx(rig, path) -> None:
    bpy.ops.object.select_all(action="DESELECT")
    rig.select_set(True)
    bpy.ops.export_scene.fbx(filepath=str(path), use_selection=True, add_leaf_bones=False,
                             bake_anim=False)


def bone_ends(scene, rig) -> np.ndarray:
    """Every bone's head and tail in the world, (frames, bones, 2, 3), over the scene's range
    every 20 frames and its last."""
    frames = [*range(scene.frame_start, scene.frame_end, 20), scene.frame_end]
    names = sorted(bone.name for bone in rig.pose.bones)
    out = []
    for frame in frames:
        scene.frame_set(frame)
        world = np.array(rig.matrix_world)
        out.append([[world[:3, :3] @ np.array(end) + world[:3, 3]
                     for end in (rig.pose.bones[n].head, rig.pose.bones[n].tail)]
                    for n in names])
    return np.array(out)


def by_the_operator(scene, rig, bone_map: str, follow_take: bool = False) -> np.ndarray:
    take = import_take(scene)
    bpy.context.view_layer.objects.active = take
    assert bpy.ops.arms_animation.retarget(target=rig.name, bone_map=bone_map,
                                           follow_take=follow_take) == {"FINISHED"}
    return bone_ends(scene, rig)


def opened(path):
    """The saved file's scene, the armatures in it that are not takes, and the take."""
    from arms_animation.addon.armature import RECORDING_KEY, is_model

    bpy.ops.wm.open_mainfile(filepath=str(path))
    scene = bpy.context.scene
    rigs = [o for o in scene.objects if o.type == "ARMATURE" and not is_model(o)]
    takes = [o for o in scene.objects if is_model(o) and RECORDING_KEY in o]
    return scene, rigs, takes


def test_the_walk_onto_a_rigify_metarig_blend_moves_its_bones_as_the_operator_does(
        rigify, tmp_path):
    from arms_animation.addon.retarget import RETARGET_KEY

    rig = metarig(location=(0.0, 0.0, 0.0))
    character, out = tmp_path / "character.blend", tmp_path / "walk.blend"
    save_scene(character)
    proc = retarget(PIG, "--character", character, "--output", out,
                    "--bone-map", "RIGIFY_METARIG")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines() == [
        f"{out}: Arms Animation: PiG_Motion-FlatFoot-Full onto metarig (Rigify metarig): "
        f"315 frames, 15 bones, legs x{proc.stdout.split('legs x')[1].strip()}"]
    expected = by_the_operator(rigify, rig, "RIGIFY_METARIG")
    scene, rigs, takes = opened(out)
    assert [r.name for r in rigs] == ["metarig"] and len(takes) == 1
    assert rigs[0].animation_data.action[RETARGET_KEY] == str(PIG)
    got = bone_ends(scene, rigs[0])
    assert np.abs(got - expected).max() < CLOSE
    hand = [b.name for b in sorted(rigs[0].pose.bones, key=lambda b: b.name)].index("hand.L")
    assert np.ptp(got[:, hand, 0], axis=0).max() > 1.0  # it walks: the hand travels metres
    assert character.stat().st_size and sorted(p.name for p in tmp_path.iterdir()) == [
        "character.blend", "walk.blend"]  # the character's own file left as it was


def test_the_walk_onto_a_mixamo_fbx_is_recognised_and_moves_as_the_operator_does(
        scene, tmp_path):
    """Mixamo's characters come as FBX; --follow-take walks the take's way in the world."""
    character = tmp_path / "Mixamo character.fbx"
    export_fbx(mixamo_rig(scene), character)
    imported_alike(tmp_path, character, "Mixamo", "mixamorig:LeftHand", "--follow-take")


def test_the_walk_onto_a_metarig_in_gltf_is_recognised_and_moves_as_the_operator_does(
        rigify, tmp_path):
    character = tmp_path / "metarig.glb"
    metarig_gltf(character)
    imported_alike(tmp_path, character, "Rigify metarig", "hand.L")


def metarig_gltf(path) -> None:
    """Rigify's human metarig exported to glTF by a Blender of its own, from an empty
    scene: bpy 4.2's exporter crashes on a scene that earlier tests have worked in."""
    code = ("import sys, bpy, addon_utils; bpy.ops.wm.read_factory_settings(use_empty=True); "
            "addon_utils.enable('rigify', default_set=True); "
            "bpy.ops.object.armature_human_metarig_add(); "
            "bpy.ops.export_scene.gltf(filepath=sys.argv[1], export_format='GLB'); "
            "import os; os._exit(0)")  # bpy 4.2 crashes at exit once Rigify was enabled
    done = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0 and path.stat().st_size, done.stderr


def imported_alike(tmp_path, character, bone_map: str, hand: str, *flags: str) -> None:
    """The command onto ``character`` (AUTO), then the operator onto the same file imported
    here: the saved character's bones where the operator's are, and walking."""
    out = tmp_path / "walk.blend"
    proc = retarget(PIG, "--character", character, "-o", out, *flags)
    assert proc.returncode == 0, proc.stderr
    assert f"({bone_map}): 315 frames, 15 bones" in proc.stdout
    assert len(proc.stdout.splitlines()) == 1
    bpy.ops.wm.read_factory_settings(use_empty=True)  # the file into an empty scene, as there
    if character.suffix == ".fbx":
        bpy.ops.import_scene.fbx(filepath=str(character))
    else:
        bpy.ops.import_scene.gltf(filepath=str(character))
    imported = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
    name = imported.name
    expected = by_the_operator(bpy.context.scene, imported, "AUTO",
                               follow_take="--follow-take" in flags)
    scene, rigs, _ = opened(out)
    assert [r.name for r in rigs] == [name]
    got = bone_ends(scene, rigs[0])
    assert np.abs(got - expected).max() < CLOSE
    index = sorted(b.name for b in rigs[0].pose.bones).index(hand)
    assert np.ptp(got[:, index, 0], axis=0).max() > 1.0  # it walks: the hand travels metres


def one_frame_take(path) -> None:
    """The walk's frame 101 alone, written by our C3D writer as a fitted file of ours."""
    from arms_animation.core.fit import fit
    from arms_animation.core.writers.c3d import write_animation

    walk = fit(PIG).animation
    k = slice(100, 101)
    write_animation(path, dataclasses.replace(
        walk, articulations=walk.articulations[k], positions=walk.positions[k],
        root=walk.root[k], valid=walk.valid[k], first_frame=walk.first_frame + 100, events=(),
        source=None))  # a slice of the walk, not the recording: nothing of it to keep


def plain_rig(scene, name: str = "Plain"):
    data = bpy.data.armatures.new(name)
    rig = bpy.data.objects.new(name, data)
    scene.collection.objects.link(rig)
    bpy.context.view_layer.objects.active = rig
    bpy.ops.object.mode_set(mode="EDIT")
    data.edit_bones.new("Bone").tail = (0, 0, 1)
    bpy.ops.object.mode_set(mode="OBJECT")
    return rig


def _without_forearm(rig) -> None:
    bpy.context.view_layer.objects.active = rig
    bpy.ops.object.mode_set(mode="EDIT")
    rig.data.edit_bones.remove(rig.data.edit_bones["mixamorig:LeftForeArm"])
    bpy.ops.object.mode_set(mode="OBJECT")


@pytest.mark.parametrize("case, message", [
    ("missing character", "Nobody.blend: no such file (the character) (option --character)"),
    ("character of another kind", "the character must be a .blend, .fbx, .glb or .gltf file"),
    ("take of another kind", "the take must be a .c3d file"),
    ("output folder missing", "typo does not exist (option --output)"),
    ("output not a .blend", "must end in .blend (option --output)"),
    ("output is the character", "character.blend: is the character itself"),
    ("unknown bone map", "unknown bone map 'UNREAL'"),
    ("no recognisable bones", "armature 'Plain' has no recognisable bones"),
    ("bones the map names, lacking", "lacks bones the bone map 'Mixamo' names: "
                                     "mixamorig:LeftForeArm (option --bone-map)"),
    ("one frame", "has one frame: a retarget needs a motion of at least two frames"),
    ("two armatures", "holds 2 armatures ('Armature', 'Plain'): choose one (option --armature)"),
    ("armature not there", "no armature named 'Rig' in the scene 'Scene' (its armatures: "
                           "'Armature')"),
])
def test_bad_input_is_one_line_exit_2_and_no_file(scene, tmp_path, case, message):
    given = tmp_path / "given"
    given.mkdir()
    character, take, out = given / "character.blend", PIG, tmp_path / "out.blend"
    extra = []
    if case == "no recognisable bones":
        plain_rig(scene)
    else:
        rig = mixamo_rig(scene)
        if case == "bones the map names, lacking":
            _without_forearm(rig)
            extra = ["--bone-map", "MIXAMO"]
        elif case == "two armatures":
            plain_rig(scene)
    save_scene(character)
    if case == "missing character":
        character = given / "Nobody.blend"
    elif case == "character of another kind":
        character = given / "character.obj"
        character.write_text("v 0 0 0\n")
    elif case == "take of another kind":
        take = given / "walk.trc"
        take.write_text("PathFileType\t4\n")
    elif case == "output folder missing":
        out = tmp_path / "typo" / "out.blend"
    elif case == "output not a .blend":
        out = tmp_path / "out.fbx"
    elif case == "output is the character":
        out = character
    elif case == "unknown bone map":
        extra = ["--bone-map", "UNREAL"]
    elif case == "one frame":
        take = given / "still.c3d"
        one_frame_take(take)
    elif case == "armature not there":
        extra = ["--armature", "Rig"]
    before = snapshot(tmp_path)
    proc = retarget(take, "--character", character, "--output", out, *extra)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], lines
    assert "Traceback" not in proc.stderr and not proc.stdout.strip()
    assert snapshot(tmp_path) == before  # nothing written, the inputs as they were


def test_the_operator_refuses_an_imported_take_of_one_frame_and_changes_nothing(
        scene, tmp_path):
    still = tmp_path / "still.c3d"
    one_frame_take(still)
    assert bpy.ops.arms_animation.import_recording(filepath=str(still)) == {"FINISHED"}
    take = bpy.context.view_layer.objects.active
    rig = mixamo_rig(scene)
    message = _refused(scene, source=take.name, target=rig.name)
    assert message.endswith(f"the take {take.name!r} has one frame: a retarget needs a motion "
                            "of at least two frames (setting Take)"), message
    assert rig.animation_data is None
