"""read_c3d on real recordings: what BTK reads, with the coordinates two other readers read."""

from __future__ import annotations

import dataclasses
import struct
import warnings
from pathlib import Path

import numpy as np
import pytest
from folders import SAMPLES

from arms_animation.core.c3d import read_c3d
from arms_animation.core.errors import ArmsAnimationError

# What BTK reads from each sample (samples/README.md): points, frames, first frame, rate.
# A table of data: its rows are alike in shape by nature.
BTK = {
    "Gait.c3d": (33, 487, 1, 100),
    "PiG_Motion-FlatFoot-Full.c3d": (193, 315, 148, 100),
    "PiG_Calibration-FlatFoot-Full.c3d": (137, 94, 30, 100),
    "Eb015pi.c3d": (26, 450, 1, 50),
    "Eb015pr.c3d": (26, 450, 1, 50),
    "dynamic.C3D": (34, 296, 1, 100),
    "quirks/TYPE-2.C3D": (13, 199, 1, 60),
    "quirks/parameterOverflow.c3d": (142, 101, 1, 100),
    "quirks/ADemo1_rewrite_c3d_pc_float.c3d": (24, 512, 1, 200),
    "quirks/Eb015sr.c3d": (26, 450, 1, 50),
    "quirks/golfswing.c3d": (29, 514, 1, 107.5268784),
    "quirks/FP1.C3D": (8, 480, 1, 60),
}
# The c3d package refuses these two (a parameter defined twice; an analog count check).
BY_C3D = sorted(set(BTK) - {"PiG_Calibration-FlatFoot-Full.c3d", "quirks/FP1.C3D"})
# ezc3d misreads dynamic.C3D (no ANALOG:RATE), rejects MIPS and golfswing's OFFSET.
BY_EZC3D = sorted(set(BTK) - {"dynamic.C3D", "quirks/Eb015sr.c3d", "quirks/golfswing.c3d"})


def _in_file_units(rec) -> np.ndarray:
    """Our points back in the file's units (markers are in metres)."""
    out = rec.points.copy()
    markers = np.array([t == "marker" for t in rec.types])
    out[:, markers] /= {"mm": 0.001, "cm": 0.01, "m": 1.0}[rec.point_units]
    return out


def _agree(ours: np.ndarray, theirs: np.ndarray, invalid: np.ndarray) -> None:
    assert ours.shape == theirs.shape
    assert np.array_equal(np.isnan(ours).any(axis=2), invalid)
    diff = np.abs(ours - theirs)[~invalid]
    assert diff.size == 0 or diff.max() < 1e-3  # mm (or the file's units)


@pytest.mark.parametrize("name", sorted(BTK))
def test_reads_what_btk_reads(name):
    rec = read_c3d(SAMPLES / name)
    points, frames, first, rate = BTK[name]
    assert (len(rec.labels), rec.frames, rec.first_frame) == (points, frames, first)
    assert rec.rate == pytest.approx(rate, rel=1e-6)
    assert rec.points.shape == (frames, points, 3) and rec.residuals.shape == (frames, points)
    assert len(set(rec.labels)) == points
    assert all("\n" not in w for w in rec.warnings)


@pytest.mark.parametrize("name", BY_C3D)
def test_coordinates_match_the_c3d_package(name):
    import c3d

    with open(SAMPLES / name, "rb") as handle, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        frames = np.array([p for _, p, _ in c3d.Reader(handle).read_frames()])
    _agree(_in_file_units(read_c3d(SAMPLES / name)), frames[:, :, :3], frames[:, :, 3] < 0)


@pytest.mark.parametrize("name", BY_EZC3D)
def test_coordinates_and_analogs_match_ezc3d(name):
    import ezc3d

    c = ezc3d.c3d(str(SAMPLES / name))
    rec = read_c3d(SAMPLES / name)
    invalid = c["data"]["meta_points"]["residuals"][0].T < 0
    _agree(_in_file_units(rec), c["data"]["points"][:3].transpose(2, 1, 0), invalid)
    analog = c["data"]["analogs"][0].T
    assert rec.analog.shape == analog.shape
    assert np.allclose(rec.analog, analog, atol=1e-6)


