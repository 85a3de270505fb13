"""``info`` on real recordings and our own files, and damaged files refused in one line."""

from __future__ import annotations

import os
import shutil
import struct
import time

import numpy as np
import pytest
from folders import SAMPLES

from arms_animation.core.c3d import write_c3d
from arms_animation.core.errors import ArmsAnimationError
from arms_animation.core.info import format_summary, read_summary, summary_json
from arms_animation.core.skeleton import LABELS


def test_gait_sample():
    s = read_summary(SAMPLES / "Gait.c3d")
    assert s.rate == pytest.approx(100) and s.frames == 487 and s.first_frame == 1
    assert s.units == "mm" and s.duration == pytest.approx(4.87)
    assert len(s.analog_labels) == 28 and s.analog_rate == pytest.approx(1000)
    text = format_summary(s)
    assert "487" in text and "100 Hz" in text and "coordinate range (mm" in text
    assert any(line.startswith("RSHO") for line in text.splitlines())


def test_plug_in_gait_angles_are_listed_in_degrees_apart_from_markers():
    s = read_summary(SAMPLES / "PiG_Motion-FlatFoot-Full.c3d", "*hipangles")
    assert [p.label for p in s.points] == ["LHipAngles", "RHipAngles"]
    assert all(p.type == "angle" and p.units == "deg" for p in s.points)
    assert all(-180 <= v <= 180 for p in s.points for v in p.min + p.max)
    text = format_summary(s)
    assert "angles: coordinate range (deg" in text and "markers:" not in text
    assert "2 of 193" in text


def test_json_has_every_point_in_the_files_units():
    s = read_summary(SAMPLES / "dynamic.C3D")
    out = summary_json(s)
    assert {"file", "frames", "first_frame", "rate", "units", "points", "analog",
            "warnings"} <= set(out)
    assert out["frames"] == 296 and out["units"] == "mm" and len(out["points"]) == 34
    asis = next(p for p in out["points"] if p["label"] == "r asis")
    assert asis["valid"] == 280 and 870 < asis["min"][1] < asis["max"][1] < 940
    never = next(p for p in out["points"] if p["label"] == "r should")
    assert never["valid"] == 0 and never["min"] is None and never["max"] is None
    assert out["analog"]["channels"] == 6 and out["warnings"]


def test_our_own_file(tmp_path):
    pos = np.zeros((50, len(LABELS), 3))
    pos[:, 0, 0] = np.linspace(0.0, 1.0, 50)  # BACK moves 1 m along X
    pos[:, 0, 2] = 0.5
    pos[:, 5] = np.nan  # one point never valid
    pos[10, 6] = [9.0, 9.0, 9.0]
    pos[10, 6, 0] = np.nan  # its only far-off sample is invalid
    out = tmp_path / "ours.c3d"
    write_c3d(out, pos, 25)
    s = read_summary(out)
    assert tuple(p.label for p in s.points) == LABELS and s.frames == 50
    assert s.rate == pytest.approx(25) and s.units == "mm" and not s.analog_labels
    assert s.points[0].min == pytest.approx((0.0, 0.0, 500.0), abs=0.01)
    assert s.points[0].max == pytest.approx((1000.0, 0.0, 500.0), abs=0.01)
    assert s.points[5].min is None and s.points[5].valid == 0
    assert s.points[6].valid == 49 and s.points[6].max[1] == pytest.approx(0)
    assert s.warnings == ()
    lines = format_summary(s).splitlines()
    row = next(line for line in lines if line.startswith("BACK"))
    header = next(line for line in lines if line.startswith("label"))
    assert row.index("1000.0") + len("1000.0") == header.index("X max") + len("X max")
    assert "no valid samples" in next(line for line in lines if line.startswith("RKJC"))


def test_a_range_that_rounds_to_zero_reads_0_0_not_minus_0_0(tmp_path):
    pos = np.zeros((10, len(LABELS), 3))
    pos[:, 1, 1] = -1e-6  # LHJC a micrometre behind the origin: -0.001 mm
    pos[:, 2, 1] = -0.0
    out = tmp_path / "zeros.c3d"
    write_c3d(out, pos, 25)
    rows = [line.split() for line in format_summary(read_summary(out)).splitlines()
            if line.startswith(("LHJC", "LKJC"))]
    assert len(rows) == 2 and all(cells[2:] == ["0.0"] * 6 for cells in rows)


def test_a_pattern_that_matches_nothing_is_refused(tmp_path):
    out = tmp_path / "ours.c3d"
    write_c3d(out, np.zeros((5, len(LABELS), 3)), 25)
    with pytest.raises(ArmsAnimationError, match="no point label matches") as err:
        read_summary(out, "XYZ*")
    assert err.value.option == "points"


def _refused_quickly(path, *match):
    start = time.monotonic()
    with pytest.raises(ArmsAnimationError) as err:
        read_summary(path)
    assert time.monotonic() - start < 5
    msg = str(err.value)
    assert "\n" not in msg and str(path) in msg
    for m in match:
        assert m in msg
    return msg


