"""The armature and its keys against the core (docs/model.md, the Blender mapping)."""

from __future__ import annotations

import numpy as np
import pytest

bpy = pytest.importorskip("bpy", reason="bpy is not installed")

from ui_stub import drawn, menu_entries  # noqa: E402

from arms_animation.addon import compat  # noqa: E402
from arms_animation.addon.armature import STATURE_KEY, find_model  # noqa: E402
from arms_animation.addon.export import sample_positions  # noqa: E402
from arms_animation.core.anthropometry import offsets  # noqa: E402
from arms_animation.core.model import neutral_positions  # noqa: E402
from arms_animation.core.pipeline import build  # noqa: E402
from arms_animation.core.skeleton import MAIN_CHILD, NODES, PARENTS  # noqa: E402


def test_bones_follow_the_tree_and_the_neutral_pose(model):
    heads = neutral_positions(offsets(1.75))
    assert model[STATURE_KEY] == pytest.approx(1.75)
    assert [b.name for b in model.data.bones] == list(NODES)
    for i, (name, parent) in enumerate(zip(NODES, PARENTS, strict=True)):
        bone = model.data.bones[name]
        assert (bone.parent.name if bone.parent else None) == parent
        assert np.allclose(bone.head_local, heads[i], atol=1e-6)
        if name in MAIN_CHILD:
            assert np.allclose(bone.tail_local, heads[NODES.index(MAIN_CHILD[name])], atol=1e-6)
    for leaf, direction in (("head", (0, 0, 1)), ("left_wrist", (0, 1, 0)),
                            ("right_ankle", (0, 0, -1))):
        bone = model.data.bones[leaf]
        assert np.allclose((bone.tail_local - bone.head_local).normalized(), direction, atol=1e-6)
    assert all(p.rotation_mode == "QUATERNION" for p in model.pose.bones)


@pytest.mark.parametrize("motion", ["BENDING", "LIFTING"])
def test_every_bone_head_lands_on_the_core_position(model, motion):
    scene = bpy.context.scene
    assert bpy.ops.arms_animation.animate(motion=motion) == {"FINISHED"}
    animation = build(motion.lower())
    assert (scene.render.fps, scene.render.fps_base) == (25, 1.0)
    assert (scene.frame_start, scene.frame_end) == (1, 125)
    assert all(p.rotation_mode == "QUATERNION" for p in model.pose.bones)
    heads = sample_positions(scene, model)
    assert heads.shape == (125, 15, 3)
    assert np.abs(heads - animation.positions).max() < 1e-4


def test_keys_are_linear_one_per_frame_and_continuous(model):
    bpy.ops.arms_animation.animate(motion="LIFTING")
    curves = compat.fcurves(model)
    assert len(curves) == 15 * 4
    for curve in curves:
        points = curve.keyframe_points
        assert len(points) == 125
        assert {p.interpolation for p in points} == {"LINEAR"}
        frames = np.empty(250, dtype=np.float32)
        points.foreach_get("co", frames)
        assert np.array_equal(frames[0::2], np.arange(1, 126))
    for name in NODES:
        q = np.array([[c.evaluate(f) for c in curves if f'"{name}"' in c.data_path]
                      for f in range(1, 126)])
        assert np.all(np.sum(q[1:] * q[:-1], axis=1) > 0)  # same hemisphere as the key before


def test_reanimating_reuses_the_one_action(model):
    for motion in ("BENDING", "LIFTING", "BENDING"):
        assert bpy.ops.arms_animation.animate(motion=motion) == {"FINISHED"}
    assert len(bpy.data.actions) == 1
    assert len(compat.fcurves(model)) == 60
    heads = sample_positions(bpy.context.scene, model)
    assert np.abs(heads - build("bending").positions).max() < 1e-4


def test_recreating_replaces_the_model(model):
    bpy.ops.arms_animation.animate(motion="BENDING")
    assert bpy.ops.arms_animation.create_model(stature=1.6) == {"FINISHED"}
    scene = bpy.context.scene
    assert [o for o in scene.objects if o.type == "ARMATURE"] == [find_model(scene)]
    assert find_model(scene)[STATURE_KEY] == pytest.approx(1.6)
    assert len(bpy.data.actions) == 0
    bpy.ops.arms_animation.animate(motion="LIFTING")
    heads = sample_positions(scene, find_model(scene))
    assert np.abs(heads - build("lifting", stature=1.6).positions).max() < 1e-4


def test_a_motion_file_sets_a_non_integer_rate(model, tmp_path):
    path = tmp_path / "slow.toml"
    path.write_text('name = "slow"\nfps = 29.97\nframes = 10\n'
                    '[joints.right_elbow]\nkeys = [{ frame = 1, axis = "X", angle = 0 },'
                    ' { frame = 10, axis = "X", angle = 90 }]\n')
    assert bpy.ops.arms_animation.animate(motion="FILE", filepath=str(path)) == {"FINISHED"}
    scene = bpy.context.scene
    assert scene.render.fps / scene.render.fps_base == pytest.approx(29.97, rel=1e-6)
    assert (scene.frame_start, scene.frame_end) == (1, 10)
    heads = sample_positions(scene, model)
    assert np.abs(heads - build(path).positions).max() < 1e-4


