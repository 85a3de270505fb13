"""The fitted C3D keeps its recording: markers, analog channels, force platforms, events.

Every comparison is one reader on the source against the same reader on the
fitted file: ezc3d, the ``c3d`` package and ours. Analog values must be
identical (the stored words travel with the same scales); markers equal to
float32 rounding in the file's unit (mm), gaps where the source has them.
"""

from __future__ import annotations

import warnings
from dataclasses import replace

import c3d
import ezc3d
import numpy as np
import pytest
from btk_check import btk_warnings
from folders import SAMPLES

from arms_animation.cli import main
from arms_animation.core.c3d import read_c3d
from arms_animation.core.errors import ArmsAnimationError
from arms_animation.core.pipeline import build
from arms_animation.core.skeleton import LABELS
from arms_animation.core.writers.c3d import write_animation
from arms_animation.core.writers.kept_recording import KeepOptions

PIG = SAMPLES / "PiG_Motion-FlatFoot-Full.c3d"
GAIT = SAMPLES / "Gait.c3d"  # DEC integers, two force plates with a calibration matrix
FP1 = SAMPLES / "quirks" / "FP1.C3D"  # metres, one force plate
ADEMO = SAMPLES / "quirks" / "ADemo1_rewrite_c3d_pc_float.c3d"
SEGMENT_POINTS = ("PELO", "PELA", "LFEO", "LFEP", "RTIO", "HEDO")
OUTPUTS = ("LHipAngles", "LGroundReactionForce", "LKneeMoment", "LAnklePower", "CentreOfMass")


def _ezc3d(path) -> dict:
    e = ezc3d.c3d(str(path))
    points = e["data"]["points"][:3].transpose(2, 1, 0).copy()
    residuals = e["data"]["meta_points"]["residuals"][0].T
    points[residuals < 0] = np.nan
    return {"labels": [s.strip() for s in e["parameters"]["POINT"]["LABELS"]["value"]],
            "points": points, "analog": e["data"]["analogs"][0],
            "parameters": e["parameters"]}


def _c3d_package(path) -> dict:
    with open(path, "rb") as handle, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reader = c3d.Reader(handle)
        labels = [s.strip() for s in reader.point_labels]
        frames = list(reader.read_frames())
    points = np.array([p for _, p, _ in frames])
    xyz = points[:, :, :3].copy()
    xyz[points[:, :, 3] < 0] = np.nan
    analog = [a for _, _, a in frames]
    return {"labels": labels, "points": xyz,
            "analog": np.concatenate(analog, axis=1) if np.ndim(analog[0]) == 2
            else np.zeros((0, 0))}


def _ours(path) -> dict:
    r = read_c3d(path)
    return {"labels": list(r.labels), "points": r.points, "analog": r.analog, "recording": r}


def _same_points(got: np.ndarray, want: np.ndarray, atol: float) -> bool:
    gaps = np.isnan(want).any(axis=-1)
    return np.array_equal(np.isnan(got).any(axis=-1), gaps) \
        and np.allclose(got[~gaps], want[~gaps], rtol=1e-6, atol=atol)


def _check_kept(source, out, markers, readers=(_ezc3d, _c3d_package, _ours)) -> None:
    """``markers`` of ``source`` in ``out`` as each reader reads both (the fitted file in mm,
    whatever the source's unit); analog identical."""
    to_mm = {"mm": 1.0, "m": 1000.0}[read_c3d(source).point_units]
    for read in readers:
        was, now = read(source), read(out)
        assert now["labels"][:len(LABELS)] == list(LABELS)
        scale = 1e-6 if read is _ours else 1e-3  # ours in metres, theirs in mm
        for label in markers:
            want = was["points"][:, was["labels"].index(label)] * (1 if read is _ours else to_mm)
            got = now["points"][:, now["labels"].index(label)]
            assert _same_points(got, want, scale * 1e-2), (read.__name__, label)
        assert now["analog"].shape == was["analog"].shape
        assert np.array_equal(now["analog"], was["analog"]), read.__name__
    assert read_c3d(out).analog_rate == read_c3d(source).analog_rate > 0
    assert btk_warnings(out) == []


