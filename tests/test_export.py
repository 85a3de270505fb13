"""``export``: each format read back by the reader people use, and bad input refused."""

from __future__ import annotations

import dataclasses
import json
import shutil
import subprocess

import numpy as np
import pytest
from folders import snapshot
from hypothesis import example, given, settings
from hypothesis import strategies as st

from arms_animation.cli import main
from arms_animation.core.angles import clinical_angles
from arms_animation.core.c3d import read_c3d
from arms_animation.core.fit import fit
from arms_animation.core.pipeline import build
from arms_animation.core.skeleton import INDEX, LABELS, NODES
from arms_animation.core.writers.axes import lab_to_file, matrix_yzx
from arms_animation.core.writers.bvh import write_bvh
from arms_animation.core.writers.csv import write_csv
from arms_animation.core.writers.text import rows
from arms_animation.core.writers.trc import write_trc

JS = __import__("pathlib").Path(__file__).parent / "js"


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    """The Plug-in Gait trial, fitted once for the module."""
    from folders import SAMPLES

    return fit(read_c3d(SAMPLES / "PiG_Motion-FlatFoot-Full.c3d")).animation


def with_gap(animation, node="left_elbow", frames=slice(30, 40)):
    """The animation with one joint left out of some frames, as a fit leaves it."""
    valid = np.ones((animation.frames, len(NODES)), bool)
    valid[frames, INDEX[node]] = False
    art = animation.articulations.copy()
    art[frames, INDEX[node]] = np.nan
    positions = animation.positions.copy()
    positions[~valid] = np.nan
    return dataclasses.replace(animation, articulations=art, positions=positions, valid=valid)


# --- text ------------------------------------------------------------------------------


@settings(max_examples=200, deadline=None)
@example([1.05, 2.5, 0.125, -0.375, 1.005], 2)  # halves in decimal, not in binary
@example([1.05], 1)
@given(st.lists(st.floats(-9.9e6, 9.9e6) | st.floats(-2, 2) | st.just(float("nan")),
                min_size=1, max_size=12), st.integers(0, 6))
def test_fast_text_is_what_printf_writes(numbers, decimals):
    got = rows(np.array([numbers]), decimals, b",").decode()
    want = []
    for x in numbers:
        text = "" if np.isnan(x) else f"{x:.{decimals}f}"
        want.append(text[1:] if text.startswith("-") and float(text) == 0 else text)
    assert got == ",".join(want) + "\n"


def test_fast_text_of_a_long_block_with_columns_of_their_own_decimals():
    """A block larger than one pass of the formatter, gaps and every width included."""
    rng = np.random.default_rng(7)
    values = rng.uniform(-1.0, 1.0, (2000, 40)) * rng.choice([1.0, 1e3, 9e6], (1, 40))
    values[::13, 5] = np.nan
    values[::7, 9] = -1234.5
    values[::5, 11] = 9_999_999.0
    decimals = rng.integers(0, 7, 40)
    got = rows(values, decimals, b",").decode().splitlines()
    for line, row in zip(got, values, strict=True):
        want = ["" if np.isnan(x) else f"{x:.{d}f}" for x, d in zip(row, decimals, strict=True)]
        want = [t[1:] if t.startswith("-") and float(t) == 0 else t for t in want]
        assert line == ",".join(want)


# --- BVH -------------------------------------------------------------------------------


def _forward(offsets, channels, parents):
    """Joint positions from BVH channel values, by the order the file states (Y, Z, X)."""
    frames = channels.shape[0]
    place = np.zeros((frames, len(parents), 3))
    turn = np.zeros((frames, len(parents), 3, 3))
    for j, parent in enumerate(parents):
        local = matrix_yzx(channels[:, 3 + 3 * j : 6 + 3 * j])
        if parent < 0:
            place[:, j] = channels[:, :3] + offsets[j]
            turn[:, j] = local
        else:
            place[:, j] = place[:, parent] + turn[:, parent] @ offsets[j]
            turn[:, j] = turn[:, parent] @ local
    return place


@pytest.mark.parametrize("screen", [("+X", "+Z"), ("+X", "+Y"), ("-Y", "+Z")])
def test_the_bvh_package_reads_our_file_and_its_channels_rebuild_the_joints(walk, tmp_path,
                                                                          screen):
    bvh = pytest.importorskip("bvh", reason="the bvh package (test extra) is not installed")
    walk = dataclasses.replace(walk, screen=screen)  # whichever axis the lab calls up
    path = tmp_path / "walk.bvh"
    assert write_bvh(path, walk) == ()
    mocap = bvh.Bvh(path.read_text())
    assert mocap.get_joints_names() == list(NODES)
    assert mocap.nframes == walk.frames and mocap.frame_time == pytest.approx(0.01)
    assert mocap.joint_channels("back") == ["Xposition", "Yposition", "Zposition",
                                             "Yrotation", "Zrotation", "Xrotation"]
    assert all(mocap.joint_channels(n) == ["Yrotation", "Zrotation", "Xrotation"]
               for n in NODES[1:])
    offsets = np.array([mocap.joint_offset(n) for n in NODES])
    parents = [-1 if mocap.joint_parent_index(n) < 0 else mocap.joint_parent_index(n)
               for n in NODES]
    channels = np.array(mocap.frames, dtype=float)
    assert np.abs(np.diff(channels[:, 3:], axis=0)).max() < 180  # no 360-degree flips
    placed = _forward(offsets, channels, parents)
    lab = placed @ lab_to_file(walk.screen)  # the file's frame back to the lab's
    assert np.abs(lab - walk.positions).max() < 1e-4


