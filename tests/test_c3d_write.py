"""C3D output as a user (and their other tools) sees it: ezc3d, the c3d package, BTK's rules."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import c3d
import ezc3d
import numpy as np
import pytest
from btk_check import BTKRefuses, btk_warnings
from folders import SAMPLES, snapshot

from arms_animation.core.c3d import read_c3d, write_c3d
from arms_animation.core.c3d.writer import MAX_DESCRIPTION
from arms_animation.core.errors import ArmsAnimationError
from arms_animation.core.skeleton import DESCRIPTIONS, LABELS


def _motion(frames: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    pos = rng.uniform(-2.0, 2.0, (frames, len(LABELS), 3))
    pos[::5, 3, :] = np.nan  # every 5th sample of one point invalid
    pos[frames // 2, 7, 1] = np.nan  # a single NaN coordinate invalidates the sample
    return pos


def _angles(frames: int) -> dict[str, np.ndarray]:
    t = np.linspace(0.0, 1.0, frames)[:, None]
    knee = np.hstack([60 * t, -5 * t, 2 + 0 * t])
    hip = np.hstack([-20 + 40 * t, 3 * t, -170 + 0 * t])
    hip[1::3] = np.nan
    return {"LKneeAngles": knee, "LHipAngles": hip}


def _ezc3d(path) -> dict:
    """What ezc3d reads: labels, parameters, first frame, rate, xyz (NaN = invalid)."""
    e = ezc3d.c3d(str(path))
    pts = e["data"]["points"]
    xyz = pts[:3].transpose(2, 1, 0).copy()
    invalid = e["data"]["meta_points"]["residuals"][0].T < 0
    assert np.isnan(xyz[invalid]).all()  # ezc3d shows invalid samples as NaN
    return {"labels": list(e["parameters"]["POINT"]["LABELS"]["value"]),
            "first_frame": e["header"]["points"]["first_frame"] + 1,  # ezc3d counts from 0
            "rate": e["header"]["points"]["frame_rate"],
            "xyz": xyz, "parameters": e["parameters"]}


def _c3d_package(path) -> dict:
    """The same as the ``c3d`` package reads it."""
    with open(path, "rb") as fh, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = c3d.Reader(fh)
        frames = np.array([p for _, p, _ in r.read_frames()])
        xyz = np.where(frames[:, :, 3:4] < 0, np.nan, frames[:, :, :3])
        strings = {name: r.get(f"POINT:{name}").string_array
                   for name in ("X_SCREEN", "Y_SCREEN", "ANGLES", "ANGLE_UNITS")
                   if r.get(f"POINT:{name}") is not None}
        return {"labels": [s.strip() for s in r.point_labels], "first_frame": r.first_frame,
                "rate": r.point_rate, "frame_count": r.frame_count, "xyz": xyz,
                "strings": {k: [s.strip() for s in v] for k, v in strings.items()}}


def _ours(path) -> dict:
    """The same as our own reader reads it (its metres shown in mm, like the others)."""
    r = read_c3d(path)
    assert r.warnings == ()
    xyz = r.points.copy()
    markers = np.array([t == "marker" for t in r.types])
    xyz[:, markers] *= 1000.0
    return {"labels": list(r.labels), "first_frame": r.first_frame, "rate": r.rate, "xyz": xyz,
            "types": r.types, "units": r.units, "screen": (r.x_screen, r.y_screen)}


def _expected(pos: np.ndarray, angles: dict | None = None) -> np.ndarray:
    """What every reader must see: millimetres, then degrees, NaN wherever a sample is invalid."""
    mm = np.where(np.isnan(pos).any(axis=2)[..., None], np.nan, pos * 1000.0)
    columns = [mm] + [np.where(np.isnan(a).any(axis=1)[:, None], np.nan, a)[:, None]
                      for a in (angles or {}).values()]
    return np.concatenate(columns, axis=1)


def _same(got: np.ndarray, want: np.ndarray) -> bool:
    return got.shape == want.shape and np.array_equal(np.isnan(got), np.isnan(want)) \
        and np.allclose(got[~np.isnan(want)], want[~np.isnan(want)], atol=1e-3)


def _check_readers(path, pos: np.ndarray, fps: float, labels=LABELS, angles=None,
                   first_frame: int = 1) -> None:
    want = _expected(pos, angles)
    names = list(labels) + list(angles or {})
    ours = _ours(path)
    for seen in (_ezc3d(path), _c3d_package(path), ours):
        assert seen["labels"] == names
        assert seen["first_frame"] == first_frame
        assert seen["rate"] == pytest.approx(fps)
        assert _same(seen["xyz"], want)
    kinds = len(labels) * [("marker", "mm")] + len(angles or {}) * [("angle", "deg")]
    assert list(zip(ours["types"], ours["units"], strict=True)) == kinds
    assert btk_warnings(path) == []


def test_random_motion_round_trips_through_both_readers(tmp_path):
    pos = _motion(40)
    out = tmp_path / "random.c3d"
    write_c3d(out, pos, 25)
    _check_readers(out, pos, 25)


def test_known_trajectory_round_trips(tmp_path):
    t = np.arange(125) / 25.0
    pos = np.zeros((125, len(LABELS), 3))
    pos[:, :, 0] = np.cos(t)[:, None]
    pos[:, :, 1] = np.sin(t)[:, None]
    pos[:, :, 2] = np.arange(len(LABELS))[None, :] * 0.1
    pos[60:70, 11] = np.nan
    out = tmp_path / "circle.C3D"  # upper-case extension is fine
    write_c3d(out, pos, 29.97)
    _check_readers(out, pos, 29.97)
    assert _ezc3d(out)["xyz"][0, 0, 0] == pytest.approx(1000.0, abs=0.01)


def test_parameters_follow_the_spec(tmp_path):
    out = tmp_path / "params.c3d"
    write_c3d(out, _motion(3), 50)
    p = _ezc3d(out)["parameters"]
    assert p["POINT"]["DESCRIPTIONS"]["value"] == list(DESCRIPTIONS)
    assert p["POINT"]["UNITS"]["value"] == ["mm"]
    assert p["POINT"]["X_SCREEN"]["value"] == ["+X"]
    assert p["POINT"]["Y_SCREEN"]["value"] == ["+Z"]
    assert p["POINT"]["SCALE"]["value"][0] < 0  # float data
    assert p["POINT"]["RATE"]["value"][0] == pytest.approx(50)
    assert list(p["ANALOG"]["BITS"]["value"]) == [16]
    assert p["ANALOG"]["USED"]["value"][0] == 0
    assert p["ANALOG"]["RATE"]["value"][0] == pytest.approx(50)  # not 0
    assert "ANGLES" not in p["POINT"]  # no angles given, none listed


def test_the_file_names_its_maker_and_version(tmp_path):
    """MANUFACTURER, as capture software fills it: Mokka and BTK show who wrote the file."""
    from arms_animation.core.version import version

    out = tmp_path / "made.c3d"
    write_c3d(out, _motion(3), 50)
    made = _ezc3d(out)["parameters"]["MANUFACTURER"]
    assert made["COMPANY"]["value"] == ["Arms Animation"]
    assert made["SOFTWARE"]["value"] == ["arms-animation"]
    manifest = (Path(__file__).resolve().parents[1] / "blender_manifest.toml").read_text()
    assert f'version = "{version()}"' in manifest
    with open(out, "rb") as handle, warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "no analog data": none was written
        assert c3d.Reader(handle).get("MANUFACTURER:VERSION_LABEL").string_value.strip() \
            == version()
    assert read_c3d(out).parameter("MANUFACTURER", "SOFTWARE") == ["arms-animation"]
    assert btk_warnings(out) == []


def test_angles_follow_the_positions_as_plug_in_gait_has_them(tmp_path):
    pos, angles = _motion(30), _angles(30)
    out = tmp_path / "angles.c3d"
    write_c3d(out, pos, 100, angles=angles)
    _check_readers(out, pos, 100, angles=angles)
    point = _ezc3d(out)["parameters"]["POINT"]
    assert point["ANGLES"]["value"] == ["LKneeAngles", "LHipAngles"]
    assert point["ANGLE_UNITS"]["value"] == ["deg"]
    assert point["USED"]["value"][0] == len(LABELS) + 2
    strings = _c3d_package(out)["strings"]
    assert strings["ANGLES"] == ["LKneeAngles", "LHipAngles"]
    assert strings["ANGLE_UNITS"] == ["deg"]


def test_events_are_written_as_a_recording_has_them(tmp_path):
    pos = _motion(40)
    events = [("Left", "Foot Strike", 1.48), ("Right", "Foot Off", 2.0), ("General", "Mark", 0.0)]
    out = tmp_path / "events.c3d"
    write_c3d(out, pos, 100, first_frame=148, events=events)
    _check_readers(out, pos, 100, first_frame=148)
    ours = read_c3d(out).events()
    assert [e[:2] for e in ours] == [e[:2] for e in events]
    assert np.allclose([e[2] for e in ours], [e[2] for e in events], atol=1e-6)
    event = _ezc3d(out)["parameters"]["EVENT"]
    assert event["LABELS"]["value"] == ["Foot Strike", "Foot Off", "Mark"]
    assert np.allclose(np.asarray(event["TIMES"]["value"])[1], [1.48, 2.0, 0.0], atol=1e-6)
    assert btk_warnings(out) == []


def test_first_frame_and_screen_axes_are_written(tmp_path):
    pos = _motion(20)
    out = tmp_path / "lab.c3d"
    write_c3d(out, pos, 120, first_frame=148, screen=("-Z", "+Y"))
    _check_readers(out, pos, 120, first_frame=148)
    point = _ezc3d(out)["parameters"]["POINT"]
    assert (point["X_SCREEN"]["value"], point["Y_SCREEN"]["value"]) == (["-Z"], ["+Y"])
    strings = _c3d_package(out)["strings"]
    assert (strings["X_SCREEN"], strings["Y_SCREEN"]) == (["-Z"], ["+Y"])
    assert _ours(out)["screen"] == ("-Z", "+Y")


def _long(frames: int, points: int = 2) -> np.ndarray:
    pos = np.zeros((frames, points, 3))
    pos[:, 0, 0] = np.arange(frames) / 1000.0  # the frame index, in mm
    pos[-1, 1] = np.nan
    return pos


@pytest.mark.parametrize("frames", [65535, 65536, 70_000])
def test_long_files_read_back_whole_without_a_btk_warning(tmp_path, frames):
    pos = _long(frames)
    out = tmp_path / f"long{frames}.c3d"
    write_c3d(out, pos, 100, labels=["A", "B"], descriptions=["", ""])
    _check_readers(out, pos, 100, labels=["A", "B"])
    assert _c3d_package(out)["frame_count"] == frames


@pytest.mark.parametrize("first, frames", [(100, 70_000), (60_000, 10_000), (65_535, 3)])
def test_a_range_past_the_header_field_reads_back_whole(tmp_path, first, frames):
    """The header's 16-bit last frame cannot hold the range: TRIAL:ACTUAL_*_FIELD do."""
    pos = _long(frames)
    out = tmp_path / "late.c3d"
    write_c3d(out, pos, 100, labels=["A", "B"], descriptions=["", ""], first_frame=first)
    _check_readers(out, pos, 100, labels=["A", "B"], first_frame=first)