def _markers(path) -> list[str]:
    r = read_c3d(path)
    return [lab for lab, kind in zip(r.labels, r.types, strict=True) if kind == "marker"]


def _plates_by_the_c3d_package(path) -> dict:
    """FORCE_PLATFORM as the ``c3d`` package reads it: each parameter's type, dimensions and
    bytes (an Intel file's, like ours)."""
    with open(path, "rb") as handle, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        group = c3d.Reader(handle).get("FORCE_PLATFORM")
        return {name: (p.bytes_per_element, tuple(p.dimensions), bytes(p.bytes))
                for name, p in group.param_items()}


def _force_platforms(path) -> dict:
    group = ezc3d.c3d(str(path))["parameters"]["FORCE_PLATFORM"]
    return {name: np.asarray(p["value"]) for name, p in group.items() if name != "__METADATA__"}


@pytest.fixture(scope="module")
def pig_fits(tmp_path_factory):
    """The PiG trial fitted three ways: by default, --keep-outputs --angles, --no-recording."""
    folder = tmp_path_factory.mktemp("pig")
    runs = {"default": [], "outputs": ["--keep-outputs", "--angles"],
            "none": ["--no-recording", "--angles"]}
    for name, extra in runs.items():
        assert main(["fit", str(PIG), "--output", str(folder / f"{name}.c3d"), *extra]) == 0
    return {name: folder / f"{name}.c3d" for name in runs}


def test_markers_analog_and_force_plates_survive_the_fit(pig_fits):
    out = pig_fits["default"]
    markers = _markers(PIG)
    stems = {lab[:3] for lab in markers if all(lab[:3] + end in markers for end in "OALP")}
    kept = [lab for lab in markers if not (len(lab) == 4 and lab[:3] in stems
                                           and lab[3] in "OALP")
            and not lab.startswith("CentreOfMass")]
    assert "LASI" in kept and "LTOE" in kept and "LFEO" not in kept
    assert len(markers) - len(kept) == 4 * 19 + 2  # 19 segments, and the centre of mass
    _check_kept(PIG, out, kept)
    assert read_c3d(out).labels[len(LABELS):] == tuple(kept)
    analog = [_ezc3d(path)["parameters"]["ANALOG"] for path in (PIG, out)]
    for name in ("LABELS", "DESCRIPTIONS", "UNITS", "SCALE", "OFFSET", "GEN_SCALE", "GAIN"):
        assert list(np.ravel(analog[1][name]["value"])) == \
            list(np.ravel(analog[0][name]["value"])), name
    was, now = _force_platforms(PIG), _force_platforms(out)
    assert set(was) <= set(now) and was["CORNERS"].size
    for name, value in was.items():
        assert np.array_equal(now[name], value), name
    was, now = _plates_by_the_c3d_package(PIG), _plates_by_the_c3d_package(out)
    # the c3d package also shows the source with a CAL_MATRIX of no values, which is no
    # record of the file's (ours and ezc3d find none): the parameters with values compare
    assert len([v for v in was.values() if v[2]]) == 6
    assert {k: v for k, v in now.items() if v[2]} == {k: v for k, v in was.items() if v[2]}
    gaps = np.isnan(read_c3d(PIG).point("LFHD")).any(axis=1)
    assert gaps.sum() == 30  # the trial's gaps stay gaps
    assert np.isnan(read_c3d(out).point("LFHD")).any(axis=1).tolist() == gaps.tolist()


