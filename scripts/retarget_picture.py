"""Render the picture of docs/blender-extension.md: a Rigify character walking the PiG trial.

    python scripts/retarget_picture.py docs/images/retarget-rigify.png

with the ``bpy`` module and this package importable as ``arms_animation``.

Blender's human metarig (Rigify) gets a plain body, one rounded stick per
deforming bone, skinned rigidly; the Plug-in Gait walk of tests/data is
imported and retargeted onto it, walking beside the take; Workbench renders
four moments of the walk from the side into one strip.
"""

import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
FRAMES = (160, 215, 270, 325)
SIZE = (320, 360)  # each moment


def body(rig):
    """One mesh of rounded sticks along the metarig's trunk and limbs, a sphere for the head."""
    import bpy

    from arms_animation.addon.figure import material, sphere, stick

    bones = ["spine", "spine.001", "spine.002", "spine.003", "spine.004", "spine.005"]
    for side in ("L", "R"):
        bones += [f"{b}.{side}" for b in ("thigh", "shin", "foot", "toe", "upper_arm",
                                          "forearm", "hand", "shoulder")]
    verts, faces, groups = [], [], {}
    for name in [*bones, "spine.006"]:
        bone = rig.data.bones[name]
        head, tail = np.array(bone.head_local), np.array(bone.tail_local)
        radius = {"spine": 0.12, "spine.001": 0.12, "spine.002": 0.13, "spine.003": 0.14,
                  "thigh": 0.075, "shin": 0.055, "upper_arm": 0.045, "forearm": 0.04}.get(
            name.split(".")[0] if "." in name and name[-1] in "LR" else name, 0.035)
        pieces = [stick(head, tail, radius), sphere(tail, radius)]
        if name == "spine.006":
            pieces = [sphere((head + tail) / 2, 0.11)]
        for v, f in pieces:
            groups.setdefault(name, []).extend(range(sum(map(len, verts)),
                                                     sum(map(len, verts)) + len(v)))
            faces += [tuple(i + sum(map(len, verts)) for i in face) for face in f]
            verts.append(v)
    mesh = bpy.data.meshes.new("Character")
    mesh.from_pydata(np.vstack(verts).tolist(), [], faces)
    mesh.materials.append(material("Character", (0.55, 0.75, 0.55, 1.0)))
    obj = bpy.data.objects.new("Character", mesh)
    rig.users_collection[0].objects.link(obj)
    for name, indices in groups.items():
        obj.vertex_groups.new(name=name).add(indices, 1.0, "REPLACE")
    obj.parent = rig
    obj.modifiers.new("Armature", "ARMATURE").object = rig
    return obj


def main(out: Path) -> None:
    import bpy  # noqa: I001 (first: addon_utils comes with it)
    import addon_utils

    import arms_animation
    from arms_animation.addon.export import sample_positions
    from arms_animation.addon.render import configure, render_still
    from arms_animation.addon.retarget import retarget
    from arms_animation.addon.stage import frame_camera

    bpy.ops.wm.read_factory_settings(use_empty=True)
    arms_animation.register()
    addon_utils.enable("rigify", default_set=True)
    scene = bpy.context.scene
    pig = REPO / "tests" / "data" / "PiG_Motion-FlatFoot-Full.c3d"
    assert bpy.ops.arms_animation.import_recording(filepath=str(pig)) == {"FINISHED"}
    take = bpy.context.view_layer.objects.active
    start = sample_positions(scene, take, np.array([scene.frame_start]))[0]
    bpy.ops.object.armature_human_metarig_add()
    rig = bpy.context.view_layer.objects.active
    rig.location = (start[0, 0] - 0.3, start[0, 1] - 1.4, 0.0)  # beside the take, behind it
    bpy.context.view_layer.update()
    body(rig)
    retarget(scene, take, rig, "RIGIFY_METARIG", follow_take=True)
    configure(scene, "WORKBENCH", SIZE)
    camera = scene.camera
    strip = []
    for frame in FRAMES:
        scene.frame_set(frame)
        ours = sample_positions(scene, take, np.array([frame]))[0]
        heads = np.array([rig.matrix_world @ b.head for b in rig.pose.bones])
        points = np.vstack((ours, heads))
        low, high = points.min(axis=0) - 0.25, points.max(axis=0) + 0.25
        low[2] = 0.0
        frame_camera(scene, camera, low, high, "side", heading=float(take.get(
            "arms_animation_heading", 0.0)) + np.pi)  # from the character's side
        path = render_still(scene, frame, out.with_name(f"{out.stem}_{frame}.png"))
        image = bpy.data.images.load(str(path))
        pixels = np.empty(SIZE[0] * SIZE[1] * 4, dtype=np.float32)
        image.pixels.foreach_get(pixels)
        bpy.data.images.remove(image)
        path.unlink()
        strip.append(pixels.reshape(SIZE[1], SIZE[0], 4))
    whole = np.concatenate(strip, axis=1)
    image = bpy.data.images.new("strip", whole.shape[1], whole.shape[0])
    image.pixels.foreach_set(whole.ravel())
    image.filepath_raw = str(out)
    image.file_format = "PNG"
    image.save()
    print(out)


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "docs/images/retarget-rigify.png").resolve())