def test_very_long_motion_reads_back_whole(tmp_path):
    frames = 300_000
    out = tmp_path / "verylong.c3d"
    write_c3d(out, _long(frames), 1000, labels=["A", "B"], descriptions=["", ""])
    xyz = _ezc3d(out)["xyz"]
    assert xyz.shape[0] == frames and xyz[-1, 0, 0] == pytest.approx(frames - 1)
    assert btk_warnings(out) == []


def _last_record_pointer_zeroed(src: Path, dst: Path) -> None:
    """The layout of earlier versions: the last parameter record's next-record pointer is 0."""
    raw = bytearray(src.read_bytes())
    base = 512 * (raw[0] - 1)
    pos, last = base + 4, None
    while raw[pos] != 0:  # walk the records of our own (well-formed) file
        name_end = pos + 2 + abs(int.from_bytes(raw[pos:pos + 1], "little", signed=True))
        last, pos = name_end, name_end + int.from_bytes(raw[name_end:name_end + 2], "little")
    raw[last:last + 2] = b"\0\0"
    dst.write_bytes(bytes(raw))


def test_the_btk_check_sees_the_warning_earlier_versions_caused(tmp_path):
    """BTK warned where the uncounted last record's body crossed into the section's last
    block: only some layouts do, as the records' lengths fall, so layouts are tried (the
    section's length moved a byte or a point at a time) until one does; the check must
    see it there, and our own file never has it."""
    out, old = tmp_path / "new.c3d", tmp_path / "old.c3d"
    for points in range(2, 40):
        for length in range(MAX_DESCRIPTION + 1):
            said = [""] * points
            said[0] = "x" * length
            write_c3d(out, _long(10, points=points), 100, descriptions=said,
                      labels=[f"P{k}" for k in range(points)])
            assert btk_warnings(out) == []
            _last_record_pointer_zeroed(out, old)
            if any("number of blocks" in w for w in btk_warnings(old)):
                return
    pytest.fail("no layout made the earlier versions' warning")