def test_model_outputs_are_left_out_unless_asked(pig_fits):
    default = read_c3d(pig_fits["default"])
    for label in (*SEGMENT_POINTS, *OUTPUTS):
        assert label not in default.labels
    assert default.parameter("POINT", "ANGLES") is None
    with_outputs = read_c3d(pig_fits["outputs"])
    source = read_c3d(PIG)
    for label in (*SEGMENT_POINTS, "LGroundReactionForce", "LKneeMoment", "LAnklePower",
                  "CentreOfMass"):
        k = with_outputs.labels.index(label)
        assert with_outputs.types[k] == source.types[source.labels.index(label)]
        assert _same_points(with_outputs.point(label), source.point(label), 1e-5), label
    assert "LKneeMoment" in with_outputs.parameter("POINT", "MOMENTS")
    assert with_outputs.parameter("POINT", "FORCE_UNITS") == ["N"]
    e = _ezc3d(pig_fits["outputs"])
    assert "LAnklePower" in e["parameters"]["POINT"]["POWERS"]["value"]
    assert btk_warnings(pig_fits["outputs"]) == []


def test_a_label_of_ours_replaces_the_recordings(tmp_path):
    """A recording with points named as ours (any case): the fitted file has ours alone."""
    from arms_animation.core.c3d import write_c3d

    r = read_c3d(PIG)
    lasi = r.point("LASI")
    source = tmp_path / "named.c3d"
    write_c3d(source, np.stack([lasi, lasi + 0.1, lasi - 0.1], axis=1), r.rate,
              ["LHJC", "neck", "LASI"], ["", "", ""], first_frame=r.first_frame)
    animation = replace(build("bending", fps=r.rate, frames=r.frames),
                        first_frame=r.first_frame, source=str(source))
    out = tmp_path / "fitted.c3d"
    said = write_animation(out, animation)
    assert len(said) == 1 and "LHJC, neck replaced by the fitted points" in said[0]
    for read in (_ezc3d, _c3d_package, _ours):
        got = read(out)
        assert got["labels"] == [*LABELS, "LASI"], read.__name__
    back = read_c3d(out)
    assert np.allclose(back.point("LHJC"), animation.positions[:, LABELS.index("LHJC")],
                       atol=1e-6)
    assert np.allclose(back.point("NECK"), animation.positions[:, LABELS.index("NECK")],
                       atol=1e-6)
    assert _same_points(back.point("LASI"), lasi - 0.1, 1e-6)


def test_the_recordings_angles_give_way_to_ours(pig_fits):
    """--angles --keep-outputs: Nexus' LHipAngles ... give way to the fit's own."""
    kept, ours = (read_c3d(pig_fits[k]) for k in ("outputs", "none"))
    nexus = read_c3d(PIG)
    for label in ("LHipAngles", "RKneeAngles", "LFootProgressAngles"):
        assert kept.labels.count(label) == 1
        assert np.array_equal(kept.point(label), ours.point(label), equal_nan=True)
        assert not np.array_equal(kept.point(label), nexus.point(label), equal_nan=True)
    angles = kept.parameter("POINT", "ANGLES")
    assert len(angles) == len(set(angles)) == 26


def test_no_recording_writes_our_points_alone(pig_fits):
    alone, kept = read_c3d(pig_fits["none"]), read_c3d(pig_fits["default"])
    assert alone.labels[:len(LABELS)] == LABELS and "LASI" not in alone.labels
    assert len(alone.labels) == len(LABELS) + 26 and alone.analog.shape[1] == 0
    assert list(alone.parameter("FORCE_PLATFORM", "USED")) == [0]  # ezc3d's empty group
    assert np.size(alone.parameter("FORCE_PLATFORM", "CORNERS", [])) == 0
    assert np.array_equal(alone.points[:, :len(LABELS)], kept.points[:, :len(LABELS)],
                          equal_nan=True)


