"""A recording on an armature: import, markers, several models side by side."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

bpy = pytest.importorskip("bpy", reason="bpy is not installed")
ezc3d = pytest.importorskip("ezc3d")

from folders import SAMPLES  # noqa: E402
from ui_stub import drawn, menu_entries  # noqa: E402

from arms_animation.addon.armature import find_models, rest_heads  # noqa: E402
from arms_animation.addon.export import sample_positions  # noqa: E402
from arms_animation.addon.recording import (  # noqa: E402
    add_markers,
    add_recording_model,
    report_of,
)
from arms_animation.core.anthropometry import offsets  # noqa: E402
from arms_animation.core.model import neutral_positions, positions  # noqa: E402
from arms_animation.core.pipeline import build  # noqa: E402
from arms_animation.core.skeleton import NODES  # noqa: E402

PIG = SAMPLES / "PiG_Motion-FlatFoot-Full.c3d"


def walking(first_frame: int = 10):
    """A fitted recording's shape without a file: lifting on a subject's own offsets, walked
    along X at 100 Hz from frame ``first_frame``, the left elbow left out in frames 30-39."""
    base = build("lifting")
    frames = base.frames
    root = np.column_stack((np.linspace(0.5, 3.5, frames), np.full(frames, 0.2),
                            0.95 + 0.02 * np.sin(np.arange(frames) / 5)))
    articulations = base.articulations.copy()
    articulations[30:40, NODES.index("left_elbow")] = np.nan
    subject = offsets(1.62) * np.linspace(0.95, 1.05, 15)[:, None]
    fitted = positions(articulations, subject, root)
    return dataclasses.replace(base, name="walking", fps=100.0, stature=1.62,
                               articulations=articulations, positions=fitted, offsets=subject,
                               root=root, first_frame=first_frame)


def test_a_fitted_animation_stands_in_the_lab(scene):
    animation = walking()
    model = add_recording_model(scene, animation, {"rmse_mm": 4.2}, "walking", "walking.c3d")
    assert np.allclose(np.array(model.matrix_world), np.eye(4))
    assert scene.render.fps / scene.render.fps_base == pytest.approx(100.0)
    assert (scene.frame_start, scene.frame_end) == (10, 134)
    assert np.allclose(rest_heads(model), neutral_positions(animation.offsets), atol=1e-6)
    heads = sample_positions(scene, model)
    valid = np.isfinite(animation.positions)
    assert np.abs(heads - animation.positions)[valid].max() < 1e-4  # metres, the lab's
    scene.frame_set(12)  # as Blender shows it, too
    shown = np.array([model.matrix_world @ model.pose.bones[n].head for n in NODES])
    assert np.abs(shown - animation.positions[2]).max() < 1e-4
    assert report_of(model) == {"rmse_mm": 4.2}


def test_a_joint_left_out_holds_its_last_pose(scene):
    animation = walking()
    model = add_recording_model(scene, animation, {}, "walking", "walking.c3d")
    elbow = model.pose.bones["left_elbow"]
    scene.frame_set(10 + 29)
    before = tuple(elbow.rotation_quaternion)
    for frame in range(10 + 30, 10 + 40):
        scene.frame_set(frame)
        assert tuple(elbow.rotation_quaternion) == pytest.approx(before, abs=1e-6)


def test_markers_come_in_as_keyed_empties_hidden_where_invalid(scene):
    model = add_recording_model(scene, walking(), {}, "walking", "walking.c3d")
    rng = np.random.default_rng(1)
    points = rng.uniform(-1, 1, (125, 4, 3))
    points[5:9, 1] = np.nan
    points[:, 2] = 20.0  # an angle, in degrees: not a marker
    collection = add_markers(model, ("LASI", "RASI", "LHipAngles", "C7"),
                             ("marker", "marker", "angle", "marker"), points, first_frame=10)
    assert sorted(o.name for o in collection.objects) == ["C7", "LASI", "RASI"]
    rasi = collection.objects["RASI"]
    for index, frame in ((0, 10), (4, 14), (9, 19), (124, 134)):
        scene.frame_set(frame)
        assert not rasi.hide_viewport and not rasi.hide_render
        assert np.allclose(rasi.matrix_world.translation, points[index, 1], atol=1e-6)
    for frame in range(15, 19):
        scene.frame_set(frame)
        assert rasi.hide_viewport and rasi.hide_render


def test_a_created_model_and_a_recording_stand_side_by_side(scene):
    recording = add_recording_model(scene, walking(), {}, "walking", "walking.c3d")
    assert bpy.ops.arms_animation.create_model(stature=1.75) == {"FINISHED"}
    assert bpy.ops.arms_animation.animate(motion="BENDING") == {"FINISHED"}
    assert bpy.ops.arms_animation.create_model(stature=1.70) == {"FINISHED"}  # replaces its own
    models = find_models(scene)
    assert len(models) == 2 and recording in models
    synthetic = next(m for m in models if m != recording)
    collections = [m.users_collection[0] for m in models]
    assert len(set(c.name for c in collections)) == 2
    assert all(c != scene.collection for c in collections)
    assert bpy.ops.arms_animation.animate(motion="BENDING") == {"FINISHED"}
    assert bpy.ops.arms_animation.side_by_side(offset=(0.0, 1.5, 0.0)) == {"FINISHED"}
    assert scene.render.fps / scene.render.fps_base == pytest.approx(100.0)
    assert (scene.frame_start, scene.frame_end) == (1, 134)
    recorded = sample_positions(scene, recording)
    assert np.abs(recorded[9:] - walking().positions)[np.isfinite(walking().positions)].max() < 1e-4
    ours = sample_positions(scene, synthetic)[:125]
    expected = build("bending", stature=1.70).positions + walking().root[0] + (0.0, 1.5, 0.0)
    assert np.abs(ours - expected).max() < 1e-4


def test_side_by_side_needs_both_models(scene):
    bpy.ops.arms_animation.create_model(stature=1.75)
    with pytest.raises(RuntimeError, match="needs a created model and an imported recording"):
        bpy.ops.arms_animation.side_by_side()


def test_a_file_that_is_not_c3d_is_one_line_and_changes_nothing(scene, tmp_path):
    path = tmp_path / "notes.c3d"
    path.write_text("not a C3D file\n")
    with pytest.raises(RuntimeError) as error:
        bpy.ops.arms_animation.import_recording(filepath=str(path))
    assert str(path) in str(error.value) or "notes.c3d" in str(error.value)
    assert len(str(error.value).strip().splitlines()) == 1
    assert find_models(scene) == [] and len(bpy.data.objects) == 0


def test_an_imported_recording_matches_the_fit(scene, tmp_path):
    import json

    from arms_animation.cli import main
    from arms_animation.core.c3d import read_c3d

    fitted_file, report_file = tmp_path / "fitted.c3d", tmp_path / "report.json"
    assert main(["fit", str(PIG), "--output", str(fitted_file),
                 "--report", str(report_file)]) == 0
    recording = read_c3d(str(PIG))
    result = bpy.ops.arms_animation.import_recording(filepath=str(PIG), show_markers=True)
    assert result == {"FINISHED"}
    (model,) = find_models(scene)
    assert np.allclose(np.array(model.matrix_world), np.eye(4))
    assert scene.render.fps / scene.render.fps_base == pytest.approx(recording.rate)
    first = recording.first_frame
    assert (scene.frame_start, scene.frame_end) == (first, first + recording.frames - 1)
    heads = sample_positions(scene, model)
    fitted = read_c3d(str(fitted_file)).points[:, :15]  # metres, NaN where the fit left a
    # joint out; the recording's markers follow our 15 points
    valid = np.isfinite(fitted).all(axis=2)
    assert heads.shape == fitted.shape and valid.any(axis=1).all()
    assert np.abs(heads - fitted)[valid].max() < 1e-4  # 0.1 mm, every frame
    assert report_of(model) == json.loads(report_file.read_text())
    markers = [label for label, kind in zip(recording.labels, recording.types, strict=True)
               if kind == "marker"]
    children = [c for c in model.users_collection[0].children]
    assert len(children) == 1
    assert sorted(o.name for o in children[0].objects) == sorted(markers)
    lasi = children[0].objects[markers[0]]
    sample = recording.points[:, recording.labels.index(markers[0])]
    frame = int(np.flatnonzero(np.isfinite(sample).all(axis=1))[0])
    scene.frame_set(first + frame)
    assert np.allclose(lasi.matrix_world.translation, sample[frame], atol=1e-6)


def _y_up_file(tmp_path) -> tuple[Path, np.ndarray]:
    """Lifting written as a Y-up lab would hold it (its +Z as the lab's +Y), from frame 7."""
    from arms_animation.core.c3d import write_c3d

    positions = build("lifting").positions + (0.3, 0.2, 1.0)
    lab = positions[..., [0, 2, 1]] * (1.0, 1.0, -1.0)  # x, z, -y: up along +Y
    path = tmp_path / "y-up.c3d"
    write_c3d(str(path), lab, 50.0, first_frame=7, screen=("+X", "+Y"))
    return path, lab


def test_a_file_of_our_own_labels_comes_back_as_written(scene, tmp_path):
    path, lab = _y_up_file(tmp_path)
    assert bpy.ops.arms_animation.import_recording(filepath=str(path)) == {"FINISHED"}
    (model,) = find_models(scene)
    assert (scene.frame_start, scene.frame_end) == (7, 131)
    assert scene.render.fps / scene.render.fps_base == pytest.approx(50.0)
    assert np.abs(sample_positions(scene, model) - lab).max() < 1e-4
    out = tmp_path / "again.c3d"
    assert bpy.ops.arms_animation.export_c3d(filepath=str(out)) == {"FINISHED"}
    c3d = ezc3d.c3d(str(out))
    assert c3d["header"]["points"]["first_frame"] + 1 == 7
    assert c3d["parameters"]["POINT"]["Y_SCREEN"]["value"] == ["+Y"]
    points = np.transpose(c3d["data"]["points"][:3], (2, 1, 0)) / 1000
    assert np.abs(points - lab).max() < 1e-6


def test_a_y_up_lab_turns_z_up_on_request(scene, tmp_path):
    path, lab = _y_up_file(tmp_path)
    result = bpy.ops.arms_animation.import_recording(filepath=str(path), z_up=True,
                                                      show_markers=True)
    assert result == {"FINISHED"}
    (model,) = find_models(scene)
    upright = lab[..., [0, 2, 1]] * (1.0, -1.0, 1.0)  # +90 degrees about X: y -> z, z -> -y
    assert np.abs(sample_positions(scene, model) - upright).max() < 1e-4
    scene.frame_set(7 + 40)
    marker = bpy.data.objects["LWJC"]
    assert np.allclose(marker.matrix_world.translation, upright[40, NODES.index("left_wrist")],
                       atol=1e-6)



def test_the_panel_shows_the_error_of_each_joint(scene):
    from arms_animation.addon.panel import VIEW3D_PT_arms_animation

    report = {"markers": "plug-in-gait", "frames": 125, "fitted_frames": 120, "rmse_mm": 4.87,
              "joints": {"LKJC": {"rmse_mm": 3.21, "max_mm": 9.5},
                         "HEAD": {"rmse_mm": None, "max_mm": None}}}
    add_recording_model(scene, walking(), report, "walking", "/lab/walking.c3d")
    log = drawn(VIEW3D_PT_arms_animation)
    assert {"arms_animation.import_recording", "arms_animation.side_by_side",
            "arms_animation.retarget"} <= set(log)
    assert "Fit of walking.c3d" in log
    assert "RMSE: 4.9 mm (limb joints)" in log and "Frames fitted: 120 of 125" in log
    assert "LKJC: 3.2 mm RMSE, 9.5 max" in log and "HEAD: not fitted" in log


def test_the_marker_set_dropdown_offers_every_set_and_fits_by_it(scene):
    from arms_animation.core.marker_sets import MARKER_SETS

    operator = bpy.ops.arms_animation.import_recording.get_rna_type()
    items = [item.identifier for item in operator.properties["markers"].enum_items]
    assert items == ["AUTO", *(name.upper().replace("-", "_") for name in MARKER_SETS), "FILE"]
    labels = [item.name for item in operator.properties["markers"].enum_items]
    assert labels[1:-1] == [s.label for s in MARKER_SETS.values()]
    result = bpy.ops.arms_animation.import_recording(filepath=str(PIG), markers="PLUG_IN_GAIT")
    assert result == {"FINISHED"}
    (model,) = find_models(scene)
    assert report_of(model)["markers"] == "plug-in-gait"


def test_file_import_offers_the_recording_once(scene):
    import arms_animation

    def entries() -> int:
        return menu_entries(bpy.types.TOPBAR_MT_file_import, "arms_animation.import_recording")

    assert entries() == 1
    arms_animation.unregister()
    assert entries() == 0
    arms_animation.register()
    assert entries() == 1


def test_a_bad_setting_is_one_line_naming_the_setting(scene, tmp_path):
    path, _ = _y_up_file(tmp_path)
    with pytest.raises(RuntimeError) as error:
        bpy.ops.arms_animation.import_recording(filepath=str(path), lowpass=1000.0)
    message = str(error.value).strip()
    assert len(message.splitlines()) == 1
    assert message.endswith("(setting Low-pass (Hz))")
    assert find_models(scene) == []


def test_a_gap_in_a_recording_holds_the_bones_and_the_rest_matches(scene, tmp_path):
    from arms_animation.core.c3d import write_c3d

    positions = build("bending").positions + (0.0, 0.0, 1.0)
    wrist = NODES.index("left_wrist")
    positions[40:50, wrist] = np.nan
    path = tmp_path / "gap.c3d"
    write_c3d(str(path), positions, 25.0)
    assert bpy.ops.arms_animation.import_recording(filepath=str(path)) == {"FINISHED"}
    (model,) = find_models(scene)
    heads = sample_positions(scene, model)
    valid = np.isfinite(positions).all(axis=2)
    assert np.abs(heads - positions)[valid].max() < 1e-4
    assert np.isfinite(heads).all()
    held = heads[40:50, wrist] - heads[40:50, NODES.index("left_elbow")]
    before = heads[39, wrist] - heads[39, NODES.index("left_elbow")]
    assert np.abs(held - before).max() < 1e-4  # the forearm keeps its last fitted direction


def test_the_panel_says_how_many_joints_a_thin_fit_measured(scene):
    from arms_animation.addon.panel import VIEW3D_PT_arms_animation

    result = bpy.ops.arms_animation.import_recording(filepath=str(SAMPLES / "Gait.c3d"),
                                                     markers="PLUG_IN_GAIT")
    assert result == {"FINISHED"}
    log = drawn(VIEW3D_PT_arms_animation)
    assert "Joints measured: 3 of 15, all in 194 frames (the rest guessed)" in log


def test_the_import_measures_functional_hips_when_asked(scene):
    trial = SAMPLES / "FunctionalLHip.c3d"
    operator = bpy.ops.arms_animation.import_recording.get_rna_type()
    items = [item.identifier for item in operator.properties["hips"].enum_items]
    assert items == ["DEFAULT", "REGRESSION", "FUNCTIONAL"]
    result = bpy.ops.arms_animation.import_recording(filepath=str(trial), hips="FUNCTIONAL",
                                                     functional_trial=str(trial))
    assert result == {"FINISHED"}
    (model,) = find_models(scene)
    report = report_of(model)
    assert report["rules"]["LHJC"].startswith("functional, SCoRE (Ehrig 2006) over a "
                                              "functional trial")
    assert report["options"]["hips"] == "functional"