def test_gait_is_in_metres_with_labels_descriptions_and_analogs():
    rec = read_c3d(SAMPLES / "Gait.c3d")
    assert {"RSHO", "RELB", "RWRI", "LSHO", "C7"} <= set(rec.labels)
    assert rec.descriptions[rec.labels.index("RSHO")] == "R.Shoulder"
    assert rec.point_units == "mm" and set(rec.types) == {"marker"}
    z = rec.point("RSHO")[:, 2]
    assert 1.0 < np.nanmedian(z) < 2.0  # a shoulder is 1-2 m above the floor
    assert rec.analog.shape == (4870, 28) and rec.analog_rate == pytest.approx(1000)
    assert len(rec.analog_labels) == 28 and rec.y_screen == "+Z"
    # Gait.c3d names four knee/ankle markers twice: the second use gets a suffix.
    assert "RKNE_2" in rec.labels and any("made unique" in w for w in rec.warnings)
    assert rec.base_labels[rec.labels.index("RKNE_2")] == "RKNE"  # as the file wrote it


def test_plug_in_gait_outputs_have_their_own_types_and_units():
    rec = read_c3d(SAMPLES / "PiG_Motion-FlatFoot-Full.c3d")
    k = rec.labels.index("LHipAngles")
    assert rec.types[k] == "angle" and rec.units[k] == "deg"
    assert np.nanmax(np.abs(rec.points[:, k])) < 180  # degrees, not metres
    assert {"force", "moment", "power"} <= set(rec.types)
    assert rec.types[rec.labels.index("LASI")] == "marker"
    assert rec.parameter("point", "used")[0] == 193


def test_a_parameter_defined_twice_keeps_its_first_definition():
    rec = read_c3d(SAMPLES / "PiG_Calibration-FlatFoot-Full.c3d")
    assert rec.parameter("PROCESSING", "Bodymass")[0] > 0  # the second definition is 0
    assert any("defined twice" in w for w in rec.warnings)


def test_dynamic_sample_is_not_misaligned_and_is_y_up():
    """dynamic.C3D lacks ANALOG:RATE (ezc3d misplaces its frames) and POINT:UNITS."""
    rec = read_c3d(SAMPLES / "dynamic.C3D")
    asis = rec.point("r asis")
    assert np.isfinite(asis).all(axis=1).sum() == 280  # as the c3d package reads it
    assert 0.870 < np.nanmin(asis[:, 1]) < np.nanmax(asis[:, 1]) < 0.940
    assert rec.y_screen is None and rec.x_screen is None  # as found: the file has neither
    assert any("POINT:UNITS" in w for w in rec.warnings)


def test_big_endian_and_integer_copies_of_one_trial_agree():
    ints = read_c3d(SAMPLES / "Eb015pi.c3d")
    for other in ("Eb015pr.c3d", "quirks/Eb015sr.c3d"):
        rec = read_c3d(SAMPLES / other)
        assert rec.labels == ints.labels
        both = np.isfinite(rec.points) & np.isfinite(ints.points)
        assert np.array_equal(np.isnan(rec.points), np.isnan(ints.points))
        assert np.abs(rec.points[both] - ints.points[both]).max() < 1e-4  # 0.1 mm of rounding


# Reproducers for each tolerance rule of docs/c3d-reading.md, made from a file we write and
# patched byte by byte; each rule both ways: the tolerated file reads right, a truly
# damaged one is refused in one line.

FRAMES = 40


@pytest.fixture
def ours(tmp_path):
    """One of our own files: 15 points moving in a known way, one sample invalid."""
    from arms_animation.core.c3d import write_c3d

    pos = np.random.default_rng(3).uniform(-1.0, 1.0, (FRAMES, 15, 3))
    pos[7, 2] = np.nan
    path = tmp_path / "ours.c3d"
    write_c3d(path, pos, 50)
    return path, pos


def _patch(path, out, *edits):
    """A copy of ``path`` with (byte offset, struct format, value) edits, little-endian;
    ``out`` is a path, or a name for a file beside ``path``."""
    data = bytearray(path.read_bytes())
    for offset, fmt, value in edits:
        struct.pack_into("<" + fmt, data, offset, value)
    out = out if isinstance(out, Path) else path.with_name(out)
    out.write_bytes(bytes(data))
    return out


def _values_at(path, group, name) -> int:
    """Byte offset of GROUP:NAME's values (after its header and dimensions)."""
    from arms_animation.core.c3d.format import inspect_c3d

    par = inspect_c3d(path).get(group, name)
    return par.offset + 2 + len(name) + 2 + 2 + len(par.dims)


def _record(path, group, name) -> int:
    from arms_animation.core.c3d.format import inspect_c3d

    return inspect_c3d(path).get(group, name).offset


def _reads_right(path, pos, *warned):
    rec = read_c3d(path)
    assert rec.frames == FRAMES and rec.rate == pytest.approx(50)
    assert np.array_equal(np.isnan(rec.points), np.isnan(pos))
    assert np.nanmax(np.abs(rec.points - pos)) < 1e-6
    for word in warned:
        assert any(word in w for w in rec.warnings), rec.warnings
    return rec