# What BTK says of the shared samples (their README): the check must agree.
BTK_WARNINGS = {"Gait.c3d": 0, "PiG_Motion-FlatFoot-Full.c3d": 0, "Eb015pi.c3d": 0,
                "Eb015pr.c3d": 0, "dynamic.C3D": 0, "quirks/TYPE-2.C3D": 1,
                "quirks/parameterOverflow.c3d": 2, "quirks/ADemo1_rewrite_c3d_pc_float.c3d": 1,
                "quirks/Eb015sr.c3d": 0, "quirks/golfswing.c3d": 2, "quirks/FP1.C3D": 2}


@pytest.mark.parametrize("name", list(BTK_WARNINGS))
def test_the_btk_check_agrees_with_btk_on_the_samples(name):
    assert len(btk_warnings(SAMPLES / name)) == BTK_WARNINGS[name]


@pytest.mark.parametrize("name", ["bad/Empty.c3d", "bad/bad_parameter_section.c3d"])
def test_the_btk_check_refuses_what_btk_refuses(name):
    with pytest.raises(BTKRefuses):
        btk_warnings(SAMPLES / name)


BAD_CALLS = {
    "fps zero": dict(fps=0),
    "fps negative": dict(fps=-25),
    "fps nan": dict(fps=float("nan")),
    "fps inf": dict(fps=float("inf")),
    "fps text": dict(fps="fast"),
    "infinite position": dict(positions="inf"),
    "position beyond 32-bit mm": dict(positions="huge"),
    "2-D positions": dict(positions=np.zeros((10, 3))),
    "2 coordinates": dict(positions=np.zeros((10, 15, 2))),
    "no frames": dict(positions=np.zeros((0, 15, 3))),
    "label count": dict(labels=LABELS[:-1]),
    "duplicate label": dict(labels=LABELS[:-1] + ("BACK",)),
    "17-char label": dict(labels=LABELS[:-1] + ("X" * 17,)),
    "300-char label": dict(labels=LABELS[:-1] + ("X" * 300,)),
    "empty label": dict(labels=LABELS[:-1] + ("",)),
    "non-ASCII label": dict(labels=LABELS[:-1] + ("Kolano\u0119",)),
    "33-char description": dict(descriptions=DESCRIPTIONS[:-1] + ("d" * 33,)),
    "non-ASCII description": dict(descriptions=DESCRIPTIONS[:-1] + ("r\u00e9sum\u00e9",)),
    "description count": dict(descriptions=DESCRIPTIONS[:3]),
    "first frame 0": dict(first_frame=0),
    "first frame negative": dict(first_frame=-4),
    "first frame fraction": dict(first_frame=1.5),
    "first frame True": dict(first_frame=True),
    "first frame past the header": dict(first_frame=65536),
    "screen axis unknown": dict(screen=("+X", "up")),
    "screen axes the same": dict(screen=("+Z", "-Z")),
    "screen one axis": dict(screen=("+X",)),
    "event not a triple": dict(events=[("Left", "Foot Strike")]),
    "event time negative": dict(events=[("Left", "Foot Strike", -1.0)]),
    "event time nan": dict(events=[("Left", "Foot Strike", float("nan"))]),
    "event label too long": dict(events=[("Left", "x" * 33, 1.0)]),
    "event context not text": dict(events=[(3, "Foot Strike", 1.0)]),
    "angles not a mapping": dict(angles=[np.zeros((5, 3))]),
    "angle shape": dict(angles={"LKneeAngles": np.zeros((4, 3))}),
    "angle infinite": dict(angles={"LKneeAngles": np.full((5, 3), np.inf)}),
    "angle label too long": dict(angles={"LKneeAngles" + "X" * 22: np.zeros((5, 3))}),
    "angle label clashes": dict(angles={"lkjc": np.zeros((5, 3))}),
    "angle labels clash": dict(angles={"LKneeAngles": np.zeros((5, 3)),
                                       "LKNEEANGLES": np.zeros((5, 3))}),
    "no .c3d suffix": dict(name="motion.txt"),
    "missing directory": dict(name="nowhere/motion.c3d"),
    "target is a directory": dict(name="adir.c3d"),
}