@pytest.fixture
def good(tmp_path):
    """A real recording if available, else one of ours with a few hundred frames."""
    src = SAMPLES / "Gait.c3d"
    dst = tmp_path / "good.c3d"
    if src.is_file():
        shutil.copy(src, dst)
    else:
        write_c3d(dst, np.random.default_rng(1).normal(size=(400, len(LABELS), 3)), 100)
    return dst


@pytest.mark.parametrize("keep", [0, 1, 100, 511, 512, 600, 1024, 3000, 6000, -4096, -1])
def test_truncated_copies_are_refused_with_the_frames_they_hold(good, tmp_path, keep):
    """Cut at a byte offset; negative: that many bytes short of the promised data."""
    from arms_animation.core.c3d.format import inspect_c3d

    s = inspect_c3d(good)
    data_end = s.data_start + s.frame_count * s.frame_bytes
    data = good.read_bytes()
    cut = tmp_path / "cut.c3d"
    cut.write_bytes(data[:keep] if keep >= 0 else data[:data_end + keep])
    msg = _refused_quickly(cut)
    if keep < 0:
        whole = (data_end + keep - s.data_start) // s.frame_bytes
        assert "truncated" in msg and f"holds {whole} whole frames" in msg


def test_random_bytes_are_refused(tmp_path):
    rng = np.random.default_rng(7)
    for i in range(5):
        junk = tmp_path / f"junk{i}.c3d"
        raw = bytearray(rng.integers(0, 256, 20_000, dtype=np.uint8).tobytes())
        if i % 2:
            raw[0], raw[1] = 2, 0x50  # looks like a C3D header, rest is noise
        junk.write_bytes(bytes(raw))
        _refused_quickly(junk)


def _patched(good, tmp_path, offset, fmt, value):
    data = bytearray(good.read_bytes())
    processor = data[(data[0] - 1) * 512 + 3]
    struct.pack_into((">" if processor == 86 else "<") + fmt, data, offset, value)
    out = tmp_path / "patched.c3d"
    out.write_bytes(bytes(data))
    return out


def test_header_claiming_a_huge_frame_count_is_refused(good, tmp_path):
    _refused_quickly(_patched(good, tmp_path, 8, "H", 65000), "frames")


def test_parameter_pointer_outside_the_file_is_refused(good, tmp_path):
    _refused_quickly(_patched(good, tmp_path, 0, "B", 250))


def test_huge_point_count_in_parameters_and_header_is_refused(good, tmp_path):
    """Header and POINT:USED agree on a count the data section cannot hold."""
    from arms_animation.core.c3d.format import inspect_c3d

    used = inspect_c3d(good).get("POINT", "USED")
    data_offset = used.offset + 2 + len("USED") + 2 + 2  # record header, offset, type, ndims
    out = _patched(good, tmp_path, 2, "H", 30000)
    data = bytearray(out.read_bytes())
    processor = data[(data[0] - 1) * 512 + 3]
    struct.pack_into(">H" if processor == 86 else "<H", data, data_offset, 30000)
    out.write_bytes(bytes(data))
    _refused_quickly(out, "truncated")


def test_missing_path_directory_text_file_and_fifo_are_refused(tmp_path):
    _refused_quickly(tmp_path / "nothing.c3d", "no such file")
    _refused_quickly(tmp_path, "directory")
    text = tmp_path / "notes.c3d"
    text.write_text("this is not a motion capture file\n" * 40)
    _refused_quickly(text, "not a C3D file")
    if hasattr(os, "mkfifo"):
        fifo = tmp_path / "pipe.c3d"
        os.mkfifo(fifo)  # nobody writes to it: opening it blocking would hang
        _refused_quickly(fifo, "not a regular file")


def test_info_reads_in_process_without_ezc3d(tmp_path):
    """No child process and no ezc3d on the read path (it is the writer only)."""
    import subprocess
    import sys

    out = tmp_path / "ours.c3d"
    write_c3d(out, np.zeros((5, len(LABELS), 3)), 25)
    code = ("import sys, subprocess\n"
            "subprocess.Popen = None  # any child process would fail\n"
            "from arms_animation.cli import main\n"
            f"assert main(['info', {str(out)!r}]) == 0\n"
            "assert 'ezc3d' not in sys.modules, 'ezc3d imported'\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stderr
    assert "BACK" in result.stdout


def test_info_starts_without_the_other_commands(tmp_path):
    """``info`` builds its own options only: no other command's module, nor the fit, loads."""
    import subprocess
    import sys

    out = tmp_path / "ours.c3d"
    write_c3d(out, np.zeros((5, len(LABELS), 3)), 25)
    code = ("import sys\n"
            "from arms_animation.cli import COMMANDS, main\n"
            f"assert main(['info', {str(out)!r}]) == 0\n"
            "loaded = [m for m in sys.modules if m.startswith('arms_animation.')]\n"
            "others = [f'arms_animation.cli.{c}' for c in COMMANDS if c != 'info']\n"
            "heavy = ['arms_animation.core.fit', 'arms_animation.core.marker_sets']\n"
            "assert not set(loaded) & set(others + heavy), sorted(loaded)\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stderr
    assert "BACK" in result.stdout