def _refused(path, *words):
    with pytest.raises(ArmsAnimationError) as err:
        read_c3d(path)
    msg = str(err.value)
    assert "\n" not in msg and str(path) in msg
    for word in words:
        assert word in msg, msg
    return msg


def test_our_own_file_reads_back_with_no_warning(ours):
    path, pos = ours
    rec = _reads_right(path, pos)
    assert rec.warnings == () and rec.labels[0] == "BACK" and rec.first_frame == 1
    assert rec.types == ("marker",) * 15 and rec.point_units == "mm"
    assert np.isnan(rec.residuals[7, 2]) and (rec.residuals[np.isfinite(rec.residuals)] == 0).all()


def test_an_orphan_parameter_is_ignored_but_group_id_zero_is_refused(ours):
    path, pos = ours
    at = _record(path, "POINT", "DESCRIPTIONS") + 1
    rec = _reads_right(_patch(path, "orphan.c3d", (at, "b", 9)), pos, "undefined group 9")
    assert rec.descriptions == ("",) * 15
    _refused(_patch(path, "zero.c3d", (at, "b", 0)), "group id 0")


def test_records_past_the_declared_blocks_are_read_unless_they_reach_the_data(ours):
    path, pos = ours
    nblocks = 512 + 2  # the parameter section's block count (its records need 3)
    _reads_right(_patch(path, "overflow.c3d", (nblocks, "B", 1)), pos, "run past the 1 blocks")
    # The header's data start moved inside the records: they run on into the data.
    _refused(_patch(path, "into_data.c3d", (16, "H", 3)), "runs on into the data")


def test_a_section_declaring_blocks_beyond_the_data_start_trusts_the_data_start(ours):
    path, pos = ours
    _reads_right(_patch(path, "early.c3d", (512 + 2, "B", 40)), pos, "declares 40 blocks")
    # Values claiming more bytes than lie before the next record: damaged, refused.
    labels = _record(path, "POINT", "LABELS")
    _refused(_patch(path, "overlong.c3d", (labels + 2 + 6 + 2 + 2, "B", 40)),
             "next record starts")


def test_a_wrong_header_point_or_analog_count_is_settled_by_the_files_size(ours):
    path, pos = ours
    _reads_right(_patch(path, "points.c3d", (2, "H", 20)), pos, "header says 20 points")
    _reads_right(_patch(path, "analog.c3d", (4, "H", 16)), pos, "16 analog values")
    # Header and ANALOG:USED agree on channels the data section does not hold.
    both = _patch(path, "both.c3d", (4, "H", 16), (_values_at(path, "ANALOG", "USED"), "H", 16))
    _refused(both, "truncated")


def test_no_point_group_or_no_parameters_reads_the_points_from_the_header(ours):
    path, pos = ours
    group = _record(path, "POINT", "USED") - 10  # the POINT group record before it
    nameless = _patch(path, "nopoint.c3d", (group + 2, "5s", b"PXINT"))
    rec = _reads_right(nameless, pos, "no POINT group")
    assert rec.labels == tuple(f"uname*{k}" for k in range(1, 16))
    empty = _patch(path, "noparams.c3d", (512 + 4, "b", 0))
    assert _reads_right(empty, pos, "no parameters").parameters == {}
    # With nothing to check it against, a wrong header point count is refused.
    _refused(_patch(path, "nopoint_bad.c3d", (group + 2, "5s", b"PXINT"), (2, "H", 20)),
             "truncated")


def test_a_parameter_defined_twice_keeps_the_first(ours):
    path, pos = ours
    rate = _record(path, "POINT", "RATE")  # renamed USED: a second USED, of 50.0
    rec = _reads_right(_patch(path, "twice.c3d", (rate + 2, "4s", b"USED")), pos,
                       "defined twice")
    assert list(rec.parameter("POINT", "USED")) == [15] and len(rec.labels) == 15


def test_a_zero_first_frame_reads_as_one_but_an_empty_range_is_refused(ours):
    path, pos = ours
    start = _values_at(path, "TRIAL", "ACTUAL_START_FIELD")
    end = _values_at(path, "TRIAL", "ACTUAL_END_FIELD")
    zero = _patch(path, "zero.c3d", (6, "H", 0), (8, "H", FRAMES - 1), (start, "H", 0),
                  (end, "H", FRAMES - 1))
    assert _reads_right(zero, pos, "first frame 0").first_frame == 1
    _refused(_patch(path, "empty.c3d", (6, "H", 50), (8, "H", 10), (start, "H", 50),
                    (end, "H", 10)), "is empty")


