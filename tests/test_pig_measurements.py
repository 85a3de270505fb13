"""Subject measurements: every place a Vicon user keeps them, their precedence, their fallbacks."""

import dataclasses

import numpy as np
import pytest
from folders import SAMPLES

from arms_animation.core.c3d import read_c3d
from arms_animation.core.errors import ArmsAnimationError
from arms_animation.core.plugin_gait import (
    PigOptions,
    pig_angles,
    read_subject_file,
    recording_markers,
    subject_measurements,
)

MOTION = SAMPLES / "PiG_Motion-FlatFoot-Full.c3d"


@pytest.fixture(scope="module")
def motion():
    return read_c3d(MOTION)


def without_processing(recording, keep=()):
    """The recording with its PROCESSING group emptied but for the names in ``keep``."""
    processing = {k: v for k, v in recording.parameters["PROCESSING"].items() if k in keep}
    return dataclasses.replace(recording, parameters={**recording.parameters,
                                                      "PROCESSING": processing})


def worst_error(recording, measurements, **options) -> float:
    result = pig_angles(recording_markers(recording), measurements,
                        PigOptions(up=recording.y_screen, **options))
    worst = 0.0
    for label, ours in result.angles.items():
        theirs = recording.point(label)
        both = np.isfinite(theirs).all(-1) & np.isfinite(ours).all(-1)
        worst = max(worst, float(np.sqrt(np.mean((ours[both] - theirs[both]) ** 2, axis=0)).max()))
    assert len(result.angles) == 26
    return worst


def vsk_text(recording, *, expression_only=()) -> str:
    """A Vicon subject file holding the recording's PROCESSING values under the .vsk's names."""
    lines = ['<?xml version="1.0" encoding="UTF-8"?>', '<KinematicModel MODEL="PluginGait">',
             "<Parameters>"]
    for name, value in recording.parameters["PROCESSING"].items():
        pretty = {"L": "Left", "R": "Right"}.get(name[0], "") if name[1:2].isupper() else ""
        # PROCESSING's names are upper-cased on reading; the .vsk spells them in CamelCase
        camel = {"LEGLENGTH": "LegLength", "ASISTROCANTERDISTANCE": "AsisTrocanterDistance",
                 "KNEEWIDTH": "KneeWidth", "ANKLEWIDTH": "AnkleWidth",
                 "SHOULDEROFFSET": "ShoulderOffset", "ELBOWWIDTH": "ElbowWidth",
                 "WRISTWIDTH": "WristWidth", "HANDTHICKNESS": "HandThickness",
                 "STATICPLANTFLEX": "StaticPlantFlex", "STATICROTOFF": "StaticRotOff"}
        base = name[1:] if pretty else name
        spelled = pretty + camel.get(base, base.title())
        if spelled in expression_only:
            lines.append(f'<StaticParameter NAME="{spelled}" EXPRESSION="$LeftLegLength*0.1"/>')
        else:
            lines.append(f'<StaticParameter NAME="{spelled}" VALUE="{float(value[0])!r}"/>')
    lines += ["</Parameters>", "</KinematicModel>"]
    return "\n".join(lines)


def test_processing_alone_reproduces_nexus_and_says_where_each_value_came_from(motion):
    m = subject_measurements(motion)
    assert m.warnings == ()
    assert m.left.leg_length.value == pytest.approx(0.8)
    assert m.left.leg_length.source == "PROCESSING"
    assert m.right.static_rot_off.nexus_value == pytest.approx(-0.0163829)
    assert m.marker_diameter.nexus_value == pytest.approx(16.0, abs=1e-3)
    assert "TRXO" in m.marker_diameter.source
    assert worst_error(motion, m) < 0.001


def test_a_subject_file_stands_in_for_processing(motion, tmp_path):
    path = tmp_path / "subject.vsk"
    path.write_text(vsk_text(motion, expression_only=("LeftAsisTrocanterDistance",)))
    subject = read_subject_file(path)
    assert subject.values["LLegLength"] == 800.0 and "LAsisTrocanterDistance" not in subject.values
    bare = without_processing(motion)
    m = subject_measurements(bare, subject_file=subject)
    assert m.left.knee_width.source == f"subject file {path}"
    # the parameter held only as an EXPRESSION is absent: Davis's fallback, one warning, its value
    assert m.left.asis_trochanter.source.startswith("fallback")
    assert m.left.asis_trochanter.nexus_value == pytest.approx(54.48)
    [warning] = m.warnings
    assert "LAsisTrocanterDistance" in warning and "54.48 mm" in warning
    assert worst_error(bare, m) < 0.001


