"""``info`` on real recordings, on our own files, and on damaged files (refused, quickly)."""

from __future__ import annotations

import os
import shutil
import struct
import time
from pathlib import Path

import numpy as np
import pytest

from arms_animation.core.c3d import format as c3d_reader
from arms_animation.core.c3d import write_c3d
from arms_animation.core.errors import ArmsAnimationError
from arms_animation.core.info import format_summary, read_summary
from arms_animation.core.skeleton import LABELS

SAMPLES = Path(__file__).resolve().parents[1].parent / "shared" / "samples"
needs_samples = pytest.mark.skipif(not SAMPLES.is_dir(), reason=f"{SAMPLES} is absent")


@needs_samples
def test_gait_sample():
    s = read_summary(SAMPLES / "Gait.c3d")
    assert s.rate == pytest.approx(100) and s.frame_count == 487 and s.first_frame == 1
    assert len(s.labels) == 33 and {"RSHO", "RELB", "RWRI", "LSHO", "C7"} <= set(s.labels)
    assert s.units == "mm" and s.duration == pytest.approx(4.87)
    assert s.analog_count == 28 and s.analog_rate == pytest.approx(1000)
    text = format_summary(s)
    assert "487" in text and "100 Hz" in text
    assert any(line.startswith("RSHO") for line in text.splitlines())


@needs_samples
def test_plug_in_gait_sample_with_193_points_and_late_first_frame():
    s = read_summary(SAMPLES / "PiG_Motion-FlatFoot-Full.c3d")
    assert len(s.points) == 193 and s.frame_count == 315 and s.first_frame == 148
    assert {"LFHD", "C7", "LSHO", "LELB", "LASI"} <= set(s.labels)


@needs_samples
def test_integer_and_float_copies_of_one_trial_agree():
    ints = read_summary(SAMPLES / "Eb015pi.c3d")
    floats = read_summary(SAMPLES / "Eb015pr.c3d")
    assert ints.labels == floats.labels and ints.frame_count == floats.frame_count == 450
    assert ints.rate == floats.rate == pytest.approx(50)
    for a, b in zip(ints.points, floats.points, strict=True):
        assert a.valid_samples == b.valid_samples
        if a.range is not None:
            assert np.allclose(a.range, b.range, atol=0.1)


@needs_samples
def test_sample_with_analogs_but_no_analog_rate_is_not_misaligned():
    """dynamic.C3D lacks ANALOG:RATE; ranges must still be the real trajectories."""
    s = read_summary(SAMPLES / "dynamic.C3D")
    assert s.frame_count == 296 and s.rate == pytest.approx(100)
    asis = s.points[s.labels.index("r asis")]
    assert asis.valid_samples == 280  # as the independent c3d package reads it
    (_, ylo, _), (_, yhi, _) = asis.range
    assert 870 < ylo < yhi < 940  # a pelvis marker barely moves sideways
    assert "no valid samples" in format_summary(s)  # 'r should' is never seen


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
    assert s.labels == LABELS and s.frame_count == 50 and s.rate == pytest.approx(25)
    assert s.units == "mm" and s.duration == pytest.approx(2.0) and s.analog_count == 0
    lo, hi = s.points[0].range
    assert lo == pytest.approx((0.0, 0.0, 500.0), abs=0.01)
    assert hi == pytest.approx((1000.0, 0.0, 500.0), abs=0.01)
    assert s.points[5].range is None and s.points[5].valid_samples == 0
    assert s.points[6].valid_samples == 49 and s.points[6].range[1][1] == pytest.approx(0)
    lines = format_summary(s).splitlines()
    row = next(line for line in lines if line.startswith("BACK"))
    assert "1000.0" in row and "500.0" in row
    assert "no valid samples" in next(line for line in lines if line.startswith("RKJC"))
    header = next(line for line in lines if line.startswith("label"))
    assert row.index("1000.0") + len("1000.0") == header.index("X max") + len("X max")


def _refused_quickly(path, *match):
    start = time.monotonic()
    with pytest.raises(ArmsAnimationError) as err:
        read_summary(path)
    assert time.monotonic() - start < 20
    msg = str(err.value)
    assert "\n" not in msg and str(path) in msg
    for m in match:
        assert m in msg
    return msg


@needs_samples
@pytest.mark.parametrize("name", ["Empty.c3d", "badParameterOffset.c3d",
                                  "bad_parameter_section.c3d"])
def test_damaged_samples_are_refused(name):
    _refused_quickly(SAMPLES / "bad" / name)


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
def test_truncated_copies_are_refused(good, tmp_path, keep):
    """Cut at a byte offset; negative: that many bytes short of the promised data."""
    from arms_animation.core.c3d.format import inspect_c3d

    s = inspect_c3d(good)
    data_end = s.data_start + s.frame_count * s.frame_bytes
    data = good.read_bytes()
    cut = tmp_path / "cut.c3d"
    cut.write_bytes(data[:keep] if keep >= 0 else data[:data_end + keep])
    _refused_quickly(cut)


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


def test_header_claiming_a_huge_point_count_is_refused(good, tmp_path):
    _refused_quickly(_patched(good, tmp_path, 2, "H", 60000), "points")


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


def test_missing_path_directory_and_text_file_are_refused(tmp_path):
    _refused_quickly(tmp_path / "nothing.c3d", "no such file")
    _refused_quickly(tmp_path, "directory")
    text = tmp_path / "notes.c3d"
    text.write_text("this is not a motion capture file\n" * 40)
    _refused_quickly(text, "not a C3D file")


def test_a_reader_that_hangs_is_stopped(good, tmp_path, monkeypatch):
    hang = tmp_path / "hang.py"
    hang.write_text("import time\ntime.sleep(60)\n")
    monkeypatch.setattr(c3d_reader, "_PROBE", hang)
    monkeypatch.setattr(c3d_reader, "PROBE_TIMEOUT_S", 1.0)
    monkeypatch.setattr(c3d_reader, "PROBE_BYTES_PER_S", 10**12)
    msg = _refused_quickly(good, "could not be read as C3D")
    assert "gave up" in msg


@pytest.mark.skipif(os.name != "posix", reason="address-space limit is POSIX only")
def test_a_reader_that_eats_memory_is_stopped(good, tmp_path, monkeypatch):
    probe = Path(c3d_reader.__file__).with_name("c3d_probe.py").read_text()
    greedy = tmp_path / "greedy.py"
    greedy.write_text(probe.replace("    c = ezc3d.c3d(path)",
                                    "    hog = bytearray(8 * 1024**3)\n    c = ezc3d.c3d(path)"))
    monkeypatch.setattr(c3d_reader, "_PROBE", greedy)
    _refused_quickly(good, "could not be read as C3D", "memory")


def test_a_reader_that_crashes_is_one_clean_error(good, tmp_path, monkeypatch):
    crash = tmp_path / "crash.py"
    crash.write_text("import os\nos.abort()\n")
    monkeypatch.setattr(c3d_reader, "_PROBE", crash)
    msg = _refused_quickly(good, "could not be read as C3D")
    assert "signal" in msg