@pytest.mark.parametrize("case", list(BAD_CALLS))
def test_refusals_leave_the_directory_as_it_was(tmp_path, case):
    call = dict(BAD_CALLS[case])
    existing = tmp_path / "motion.c3d"
    write_c3d(existing, _motion(5), 25)
    (tmp_path / "adir.c3d").mkdir()
    before = snapshot(tmp_path)
    positions = call.pop("positions", _motion(5))
    if isinstance(positions, str):
        positions = _motion(5)
        positions[3, 2, 1] = np.inf if case == "infinite position" else 1e36
    target = tmp_path / call.pop("name", "motion.c3d")
    fps = call.pop("fps", 25)
    with pytest.raises(ArmsAnimationError) as err:
        write_c3d(target, positions, fps, **call)
    assert "\n" not in str(err.value) and str(err.value)
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("call, culprit", [
    (dict(labels=LABELS[:-1] + ("LONGLABELXXXXXXXX",)), "LONGLABELXXXXXXXX"),
    (dict(fps=-3), "-3"),
    (dict(name="nowhere/m.c3d"), "nowhere"),
    (dict(first_frame=70000), "70000"),
    (dict(screen=("+X", "+x")), "'\\+x'"),
    (dict(angles={"RKneeAngles": np.zeros((2, 2))}), "RKneeAngles"),
    (dict(angles={"lkjc": np.zeros((2, 3))}), "lkjc"),
])
def test_messages_name_the_culprit(tmp_path, call, culprit):
    target = tmp_path / call.pop("name", "m.c3d")
    with pytest.raises(ArmsAnimationError, match=culprit):
        write_c3d(target, _motion(2), call.pop("fps", 25), **call)