def test_register_twice_after_unregister(scene):
    import arms_animation

    def export_entries() -> int:
        return menu_entries(bpy.types.TOPBAR_MT_file_export, "arms_animation.export_c3d")

    assert export_entries() == 1
    arms_animation.unregister()
    assert not hasattr(bpy.types.Scene, "arms_animation")
    assert not hasattr(bpy.types, "VIEW3D_PT_arms_animation")
    assert "ARMS_ANIMATION_OT_animate" not in dir(bpy.types)
    assert export_entries() == 0
    arms_animation.register()
    assert export_entries() == 1
    assert scene.arms_animation.motion == "BENDING"
    assert bpy.ops.arms_animation.create_model(stature=1.7) == {"FINISHED"}


def test_a_users_own_action_is_left_alone(model):
    mine = bpy.data.actions.new("mine")
    mine.use_fake_user = True
    model.animation_data_create().action = mine
    assert bpy.ops.arms_animation.animate(motion="BENDING") == {"FINISHED"}
    assert model.animation_data.action != mine
    assert "mine" in bpy.data.actions
    bpy.ops.arms_animation.animate(motion="LIFTING")
    assert len(bpy.data.actions) == 2



@pytest.mark.parametrize("motion", ["BENDING", "FILE"])
def test_the_panel_draws_every_setting_and_button(model, motion):
    from arms_animation.addon.panel import VIEW3D_PT_arms_animation

    scene = bpy.context.scene
    scene.arms_animation.motion = motion
    log = drawn(VIEW3D_PT_arms_animation)
    expected = {"stature", "motion", "clamp", "view", "quick", "arms_animation.create_model",
                "arms_animation.animate", "arms_animation.export_c3d", "arms_animation.render"}
    assert expected <= set(log)
    assert ("filepath" in log) == (motion == "FILE")


def test_every_enum_of_the_add_on_names_its_items_in_upper_case(scene):
    """One convention (Blender's): ``view = 'THREE_QUARTER'`` as ``motion = 'BENDING'``."""
    from arms_animation.addon import operators, properties

    rnas = {"settings": properties.ArmsAnimationSettings.bl_rna}
    for cls in operators.CLASSES:  # an operator's own properties, as F3 and scripts see them
        group, name = cls.bl_idname.split(".")
        rnas[cls.bl_idname] = getattr(getattr(bpy.ops, group), name).get_rna_type()
    enums = {(where, prop.identifier): [item.identifier for item in prop.enum_items]
             for where, rna in rnas.items() for prop in rna.properties
             if prop.type == "ENUM" and not prop.identifier.startswith("bl_")}
    assert {("settings", "view"), ("settings", "motion"),
            ("arms_animation.import_recording", "markers")} <= set(enums)
    for where, identifiers in enums.items():
        assert identifiers and all(name == name.upper() for name in identifiers), where
    scene.arms_animation.view = "THREE_QUARTER"
    assert scene.arms_animation.view == "THREE_QUARTER"


LEAVES = ('name = "leaves"\nfps = 25\nframes = 10\n'
          '[joints.head]\nkeys = [{ frame = 1, axis = "Z", angle = 0 },'
          ' { frame = 10, axis = "Z", angle = 40 }]\n'
          '[joints.right_wrist]\nkeys = [{ frame = 1, axis = "X", angle = 0 },'
          ' { frame = 10, axis = "X", angle = 45 }]\n'
          '[joints.left_ankle]\nkeys = [{ frame = 1, axis = "X", angle = 0 },'
          ' { frame = 10, axis = "X", angle = 20 }]\n')


def figure_vertices(scene, figure) -> np.ndarray:
    """(V, 3) the figure's vertices as the renderer gets them (after the Armature modifier)."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated = figure.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        co = np.empty(len(mesh.vertices) * 3)
        mesh.vertices.foreach_get("co", co)
    finally:
        evaluated.to_mesh_clear()
    return co.reshape(-1, 3)


def test_head_wrist_and_ankle_rotations_move_the_nose_hand_and_foot(model, tmp_path):
    from arms_animation.addon.figure import find_figure

    path = tmp_path / "leaves.toml"
    path.write_text(LEAVES)
    assert bpy.ops.arms_animation.animate(motion="FILE", filepath=str(path)) == {"FINISHED"}
    scene = bpy.context.scene
    (figure,) = find_figure(model)
    scene.frame_set(1)
    still = figure_vertices(scene, figure)
    heads = build(path).positions[0]
    scene.frame_set(10)
    moved = np.linalg.norm(figure_vertices(scene, figure) - still, axis=1) > 0.01
    for joint in ("head", "right_wrist", "left_ankle"):
        near = np.linalg.norm(still - heads[NODES.index(joint)], axis=1) < 0.2
        assert moved[near].sum() > 20, joint  # the nose, the hand, the foot turn
    assert not moved[np.linalg.norm(still - heads[NODES.index("left_wrist")], axis=1) < 0.1].any()


def test_the_nose_is_in_front_and_the_sides_have_two_colours(model):
    from arms_animation.addon.figure import find_figure

    (figure,) = find_figure(model)
    mesh = figure.data
    colour = {i: tuple(round(c, 2) for c in m.diffuse_color[:3])
              for i, m in enumerate(mesh.materials)}
    centres = {}
    for polygon in mesh.polygons:
        centres.setdefault(colour[polygon.material_index], []).append(polygon.center[:])
    centres = {k: np.array(v) for k, v in centres.items()}
    assert len(centres) == 4  # midline, left, right, nose
    nose = min(centres, key=lambda k: len(centres[k]))
    head = build("bending").positions[0, NODES.index("head")]
    assert (centres[nose][:, 1] > head[1] + 0.05).all()  # the face looks along +Y
    sides = {k: np.sign(v[:, 0]).mean() for k, v in centres.items() if len(v) > 200}
    assert min(sides.values()) < -0.95 and max(sides.values()) > 0.95  # left -X, right +X