def test_three_js_bvhloader_gives_our_joint_centres(walk, tmp_path):
    node, npm = shutil.which("node"), shutil.which("npm")
    if node is None or npm is None:
        pytest.skip("node and npm are not installed")
    if not (JS / "node_modules" / "three").is_dir():  # the test set-up: the locked three.js
        subprocess.run([npm, "ci", "--no-audit", "--no-fund"], cwd=JS, check=True,
                       capture_output=True, timeout=600)
    path = tmp_path / "walk.bvh"
    write_bvh(path, walk)
    result = subprocess.run([node, str(JS / "bvh_positions.mjs"), str(path)], check=True,
                            capture_output=True, text=True, timeout=300)
    data = json.loads(result.stdout)
    assert data["names"] == list(NODES)
    placed = np.array(data["frames"]) @ lab_to_file(walk.screen)
    assert placed.shape == walk.positions.shape
    assert np.abs(placed - walk.positions).max() < 1e-4


def test_a_gap_is_the_last_good_pose_with_one_warning(walk, tmp_path):
    gapped = with_gap(walk)
    path = tmp_path / "gap.bvh"
    warnings = write_bvh(path, gapped)
    assert len(warnings) == 1 and "LEJC 10 frames" in warnings[0]
    lines = path.read_text().split("Frame Time:")[1].splitlines()[1:]
    column = 3 + 3 * INDEX["left_elbow"]
    values = np.array([line.split()[column : column + 3] for line in lines], float)
    assert (values[30:40] == values[29]).all() and not (values[40] == values[29]).all()


# --- CSV -------------------------------------------------------------------------------


def test_pandas_reads_the_csv_with_no_arguments(walk, tmp_path):
    pd = pytest.importorskip("pandas", reason="pandas (test extra) is not installed")
    gapped = with_gap(walk)
    path = tmp_path / "walk.csv"
    write_csv(path, gapped)
    table = pd.read_csv(path)
    angles = clinical_angles(walk.articulations, up=walk.screen[1])
    assert list(table.columns) == ["frame", "time"] + [f"{label}_{a}" for label in LABELS
                                                       for a in "xyz"] \
        + [f"{name}_{a}" for name in angles for a in "xyz"]
    assert table["frame"].dtype == np.int64
    assert all(table[c].dtype == np.float64 for c in table.columns[1:])
    assert table["frame"].iloc[0] == walk.first_frame
    assert table["time"].iloc[0] == pytest.approx((walk.first_frame - 1) / walk.fps)
    knee = table[["LKJC_x", "LKJC_y", "LKJC_z"]].to_numpy() / 1000
    assert np.abs(knee - walk.positions[:, INDEX["left_knee"]]).max() < 1e-7
    assert np.abs(table[["LKneeAngles_x", "LKneeAngles_y", "LKneeAngles_z"]].to_numpy()
                  - angles["LKneeAngles"]).max() < 1e-4
    assert table["LEJC_x"].isna().sum() == 10 and table["LEJC_x"].iloc[29:41].isna().sum() == 10


def test_odd_labels_are_renamed_in_the_header_with_one_warning(walk, tmp_path):
    pd = pytest.importorskip("pandas", reason="pandas (test extra) is not installed")
    markers = {"L Knee": walk.positions[:, 2], "Épaule,1": walk.positions[:, 9],
               "LKJC": walk.positions[:, 3]}
    path = tmp_path / "odd.csv"
    warnings = write_csv(path, walk, markers)
    renamed = [w for w in warnings if "renamed" in w]
    assert len(renamed) == 1 and "'L Knee' as L_Knee" in renamed[0]
    columns = list(pd.read_csv(path).columns)
    assert {"L_Knee_x", "Epaule_1_x", "LKJC_2_x"} <= set(columns)
    trc = tmp_path / "odd.trc"
    write_trc(trc, walk, markers)
    labels = trc.read_text(encoding="utf-8").splitlines()[3].split("\t")
    assert "L_Knee" in labels and "Epaule_1" in labels and all(" " not in x for x in labels)