def test_more_frames_than_a_c3d_file_counts_exactly_are_refused_at_once(tmp_path):
    too_many = np.broadcast_to(np.zeros(3), (2**24 + 1, 1, 3))  # a view: no 400 MB array
    with pytest.raises(ArmsAnimationError, match="16,777,217 frames .*16,777,216"):
        write_c3d(tmp_path / "m.c3d", too_many, 25, labels=["A"], descriptions=[""])
    assert list(tmp_path.iterdir()) == []


def test_unwritable_directory_is_refused(read_only_dir):
    before = snapshot(read_only_dir)
    with pytest.raises(ArmsAnimationError, match="not writable"):
        write_c3d(read_only_dir / "m.c3d", _motion(2), 25)
    assert snapshot(read_only_dir) == before


def test_written_files_get_ordinary_permissions(tmp_path):
    out = tmp_path / "m.c3d"
    write_c3d(out, _motion(2), 25)
    mask = os.umask(0)
    os.umask(mask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~mask


def test_overwrites_an_existing_file_atomically(tmp_path):
    out = tmp_path / "motion.c3d"
    write_c3d(out, _motion(5), 25)
    write_c3d(out, _motion(8), 25)
    assert _ezc3d(out)["xyz"].shape[0] == 8
    assert [p.name for p in tmp_path.iterdir()] == ["motion.c3d"]


_FULL_DISK = """
import resource, signal, sys
import numpy as np
from arms_animation.core.c3d import read_c3d, write_c3d
from arms_animation.core.c3d.writer import MAX_DESCRIPTION
from arms_animation.core.errors import ArmsAnimationError
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails with EFBIG
resource.setrlimit(resource.RLIMIT_FSIZE, (200_000, 200_000))
try:
    write_c3d(sys.argv[1], np.zeros((20_000, 15, 3)), 25)
except ArmsAnimationError as exc:
    print(exc)
"""


@pytest.mark.skipif(sys.platform == "win32", reason="needs POSIX resource limits")
def test_a_write_that_fails_midway_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    existing = tmp_path / "motion.c3d"
    write_c3d(existing, _motion(5), 25)
    before = snapshot(tmp_path)
    run = subprocess.run([sys.executable, "-c", _FULL_DISK, str(existing)],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    message = run.stdout.strip()
    assert "could not write" in message and "\n" not in message
    assert snapshot(tmp_path) == before