def test_point_frames_off_by_one_keeps_the_header_but_a_short_file_is_refused(ours):
    path, pos = ours
    frames = _values_at(path, "POINT", "FRAMES")
    _reads_right(_patch(path, "frames.c3d", (frames, "H", FRAMES + 1)), pos, "POINT:FRAMES")
    end = _values_at(path, "TRIAL", "ACTUAL_END_FIELD")
    longer = _patch(path, "longer.c3d", (8, "H", FRAMES + 9), (end, "H", FRAMES + 9))
    _refused(longer, "truncated", f"holds {FRAMES} whole frames")


def test_header_scale_wins_over_point_scale(ours):
    path, pos = ours
    scale = _values_at(path, "POINT", "SCALE")
    _reads_right(_patch(path, "scale.c3d", (scale, "f", -0.5)), pos, "header's is used")


def _convert(path, out, processor):
    """Our (Intel, float) file rewritten for SGI/MIPS (86) or DEC (85), value by value."""
    from arms_animation.core.c3d.format import inspect_c3d

    s = inspect_c3d(path)
    data = bytearray(path.read_bytes())

    def floats(at, n):
        values = np.frombuffer(bytes(data[at : at + 4 * n]), "<f4")
        if processor == 86:
            raw = values.astype(">f4").tobytes()
        else:  # VAX F: the value x 4 as IEEE, its two 16-bit words swapped
            raw = (values * np.float32(4)).astype("<f4").view("<u2")
            raw = raw.reshape(-1, 2)[:, ::-1].tobytes()
        data[at : at + 4 * n] = raw

    def words(at, n):
        if processor == 86:
            data[at : at + 2 * n] = np.frombuffer(bytes(data[at : at + 2 * n]), "<u2") \
                .astype(">u2").tobytes()

    words(2, 5), floats(12, 1), words(16, 2), floats(20, 1), words(24, 244)
    data[512 + 3] = processor
    for offset, _ in s.layout:
        nchars = abs(struct.unpack_from("b", data, offset)[0])
        words(offset + 2 + nchars, 1)
    for group in s.parameters.values():
        for par in group.values():
            at = par.offset + 2 + len(par.name) + 2 + 2 + len(par.dims)
            count = int(np.prod(par.dims, dtype=np.int64))
            if par.type == 2:
                words(at, count)
            elif par.type == 4:
                floats(at, count)
    floats(s.data_start, s.frame_count * s.frame_bytes // 4)
    out = path.with_name(out)
    out.write_bytes(bytes(data))
    return out


@pytest.mark.parametrize("processor", [85, 86])
def test_dec_and_big_endian_copies_of_our_file_read_the_same(ours, processor):
    path, pos = ours
    rec = _reads_right(_convert(path, f"p{processor}.c3d", processor), pos)
    assert rec.warnings == () and rec.labels == read_c3d(path).labels


def test_a_long_file_we_write_reads_whole(tmp_path):
    """Over 65,535 frames: header 65535, TRIAL:ACTUAL_END_FIELD and POINT:LONG_FRAMES."""
    from arms_animation.core.c3d import write_c3d

    frames = 70_000
    pos = np.zeros((frames, 15, 3))
    pos[:, 1, 0] = np.arange(frames) / 1000.0  # a ramp: every frame in its place
    write_c3d(tmp_path / "long.c3d", pos, 100)
    rec = read_c3d(tmp_path / "long.c3d")
    assert rec.frames == frames and rec.warnings == ()
    assert np.allclose(rec.points[:, 1, 0], pos[:, 1, 0], atol=1e-6)


@pytest.mark.parametrize("word, valid", [(0.0, True), (256.0, True), (-1.0, False),
                                         (65535.0, False), (float("nan"), False),
                                         (2.0**32 - 256, False), (2.0**32 + 512, True)])
def test_the_fourth_float_is_read_as_a_signed_16_bit_word(ours, word, valid):
    """As C3D readers do: converted to an integer, its low 16 bits signed (65535.0 is invalid)."""
    from arms_animation.core.c3d.format import inspect_c3d

    path, pos = ours
    s = inspect_c3d(path)
    at = s.data_start + 5 * s.frame_bytes + 4 * 16 + 12  # frame 6, point 5, fourth value
    rec = read_c3d(_patch(path, "word.c3d", (at, "f", word)))
    assert np.isfinite(rec.points[5, 4]).all() == valid
    assert np.isfinite(rec.residuals[5, 4]) == valid
    others = np.ones(rec.points.shape[:2], dtype=bool)
    others[5, 4] = False
    assert np.array_equal(np.isnan(rec.points[others]), np.isnan(pos[others]))


def test_points_by_label_parameters_and_zero_as_a_gap(tmp_path):
    from arms_animation.core.c3d import write_c3d

    pos = np.random.default_rng(5).uniform(-1.0, 1.0, (10, 15, 3))
    pos[:, 0] = 0.0  # BACK at the origin, as in our own motions
    write_c3d(tmp_path / "z.c3d", pos, 50)
    rec = read_c3d(tmp_path / "z.c3d")
    assert np.array_equal(rec.point("back"), np.zeros((10, 3)))  # valid by default
    assert np.allclose(rec.point("LSJC"), pos[:, rec.labels.index("LSJC")], atol=1e-6)
    with pytest.raises(KeyError):
        rec.point("NOSE")
    assert rec.parameter("point", "units") == ["mm"] and rec.parameter("X", "Y", 7) == 7
    gaps = read_c3d(tmp_path / "z.c3d", zero_is_gap=True)
    assert np.isnan(gaps.point("BACK")).all() and np.isnan(gaps.residuals[:, 0]).all()
    assert np.isfinite(gaps.points[:, 1:]).all()


def test_a_header_analog_count_the_size_contradicts_gives_way_to_the_parameters(tmp_path):
    """The MotionMonitor case: header 16 analog values per frame, parameters and size 64."""
    original = read_c3d(SAMPLES / "Eb015pi.c3d")
    rec = read_c3d(_patch(SAMPLES / "Eb015pi.c3d", tmp_path / "analog16.c3d", (4, "H", 16)))
    assert any("16 analog values" in w and "used" in w for w in rec.warnings)
    assert np.array_equal(rec.points, original.points, equal_nan=True)
    assert np.array_equal(rec.analog, original.analog)


def test_damaged_copies_read_or_are_refused_in_one_line_never_crash(ours, tmp_path):
    """Random bytes of the header and parameters changed: a warning or a clean refusal."""
    import warnings as python_warnings

    path, _ = ours
    original = path.read_bytes()
    rng = np.random.default_rng(11)
    target = tmp_path / "mutant.c3d"
    for _ in range(400):
        data = bytearray(original)
        for at in rng.integers(0, 2048, rng.integers(1, 6)):
            data[at] = rng.integers(0, 256)
        target.write_bytes(bytes(data))
        with python_warnings.catch_warnings():
            python_warnings.simplefilter("error")  # no numpy warning leaks out either
            try:
                rec = read_c3d(target)
            except ArmsAnimationError as err:
                assert "\n" not in str(err)
            else:
                assert rec.points.shape[:2] == rec.residuals.shape


def test_a_description_into_the_next_record_or_a_pointer_into_the_data_is_tolerated(ours):
    from arms_animation.core.c3d.format import inspect_c3d

    path, pos = ours
    desc = _values_at(path, "POINT", "USED") + 2  # the byte giving its description's length
    _reads_right(_patch(path, "desc.c3d", (desc, "B", 200)), pos, "description of parameter USED")
    last = inspect_c3d(path).layout[-1][0]
    nchars = abs(struct.unpack_from("b", path.read_bytes(), last)[0])
    rec = _reads_right(_patch(path, "pointer.c3d", (last + 2 + nchars, "H", 4000)), pos,
                       "would lie in the data")
    assert rec.labels[0] == "BACK"


def test_events_come_as_frame_numbers_and_angles_in_degrees():
    rec = read_c3d(SAMPLES / "PiG_Motion-FlatFoot-Full.c3d")
    frames = rec.event_frames()
    assert len(frames) == len(rec.events()) > 0
    for (context, label, seconds), (c, lab, number) in zip(rec.events(), frames, strict=True):
        assert (c, lab) == (context, label) and number == round(seconds * rec.rate) + 1
    strikes = [n for c, lab, n in frames if lab == "Foot Strike"]
    assert strikes and all(rec.first_frame <= n < rec.first_frame + rec.frames for n in strikes)
    k = rec.labels.index("LKneeAngles")
    assert rec.units[k] == "deg"
    np.testing.assert_array_equal(rec.degrees("LKneeAngles"), rec.points[:, k])
    in_radians = dataclasses.replace(rec, units=tuple("rad" if i == k else u
                                                      for i, u in enumerate(rec.units)))
    np.testing.assert_allclose(in_radians.degrees("lkneeangles"), np.degrees(rec.points[:, k]))
