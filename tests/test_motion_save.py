"""Animations saved as motion files: reloaded by ``generate``, exact or within a tolerance."""

import ezc3d
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from arms_animation.cli import main
from arms_animation.core import motion, motion_save, pipeline, skeleton
from arms_animation.core import quaternion as quat
from arms_animation.core.anthropometry import offsets
from arms_animation.core.errors import ArmsAnimationError
from arms_animation.core.model import positions


def walk(frames=200, gap=None):
    """A fitted-looking animation: noisy articulations, a subject's offsets, a moving root."""
    rng = np.random.default_rng(7)
    base = pipeline.build("lifting", frames=frames).articulations
    phase = np.arange(frames)[:, None] / 40.0 + rng.uniform(0, 6, 15)
    wobble = quat.from_axis_angle(rng.normal(size=(15, 3)), np.radians(4 * np.sin(phase)))
    art = quat.normalize(quat.multiply(base, wobble))
    art[:, [skeleton.INDEX["head"], skeleton.INDEX["left_ankle"]]] = quat.identity()
    own = offsets(1.62) * rng.uniform(0.9, 1.1, (15, 1))
    t = np.arange(frames) / 100.0
    root = np.stack([1.2 * t, 0.02 * np.sin(6 * t), 0.95 + 0.02 * np.cos(12 * t)], axis=1)
    points = positions(art, own) + root[:, None]
    valid = None
    if gap is not None:
        art[gap] = np.nan
        root[gap] = np.nan
        points[gap] = np.nan
        valid = np.isfinite(points[..., 0])
    return pipeline.Animation("walk", 100.0, 1.62, art, points, own, (), root, valid)


def reload(path):
    return pipeline.build(motion.load(path))


def angle_between(p, q):
    return np.degrees(2 * np.arccos(np.minimum(np.abs(quat.dot(p, q)), 1.0)))


def test_keys_at_every_frame_reproduce_the_positions(tmp_path):
    fitted = walk()
    path = tmp_path / "walk.toml"
    assert motion_save.save(fitted, path) == []
    again = reload(path)
    assert again.frames == fitted.frames and again.fps == 100.0
    assert np.abs(again.positions - fitted.positions).max() < 1e-4
    assert np.allclose(again.offsets, fitted.offsets) and np.allclose(again.root, fitted.root)


def test_generate_writes_the_saved_fit_as_c3d(tmp_path, capsys):
    fitted = walk()
    motion_save.save(fitted, tmp_path / "walk.toml")
    assert main(["generate", str(tmp_path / "walk.toml"), "-o", str(tmp_path / "w.c3d")]) == 0
    data = ezc3d.c3d(str(tmp_path / "w.c3d"))["data"]["points"][:3]  # (3, points, frames) mm
    assert np.abs(data.transpose(2, 1, 0) / 1000 - fitted.positions).max() < 1e-4


@pytest.mark.parametrize("tolerance", [0.2, 1.0, 3.0])
def test_thinned_keys_stay_within_the_tolerance_at_every_frame(tmp_path, tolerance):
    fitted = walk()
    path = tmp_path / "thin.toml"
    motion_save.save(fitted, path, tolerance=tolerance)
    loaded = motion.load(path)
    again = pipeline.build(loaded)
    assert angle_between(again.articulations, fitted.articulations).max() <= tolerance + 1e-6
    root_error = np.linalg.norm(again.root - fitted.root, axis=1).max()
    assert root_error <= motion_save.ROOT_TOLERANCE + 1e-9
    keys = sum(len(track.frames) for track in loaded.tracks.values())
    assert keys < 0.8 * 13 * fitted.frames  # thinner than a key at every frame


def test_a_coarser_tolerance_keeps_fewer_keys(tmp_path):
    counts = []
    for tolerance in (0.5, 2.0):
        motion_save.save(walk(), tmp_path / "w.toml", tolerance=tolerance)
        counts.append(sum(len(t.frames) for t in motion.load(tmp_path / "w.toml").tracks.values()))
    assert counts[1] < counts[0]


def test_the_papers_motions_thin_to_their_own_keys(tmp_path):
    lifting = pipeline.build("lifting")
    motion_save.save(lifting, tmp_path / "l.toml", tolerance=0.01)
    loaded = motion.load(tmp_path / "l.toml")
    assert {len(t.frames) for t in loaded.tracks.values()} == {2}  # one SLERP per joint
    assert loaded.root is None and loaded.offsets is None  # plain synthetic motion
    assert np.abs(pipeline.build(loaded).positions - lifting.positions).max() < 1e-6


def test_frames_left_out_of_a_fit_are_bridged_and_the_rest_reproduced(tmp_path):
    fitted = walk(gap=slice(50, 60))
    motion_save.save(fitted, tmp_path / "gap.toml")
    again = reload(tmp_path / "gap.toml")
    kept = np.r_[0:50, 60:200]
    assert np.abs(again.positions[kept] - fitted.positions[kept]).max() < 1e-4
    assert np.all(np.isfinite(again.positions))


def test_measured_motion_beyond_the_ranges_reloads_with_a_warning(tmp_path):
    fitted = walk()
    knee = skeleton.INDEX["left_knee"]
    fitted.articulations[100:110, knee] = quat.from_axis_angle([1, 0, 0], np.radians(-8))
    motion_save.save(fitted, tmp_path / "knee.toml")
    again = reload(tmp_path / "knee.toml")
    assert any("left_knee" in w and "outside the anatomical range" in w for w in again.warnings)
    assert np.allclose(again.articulations[100:110, knee], fitted.articulations[100:110, knee])