def test_the_trc_marks_a_gap_with_empty_fields(walk, tmp_path):
    path = tmp_path / "gap.trc"
    write_trc(path, with_gap(walk))
    lines = path.read_text().splitlines()
    assert lines[0].startswith("PathFileType\t4\t(X/Y/Z)\t") and lines[5] == ""
    row = lines[6 + 30].split("\t")
    elbow = 2 + 3 * INDEX["left_elbow"]
    assert row[elbow : elbow + 3] == ["", "", ""] and row[elbow - 1] != ""


# --- the command -----------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["bvh", "trc", "mot", "osim", "csv"])
def test_export_writes_each_format_from_a_motion(tmp_path, capsys, kind):
    out = tmp_path / f"lifting.{kind}"
    assert main(["export", "lifting", "--output", str(out)]) == 0
    assert out.stat().st_size > 0 and f"as {kind}" in capsys.readouterr().out


def test_export_of_our_fitted_c3d_gives_back_the_fit(trial, walk, tmp_path, capsys):
    fitted = tmp_path / "fitted.c3d"
    assert main(["fit", str(trial), "--output", str(fitted)]) == 0
    out = tmp_path / "again.bvh"
    assert main(["export", str(fitted), "--output", str(out), "--to", "bvh"]) == 0
    again = fit(read_c3d(fitted)).animation
    assert np.abs(again.positions - walk.positions).max() < 1e-5


@pytest.mark.parametrize(("args", "message"), [
    (["lifting", "--output", "{d}/a.fbx"], "unknown export format '.fbx'"),
    (["lifting", "--output", "{d}/a.bvh", "--to", "csv"], "contradicts the format csv"),
    (["lifting", "--output", "{d}/a.bvh", "--to", "fbx"], "invalid choice: 'fbx'"),
    (["lifting", "--output", "{d}/missing/a.bvh"], "does not exist"),
    (["lifting", "--output", "{d}/a.csv", "--frames", "0"], "frames: 0"),
    (["lifting", "--output", "{d}/a.csv", "--with-markers"], "only from a C3D file"),
])
def test_export_refuses_bad_input_in_one_line_and_writes_nothing(tmp_path, capsys, args,
                                                                  message):
    before = snapshot(tmp_path)
    try:
        code = main(["export", *[a.format(d=tmp_path) for a in args]])
    except SystemExit as stop:  # argparse's own refusals exit from the parser
        code = stop.code
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1
    assert snapshot(tmp_path) == before


def test_a_motion_with_no_frames_is_refused_by_every_writer(tmp_path):
    from arms_animation.core.errors import ArmsAnimationError

    empty = build("lifting")
    empty = dataclasses.replace(empty, articulations=empty.articulations[:0],
                                positions=empty.positions[:0])
    for writer in (write_bvh, write_csv, write_trc):
        with pytest.raises(ArmsAnimationError, match="no frames"):
            writer(tmp_path / "empty.out", empty)
    assert list(tmp_path.iterdir()) == []


def test_a_number_too_large_for_the_text_is_refused_in_words():
    from arms_animation.core.errors import ArmsAnimationError

    with pytest.raises(ArmsAnimationError, match="too large to write"):
        rows(np.array([[1e8]]), 0)


def test_a_bad_value_in_a_late_block_leaves_no_file_behind(tmp_path):
    """The blocks are printed on several threads at once: a value too large in the last
    of them is refused in words all the same, and nothing is left in the folder."""
    from arms_animation.core.errors import ArmsAnimationError
    from arms_animation.core.writers.text import BLOCK

    base = build("lifting")
    repeats = -(-3 * BLOCK // base.frames)
    positions = np.tile(base.positions, (repeats, 1, 1))
    positions[-1, 0] = 1e5  # metres: 1e8 mm, past what the text takes
    long = dataclasses.replace(base, articulations=np.tile(base.articulations, (repeats, 1, 1)),
                               positions=positions)
    for writer in (write_csv, write_trc):
        with pytest.raises(ArmsAnimationError, match="too large to write"):
            writer(tmp_path / "long.out", long)
    assert list(tmp_path.iterdir()) == []


def test_a_turning_walk_keeps_its_heading_continuous(tmp_path):
    from arms_animation.core import quaternion as quat
    from arms_animation.core.model import positions

    base = build("lifting")
    turn = np.radians(np.linspace(0.0, 720.0, base.frames))  # two turns about the vertical
    art = base.articulations.copy()
    art[:, 0] = quat.from_axis_angle([0.0, 0.0, 1.0], turn)
    spun = dataclasses.replace(base, articulations=art,
                               positions=positions(art, base.offsets))
    path = tmp_path / "spin.bvh"
    write_bvh(path, spun)
    lines = path.read_text().split("Frame Time:")[1].splitlines()[1:]
    heading = np.array([float(line.split()[3]) for line in lines])  # back's Yrotation
    assert np.abs(np.diff(heading)).max() < 10 and heading[-1] - heading[0] == pytest.approx(720)