def test_events_are_written_once(pig_fits):
    source = read_c3d(PIG).events()
    assert source
    for out in pig_fits.values():
        events = read_c3d(out).events()
        assert [e[:2] for e in events] == [e[:2] for e in source]
        assert [e[2] for e in events] == pytest.approx([e[2] for e in source], abs=1e-6)
        assert int(_ezc3d(out)["parameters"]["EVENT"]["USED"]["value"][0]) == len(source)
    was = _ezc3d(PIG)["parameters"]["EVENT"]
    for name in ("DESCRIPTIONS", "ICON_IDS", "SUBJECTS", "GENERIC_FLAGS"):  # Nexus' own
        now = _ezc3d(pig_fits["default"])["parameters"]["EVENT"][name]["value"]
        assert list(np.ravel(now)) == list(np.ravel(was[name]["value"])), name
        assert name not in _ezc3d(pig_fits["none"])["parameters"]["EVENT"]
    assert was["DESCRIPTIONS"]["value"][0] == "The instant the heel strikes the ground"


def test_an_integer_dec_recording_with_force_plates(tmp_path):
    """Gait.c3d: DEC integers, scaled; analog words exact as floats, the calibration matrix."""
    out = tmp_path / "gait.c3d"
    assert main(["fit", str(GAIT), "--output", str(out)]) == 0
    _check_kept(GAIT, out, [lab for lab in _markers(GAIT) if lab not in ("RFOO", "LFOO")][:20])
    a, b = read_c3d(GAIT), read_c3d(out)
    k, j = a.labels.index("RASI"), b.labels.index("RASI")
    assert np.nanmax(a.residuals[:, k]) > 0  # residuals and camera masks as the source's
    assert np.allclose(b.residuals[:, j], a.residuals[:, k], rtol=1e-6, equal_nan=True)
    ea, eb = ezc3d.c3d(str(GAIT)), ezc3d.c3d(str(out))
    valid = ea["data"]["meta_points"]["residuals"][0, k] >= 0
    masks = [e["data"]["meta_points"]["camera_masks"][:, m][:, valid]
             for e, m in ((ea, k), (eb, j))]
    assert masks[0].any() and np.array_equal(masks[0], masks[1])
    was, now = _force_platforms(GAIT), _force_platforms(out)
    for name in ("CAL_MATRIX", "CORNERS", "ORIGIN", "CHANNEL", "TYPE", "USED"):
        assert np.allclose(now[name], was[name], rtol=1e-7, atol=0), name


@pytest.mark.parametrize("source", [FP1, ADEMO], ids=["FP1-metres", "ADemo1-float"])
def test_a_force_plate_recording_kept_beside_an_animation_of_its_frames(source, tmp_path):
    """Neither file has a marker set to fit: an animation of its frames is written with it."""
    r = read_c3d(source)
    animation = replace(build("bending", fps=r.rate, frames=r.frames),
                        first_frame=r.first_frame, source=str(source))
    out = tmp_path / "kept.c3d"
    assert write_animation(out, animation) == ()
    readers = (_ezc3d, _c3d_package, _ours)
    if source == FP1:
        # the c3d package refuses FP1 itself as input (it takes ANALOG:USED for the analog
        # values per frame): it reads the fitted file like ours instead.
        readers = (_ezc3d, _ours)
        assert np.array_equal(_c3d_package(out)["analog"], _ours(out)["analog"].T)
    if source == ADEMO:
        # ezc3d 1.7.2 reads ADemo1's source with garbage (its parameter section declares
        # more blocks than lie before the data): the c3d package and ours stand for it.
        readers = (_c3d_package, _ours)
        assert np.array_equal(_ezc3d(out)["analog"], _ours(out)["analog"].T)
    _check_kept(source, out, _markers(source), readers)
    was, now = _force_platforms(source), _force_platforms(out)
    for name in ("CORNERS", "ORIGIN", "CHANNEL"):
        assert np.array_equal(now[name], was[name]), name