@settings(max_examples=40, deadline=None)
@given(st.integers(3, 60), st.floats(0.05, 20.0), st.integers(0, 2**31))
def test_thinning_meets_any_tolerance(frames, tolerance, seed):
    rng = np.random.default_rng(seed)
    steps = quat.from_axis_angle(rng.normal(size=(frames, 3)),
                                 np.radians(rng.uniform(0, 5, frames)))
    q = quat.identity((frames,))
    for i in range(1, frames):
        q[i] = quat.multiply(q[i - 1], steps[i])
    times = np.arange(1, frames + 1, dtype=float)
    keep = motion_save.thin_rotations(times, q, tolerance)
    assert keep[0] == 0 and keep[-1] == frames - 1
    keys = motion.Motion("t", 25.0, frames, {"back": motion.Track(times[keep], q[keep])},
                         limits="report")
    again = motion.articulations(keys)[0][:, skeleton.INDEX["back"]]
    assert angle_between(again, q).max() <= tolerance + 1e-6


def test_stature_does_not_apply_to_a_motion_with_its_own_offsets(tmp_path):
    motion_save.save(walk(), tmp_path / "walk.toml")
    with pytest.raises(ArmsAnimationError) as error:
        pipeline.build(tmp_path / "walk.toml", stature=1.8)
    assert error.value.option == "stature"


@pytest.mark.parametrize(("table", "words"), [
    ('[offsets]\nleft_hip = [0, 0, 0]\n', "missing node 'left_knee'"),
    ('[offsets]\nelbow = [0, 0, 0]\n', "unknown node 'elbow'"),
    ('[root]\nkeys = [{ frame = 1, position = [0, 0] }]\n', "key 1: must be [x, y, z]"),
    ('[root]\nkeys = [{ frame = 12, position = [0, 0, 1] }]\n', "frame 12 must be"),
    ('[root]\nkeys = [{ frame = 3, position = [0, 0, 1] }, { frame = 2, position = [0, 0, 1] }]\n',
     "not after the previous key"),
    ('limits = "ignore"\n', "limits 'ignore' must be"),
])
def test_bad_offsets_or_root_are_one_line_errors_naming_the_file(table, words):
    with pytest.raises(ArmsAnimationError) as error:
        motion.parse("fps = 25\nframes = 11\n" + table, "mine.toml")
    assert str(error.value).startswith("mine.toml: ") and words in str(error.value)
    assert "\n" not in str(error.value)


def test_root_keys_are_linear_between_and_held_outside():
    m = motion.parse("fps = 25\nframes = 11\n[root]\nkeys = [{ frame = 3, position = [0, 0, 1] },"
                     " { frame = 7, position = [0.4, 0, 1] }]\n", "r.toml")
    root = pipeline.build(m).positions[:, skeleton.INDEX["back"]]
    assert np.allclose(root[:, 0], [0, 0, 0, 0.1, 0.2, 0.3, 0.4, 0.4, 0.4, 0.4, 0.4])


def test_retiming_a_saved_fit_moves_its_root_keys_too(tmp_path):
    motion_save.save(walk(), tmp_path / "walk.toml")
    slow = pipeline.build(tmp_path / "walk.toml", frames=399)
    assert np.allclose(slow.root[::2], walk().root)


def test_a_failed_save_leaves_an_existing_file_alone(tmp_path):
    target = tmp_path / "keep.toml"
    target.write_text("precious")
    single = pipeline.build("lifting")
    short = pipeline.Animation("one", 25.0, 1.75, single.articulations[:1],
                               single.positions[:1], single.offsets)
    with pytest.raises(ArmsAnimationError):
        motion_save.save(short, target)
    with pytest.raises(ArmsAnimationError, match="must end in .toml"):
        motion_save.save(single, tmp_path / "keep.txt")
    assert target.read_text() == "precious"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.toml"]


def test_a_fit_named_by_its_recording_path_is_named_by_the_file(tmp_path):
    fitted = walk()
    named = pipeline.Animation("/labs/gait/walk 3.c3d", fitted.fps, fitted.stature,
                               fitted.articulations, fitted.positions, fitted.offsets,
                               root=fitted.root)
    motion_save.save(named, tmp_path / "w.toml")
    assert motion.load(tmp_path / "w.toml").name == "walk 3"
    assert reload(tmp_path / "w.toml").name == "walk 3"


def test_a_fit_keeps_its_recordings_first_frame_and_screen_axes_through_generate(tmp_path):
    fitted = walk()
    lab = pipeline.Animation("walk", fitted.fps, fitted.stature, fitted.articulations,
                             fitted.positions, fitted.offsets, root=fitted.root,
                             first_frame=148, screen=("+Z", "+Y"))
    motion_save.save(lab, tmp_path / "walk.toml")
    assert main(["generate", str(tmp_path / "walk.toml"), "-o", str(tmp_path / "w.c3d")]) == 0
    c3d = ezc3d.c3d(str(tmp_path / "w.c3d"))
    assert c3d["header"]["points"]["first_frame"] == 147  # ezc3d counts from 0
    point = c3d["parameters"]["POINT"]
    assert point["X_SCREEN"]["value"] == ["+Z"] and point["Y_SCREEN"]["value"] == ["+Y"]


@pytest.mark.parametrize(("line", "words"), [
    ("first_frame = 0", "first_frame 0 must be"),
    ('screen = ["+X", "+X"]', "must be two axes"),
    ('screen = ["up", "+Z"]', "must be two axes"),
])
def test_bad_first_frame_or_screen_is_refused(line, words):
    with pytest.raises(ArmsAnimationError, match=words):
        motion.parse(f"fps = 25\nframes = 11\n{line}\n", "mine.toml")