def test_precedence_explicit_then_static_then_subject_file_then_processing(motion, tmp_path):
    from arms_animation.core.plugin_gait.static import StaticOffsets

    path = tmp_path / "subject.vsk"
    path.write_text('<KinematicModel><StaticParameter NAME="LeftKneeWidth" VALUE="111"/>'
                    '<StaticParameter NAME="RightKneeWidth" VALUE="112"/>'
                    '<StaticParameter NAME="LeftStaticPlantFlex" VALUE="0.5"/>'
                    '<StaticParameter NAME="HeadOffset" VALUE="0.1"/></KinematicModel>')
    static = StaticOffsets("static.c3d", 0.2, 0.01, 0.3, -0.02, 0.25, True)
    m = subject_measurements(motion, explicit={"LeftKneeWidth": 120, "HeadOffset": 0.0},
                             subject_file=read_subject_file(path), static=static)
    assert (m.left.knee_width.nexus_value, m.left.knee_width.source) == (120.0, "explicit values")
    assert m.right.knee_width.nexus_value == 112.0  # the subject file over PROCESSING's 105
    assert m.right.knee_width.source.startswith("subject file")
    assert (m.left.static_plant_flex.value, m.left.static_plant_flex.source) == (
        0.2, "static trial static.c3d")  # the static trial over the subject file's 0.5
    assert (m.head_offset.value, m.head_offset.source) == (0.0, "explicit values")
    assert m.left.ankle_width.source == "PROCESSING"


def test_every_fallback_is_one_warning_naming_the_measurement_and_the_value(motion):
    keep = ("LLEGLENGTH", "RLEGLENGTH", "LKNEEWIDTH", "RKNEEWIDTH", "LANKLEWIDTH",
            "RANKLEWIDTH", "LSHOULDEROFFSET", "RSHOULDEROFFSET", "LELBOWWIDTH", "RELBOWWIDTH",
            "LWRISTWIDTH", "RWRISTWIDTH", "LHANDTHICKNESS", "RHANDTHICKNESS")
    m = subject_measurements(without_processing(motion, keep))
    said = {w.split(" ")[0]: w for w in m.warnings}
    assert set(said) == {"InterAsisDistance", "LAsisTrocanterDistance", "RAsisTrocanterDistance",
                         "LStaticPlantFlex", "LStaticRotOff", "RStaticPlantFlex",
                         "RStaticRotOff", "HeadOffset"}
    asis = np.linalg.norm(np.nanmean(motion.point("LASI"), 0) - np.nanmean(motion.point("RASI"), 0))
    assert f"{asis * 1000:.2f} mm" in said["InterAsisDistance"]
    assert "0 rad" in said["HeadOffset"]


def test_a_measurement_without_fallback_leaves_out_what_needs_it(motion):
    m = subject_measurements(motion, explicit={})
    bare = subject_measurements(without_processing(motion, ("LLEGLENGTH", "RLEGLENGTH")))
    result = pig_angles(recording_markers(motion), bare)
    assert "LKneeAngles" in result.left_out and "LKneeWidth" in result.left_out["LKneeAngles"]
    assert "LPelvisAngles" in result.angles and m.left.knee_width.value == pytest.approx(0.105)
    assert any("LKneeWidth" in w and "left out" in w for w in result.warnings)


@pytest.mark.parametrize("text, said", [
    ("this is not XML <", "not XML"),
    ("<KinematicModel><Marker NAME='LASI'/></KinematicModel>", "no StaticParameter"),
    ("<KinematicModel><StaticParameter NAME='LeftLegLength' VALUE='long'/></KinematicModel>",
     "not a number"),
])
def test_a_bad_subject_file_is_one_clear_line(tmp_path, text, said):
    path = tmp_path / "bad.vsk"
    path.write_text(text)
    with pytest.raises(ArmsAnimationError, match=said) as caught:
        read_subject_file(path)
    assert "\n" not in str(caught.value) and str(path) in str(caught.value)


@pytest.mark.parametrize("value", [0.0, -3.0])
def test_a_length_of_zero_or_less_is_refused(motion, tmp_path, value):
    with pytest.raises(ArmsAnimationError, match="LKneeWidth is .* more than 0"):
        subject_measurements(motion, explicit={"LKneeWidth": value})
    path = tmp_path / "s.vsk"
    path.write_text(f'<K><StaticParameter NAME="RightLegLength" VALUE="{value}"/></K>')
    with pytest.raises(ArmsAnimationError, match=f"subject file {path}: RLegLength"):
        subject_measurements(motion, subject_file=read_subject_file(path))


def test_an_unknown_measurement_name_is_refused(motion):
    with pytest.raises(ArmsAnimationError, match="'LKneeWidht' is not one of"):
        subject_measurements(motion, explicit={"LKneeWidht": 100})


def test_a_mapping_files_subject_table_gives_explicit_values(motion, tmp_path):
    from arms_animation.core.plugin_gait.subject_file import mapping_subject

    path = tmp_path / "lab.toml"
    path.write_text('name = "lab"\n[nodes]\nback = "SACR"\n[subject]\nLeftKneeWidth = 101.5\n'
                    "RKneeWidth = 102\n")
    table = mapping_subject(path)
    assert table == {"LKneeWidth": 101.5, "RKneeWidth": 102.0}
    m = subject_measurements(motion, explicit=table)
    assert m.left.knee_width.nexus_value == pytest.approx(101.5)
    path.write_text('[subject]\nLKneeWidth = "wide"\n')
    with pytest.raises(ArmsAnimationError, match="subject.LKneeWidth = 'wide' is not a number"):
        mapping_subject(path)