def test_a_recording_changed_since_the_fit_is_refused(tmp_path):
    animation = replace(build("bending", fps=100, frames=50), source=str(PIG))
    out = tmp_path / "kept.c3d"
    with pytest.raises(ArmsAnimationError, match="are not the fitted ones"):
        write_animation(out, animation)
    assert not out.exists()
    write_animation(out, animation, keep=KeepOptions(recording=False))
    assert read_c3d(out).labels == LABELS


def test_a_batch_keeps_the_recording(tmp_path):
    folder = tmp_path / "out"
    assert main(["fit", str(PIG), "--output-dir", str(folder)]) == 0
    out = read_c3d(folder / "PiG_Motion-FlatFoot-Full.c3d")
    assert "LASI" in out.labels and out.analog.shape == read_c3d(PIG).analog.shape


def test_keep_outputs_without_the_recording_is_refused(tmp_path, capsys):
    out = tmp_path / "x.c3d"
    assert main(["fit", str(PIG), "--output", str(out), "--no-recording",
                 "--keep-outputs"]) == 2
    assert "--keep-outputs" in capsys.readouterr().err and not out.exists()


def test_the_recording_streamed_in_many_blocks_is_the_same_file(pig_fits, tmp_path,
                                                                 monkeypatch):
    """Blocks of a few frames (a long recording's case) write the very same bytes."""
    from arms_animation.core.c3d import writer
    from arms_animation.core.fit import fit

    animation = fit(PIG).animation
    whole, pieces = tmp_path / "whole.c3d", tmp_path / "pieces.c3d"
    write_animation(whole, animation)
    monkeypatch.setattr(writer, "_CHUNK_BYTES", 7 * 4096)  # 7 frames of 4 KB or so a block
    write_animation(pieces, animation)
    assert whole.read_bytes() == pieces.read_bytes() == pig_fits["default"].read_bytes()


def test_keep_options_are_checked():
    with pytest.raises(ArmsAnimationError, match="must be true or false"):
        KeepOptions(recording="yes")


def _group(path, group: str) -> dict:
    """A group's parameters as ezc3d reads them: name -> the values, flat."""
    parameters = ezc3d.c3d(str(path))["parameters"]
    if group not in parameters:
        return {}
    return {name: [v.strip() if isinstance(v, str) else float(v)
                   for v in np.ravel(p["value"])]
            for name, p in parameters[group].items() if name != "__METADATA__"}


def test_the_subject_and_its_measurements_survive_the_fit(pig_fits):
    """SUBJECTS, PROCESSING (the subject's measurements) and EVENT_CONTEXT come over whole,
    as ezc3d, the c3d package and our reader see them; MANUFACTURER says who made the
    fitted file (us), and Nexus' ANALYSIS (the trial's gait parameters, an output) comes
    only with the outputs."""
    out = pig_fits["default"]
    for group in ("SUBJECTS", "PROCESSING", "EVENT_CONTEXT"):
        was = _group(PIG, group)
        assert len(was) >= 3, group
        assert _group(out, group) == was, group
    assert read_c3d(out).parameter("SUBJECTS", "NAMES") == \
        read_c3d(PIG).parameter("SUBJECTS", "NAMES")
    with open(out, "rb") as handle:
        body_mass = c3d.Reader(handle).get("PROCESSING:BODYMASS").float_value
    assert body_mass == pytest.approx(_group(PIG, "PROCESSING")["Bodymass"][0])
    assert _group(out, "MANUFACTURER")["SOFTWARE"] == ["arms-animation"]
    assert _group(PIG, "MANUFACTURER")["SOFTWARE"] != ["arms-animation"]
    assert _group(out, "ANALYSIS") == {} and _group(PIG, "ANALYSIS")
    assert _group(pig_fits["outputs"], "ANALYSIS") == _group(PIG, "ANALYSIS")
    assert _group(pig_fits["none"], "SUBJECTS") == {}
    assert btk_warnings(out) == [] and btk_warnings(pig_fits["outputs"]) == []
