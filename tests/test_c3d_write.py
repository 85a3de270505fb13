"""C3D output as a user (and their other tools) would see it: ezc3d and the c3d package."""

from __future__ import annotations

import os
import warnings

import c3d
import ezc3d
import numpy as np
import pytest

from arms_animation.core.c3d import write_c3d
from arms_animation.core.c3d import writer as c3d_writer
from arms_animation.core.errors import ArmsAnimationError
from arms_animation.core.skeleton import DESCRIPTIONS, LABELS


def _motion(frames: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    pos = rng.uniform(-2.0, 2.0, (frames, len(LABELS), 3))
    pos[::5, 3, :] = np.nan  # every 5th sample of one point invalid
    pos[frames // 2, 7, 1] = np.nan  # a single NaN coordinate invalidates the sample
    return pos


def _read_c3d_package(path):
    with open(path, "rb") as fh, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = c3d.Reader(fh)
        pts = np.array([p for _, p, _ in r.read_frames()])
        return r, pts


def _check_both_readers(path, pos: np.ndarray, fps: float) -> None:
    frames = pos.shape[0]
    invalid = np.isnan(pos).any(axis=2)
    want = np.where(invalid[..., None], 0.0, pos * 1000.0)

    e = ezc3d.c3d(str(path))
    assert e["parameters"]["POINT"]["LABELS"]["value"] == list(LABELS)
    assert e["parameters"]["POINT"]["UNITS"]["value"] == ["mm"]
    assert e["header"]["points"]["frame_rate"] == pytest.approx(fps)
    assert e["header"]["points"]["first_frame"] == 0  # ezc3d counts from 0: file frame 1
    pts = e["data"]["points"]
    assert pts.shape == (4, len(LABELS), frames)
    got = pts[:3].transpose(2, 1, 0)
    assert np.array_equal(np.isnan(got).any(axis=2), invalid)
    assert np.allclose(got[~invalid], want[~invalid], atol=0.01)
    res = e["data"]["meta_points"]["residuals"][0].T
    assert np.all(res[invalid] == -1) and np.all(res[~invalid] >= 0)

    r, cp = _read_c3d_package(path)
    assert r.frame_count == frames and len(cp) == frames
    assert r.first_frame == 1
    assert r.point_rate == pytest.approx(fps)
    assert [s.strip() for s in r.point_labels] == list(LABELS)
    assert np.array_equal(cp[:, :, 3] < 0, invalid)
    assert np.allclose(cp[:, :, :3][~invalid], want[~invalid], atol=0.01)


def test_random_motion_round_trips_through_both_readers(tmp_path):
    pos = _motion(40)
    out = tmp_path / "random.c3d"
    write_c3d(out, pos, 25)
    _check_both_readers(out, pos, 25)


def test_known_trajectory_round_trips(tmp_path):
    t = np.arange(125) / 25.0
    pos = np.zeros((125, len(LABELS), 3))
    pos[:, :, 0] = np.cos(t)[:, None]
    pos[:, :, 1] = np.sin(t)[:, None]
    pos[:, :, 2] = np.arange(len(LABELS))[None, :] * 0.1
    pos[60:70, 11] = np.nan
    out = tmp_path / "circle.C3D"  # upper-case extension is fine
    write_c3d(out, pos, 29.97)
    _check_both_readers(out, pos, 29.97)
    e = ezc3d.c3d(str(out))
    assert e["data"]["points"][0, 0, 0] == pytest.approx(1000.0, abs=0.01)


def test_parameters_follow_the_spec(tmp_path):
    out = tmp_path / "params.c3d"
    write_c3d(out, _motion(3), 50)
    p = ezc3d.c3d(str(out))["parameters"]
    assert p["POINT"]["DESCRIPTIONS"]["value"] == list(DESCRIPTIONS)
    assert p["POINT"]["X_SCREEN"]["value"] == ["+X"]
    assert p["POINT"]["Y_SCREEN"]["value"] == ["+Z"]
    assert p["POINT"]["SCALE"]["value"][0] < 0  # float data
    assert p["POINT"]["RATE"]["value"][0] == pytest.approx(50)
    assert list(p["ANALOG"]["BITS"]["value"]) == [16]
    assert p["ANALOG"]["USED"]["value"][0] == 0
    assert p["ANALOG"]["RATE"]["value"][0] == pytest.approx(50)  # not 0


@pytest.mark.parametrize("frames", [65535, 65536])
def test_frame_count_boundary_reads_back_whole(tmp_path, frames):
    pos = np.zeros((frames, len(LABELS), 3))
    pos[:, 0, 0] = np.arange(frames) / 1000.0  # frame index in mm
    pos[-1, 1] = np.nan
    out = tmp_path / f"long{frames}.c3d"
    write_c3d(out, pos, 100)
    e = ezc3d.c3d(str(out))["data"]["points"]
    assert e.shape[2] == frames
    assert e[0, 0, -1] == pytest.approx(frames - 1)
    assert np.isnan(e[0, 1, -1]) and not np.isnan(e[0, 1, -2])
    r, cp = _read_c3d_package(out)
    assert r.frame_count == frames and len(cp) == frames
    assert cp[-1, 0, 0] == pytest.approx(frames - 1)
    assert cp[-1, 1, 3] < 0 and cp[-2, 1, 3] >= 0


def test_very_long_motion_reads_back_whole(tmp_path):
    frames = 200_000
    pos = np.zeros((frames, 2, 3))
    pos[:, 0, 0] = np.arange(frames) / 1000.0
    out = tmp_path / "verylong.c3d"
    write_c3d(out, pos, 1000, labels=["A", "B"], descriptions=["", ""])
    e = ezc3d.c3d(str(out))["data"]["points"]
    assert e.shape[2] == frames and e[0, 0, -1] == pytest.approx(frames - 1)


def _listing(folder):
    return {p.name: p.read_bytes() for p in folder.iterdir()}


BAD_CALLS = {
    "fps zero": dict(fps=0),
    "fps negative": dict(fps=-25),
    "fps nan": dict(fps=float("nan")),
    "fps inf": dict(fps=float("inf")),
    "fps text": dict(fps="fast"),
    "infinite position": dict(positions="inf"),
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
    "no .c3d suffix": dict(name="motion.txt"),
    "missing directory": dict(name="nowhere/motion.c3d"),
    "target is a directory": dict(name="adir.c3d"),
}


@pytest.mark.parametrize("case", list(BAD_CALLS))
def test_refusals_leave_the_directory_as_it_was(tmp_path, case):
    call = BAD_CALLS[case]
    existing = tmp_path / "motion.c3d"
    write_c3d(existing, _motion(5), 25)
    (tmp_path / "adir.c3d").mkdir()
    before = _listing_safe(tmp_path)
    positions = call.get("positions", _motion(5))
    if isinstance(positions, str):
        positions = _motion(5)
        positions[3, 2, 1] = np.inf
    target = tmp_path / call.get("name", "motion.c3d")
    with pytest.raises(ArmsAnimationError) as err:
        write_c3d(target, positions, call.get("fps", 25),
                  labels=call.get("labels", LABELS),
                  descriptions=call.get("descriptions", DESCRIPTIONS))
    assert "\n" not in str(err.value) and str(err.value)
    assert _listing_safe(tmp_path) == before


def _listing_safe(folder):
    return {p.name: (p.read_bytes() if p.is_file() else None) for p in folder.iterdir()}


def test_messages_name_the_culprit(tmp_path):
    with pytest.raises(ArmsAnimationError, match="LONGLABELXXXXXXXX"):
        write_c3d(tmp_path / "m.c3d", _motion(2), 25, labels=LABELS[:-1] + ("LONGLABELXXXXXXXX",))
    with pytest.raises(ArmsAnimationError, match="-3"):
        write_c3d(tmp_path / "m.c3d", _motion(2), -3)
    with pytest.raises(ArmsAnimationError, match="nowhere"):
        write_c3d(tmp_path / "nowhere" / "m.c3d", _motion(2), 25)


def test_unwritable_directory_is_refused(read_only_dir):
    before = _listing(read_only_dir)
    with pytest.raises(ArmsAnimationError, match="not writable"):
        write_c3d(read_only_dir / "m.c3d", _motion(2), 25)
    assert _listing(read_only_dir) == before


def test_written_files_get_ordinary_permissions(tmp_path):
    out = tmp_path / "m.c3d"
    write_c3d(out, _motion(2), 25)
    mask = os.umask(0)
    os.umask(mask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~mask


def test_failed_check_after_writing_keeps_old_file_and_no_temp(tmp_path, monkeypatch):
    existing = tmp_path / "motion.c3d"
    write_c3d(existing, _motion(5), 25)
    before = _listing(tmp_path)

    def broken(*args, **kwargs):
        raise ArmsAnimationError("simulated read-back failure")

    monkeypatch.setattr(c3d_writer, "_verify", broken)
    with pytest.raises(ArmsAnimationError, match="simulated"):
        write_c3d(existing, _motion(9, seed=1), 25)
    assert _listing(tmp_path) == before


def test_overwrites_an_existing_file_atomically(tmp_path):
    out = tmp_path / "motion.c3d"
    write_c3d(out, _motion(5), 25)
    write_c3d(out, _motion(8), 25)
    assert ezc3d.c3d(str(out))["data"]["points"].shape[2] == 8
    assert [p.name for p in tmp_path.iterdir()] == ["motion.c3d"]


def test_failure_to_create_the_temporary_file_is_one_clean_error(tmp_path, monkeypatch):
    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(c3d_writer.tempfile, "mkstemp", refuse)
    with pytest.raises(ArmsAnimationError, match="Permission denied"):
        write_c3d(tmp_path / "m.c3d", _motion(2), 25)
    assert list(tmp_path.iterdir()) == []
