"""Bad input in Blender: a one-line report, CANCELLED, nothing else changed, no crash.

From Python, Blender turns an operator's ERROR report into a RuntimeError
carrying the report's text; in the UI the same text is the status-bar message.
"""

from __future__ import annotations

import pytest

bpy = pytest.importorskip("bpy", reason="bpy is not installed")

from arms_animation.addon import compat  # noqa: E402

BROKEN = 'name = "broken"\nfps = 25\nframes = [\n'
TOO_FAR = ('name = "too far"\nfps = 25\nframes = 10\n[joints.left_elbow]\n'
           'keys = [{ frame = 1, axis = "X", angle = 0 },'
           ' { frame = 10, axis = "X", angle = 180 }]\n')


def snapshot():
    """What a refused operator must leave as it was."""
    scene = bpy.context.scene
    keys = [tuple(p.co) for obj in bpy.data.objects for c in compat.fcurves(obj)
            for p in c.keyframe_points]
    return (sorted(o.name for o in bpy.data.objects), sorted(a.name for a in bpy.data.actions),
            scene.frame_start, scene.frame_end, scene.render.fps, keys)


def refused(match: str, operator, **options) -> str:
    before = snapshot()
    with pytest.raises(RuntimeError, match=match) as caught:
        operator(**options)
    message = str(caught.value).strip()
    assert "\n" not in message and "Traceback" not in message
    assert snapshot() == before
    return message


@pytest.mark.parametrize("operator, options", [
    ("animate", {"motion": "BENDING"}),
    ("export_c3d", {"filepath": "{tmp}/out.c3d"}),
])
def test_operators_without_a_model(scene, tmp_path, operator, options):
    options = {k: v.format(tmp=tmp_path) for k, v in options.items()}
    refused("create the model first", getattr(bpy.ops.arms_animation, operator), **options)
    assert list(tmp_path.iterdir()) == []
    assert len(bpy.data.objects) == 0 and len(bpy.data.actions) == 0


def test_render_without_a_camera(scene, tmp_path):
    scene.render.filepath = str(tmp_path) + "/"
    refused("no camera", bpy.ops.arms_animation.render)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("text, match", [(BROKEN, "not valid TOML"),
                                         (TOO_FAR, "anatomical range")])
def test_a_bad_motion_file_changes_nothing(model, tmp_path, text, match):
    path = tmp_path / "motion.toml"
    path.write_text(text)
    refused(match, bpy.ops.arms_animation.animate, motion="FILE", filepath=str(path))
    assert bpy.ops.arms_animation.animate(motion="BENDING") == {"FINISHED"}
    refused(match, bpy.ops.arms_animation.animate, motion="FILE", filepath=str(path))
    refused("no such motion file", bpy.ops.arms_animation.animate, motion="FILE",
            filepath=str(tmp_path / "missing.toml"))
    refused("choose a motion file", bpy.ops.arms_animation.animate, motion="FILE", filepath="")


def test_clamp_accepts_the_out_of_range_file_with_a_warning(model, tmp_path):
    path = tmp_path / "motion.toml"
    path.write_text(TOO_FAR)
    assert bpy.ops.arms_animation.animate(motion="FILE", filepath=str(path),
                                          clamp=True) == {"FINISHED"}
    assert bpy.context.scene.frame_end == 10


def test_an_unwritable_export_path(model, tmp_path):
    bpy.ops.arms_animation.animate(motion="BENDING")
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    refused("output directory .*a_file", bpy.ops.arms_animation.export_c3d,
            filepath=str(blocker / "out.c3d"))
    refused("output directory .*nowhere does not exist", bpy.ops.arms_animation.export_c3d,
            filepath=str(tmp_path / "nowhere" / "x.c3d"))
    existing = tmp_path / "keep.c3d"
    existing.mkdir()
    refused("keep.c3d: is a directory", bpy.ops.arms_animation.export_c3d,
            filepath=str(existing))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file", "keep.c3d"]
    assert blocker.read_text() == "not a directory"
    # Blender carries on: the same session still exports.
    assert bpy.ops.arms_animation.export_c3d(filepath=str(tmp_path / "ok.c3d")) == {"FINISHED"}


def test_bad_stature(scene):
    frame_end = scene.frame_end
    with pytest.raises(TypeError):  # out of the property's range is refused by Blender itself
        bpy.ops.arms_animation.create_model(stature="tall")
    from arms_animation.addon.build import create_model
    from arms_animation.core.errors import ArmsAnimationError

    with pytest.raises(ArmsAnimationError, match="plausible stature"):
        create_model(scene, 9.0)
    assert len(bpy.data.objects) == 0
    assert scene.frame_end == frame_end


def test_an_older_blender_is_refused_before_anything_registers(monkeypatch):
    import arms_animation
    from arms_animation.core.errors import ArmsAnimationError

    bpy.ops.wm.read_factory_settings(use_empty=True)
    monkeypatch.setattr(compat, "MIN_BLENDER", (99, 0, 0))  # as if this Blender were too old
    found = ".".join(map(str, bpy.app.version))
    with pytest.raises(ArmsAnimationError) as caught:
        arms_animation.register()
    assert str(caught.value) == (f"Arms Animation needs Blender 99.0.0 or newer; "
                                 f"this is Blender {found}")
    assert not hasattr(bpy.types.Scene, "arms_animation")
    assert "ARMS_ANIMATION_OT_create_model" not in dir(bpy.types)
