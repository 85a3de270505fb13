"""Marker sets on real recordings: the rule each joint centre gets, and what it gives."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from folders import SAMPLES

from arms_animation.core import joint_centres as jc
from arms_animation.core.c3d import Recording, read_c3d, write_c3d
from arms_animation.core.errors import ArmsAnimationError
from arms_animation.core.marker_sets import MARKER_SETS, joint_centres
from arms_animation.core.pipeline import build
from arms_animation.core.skeleton import INDEX, LABELS, NODES
from arms_animation.core.vectors import midpoint

REPO = Path(__file__).resolve().parents[1]
MAPPING = REPO / "docs" / "examples" / "dynamic-mapping.toml"
LIMBS = [n for n in NODES if n not in ("back", "neck", "head")]
# Plug-in Gait's own outputs for each limb joint centre.
OUTPUTS = {"hip": "FEP", "knee": "FEO", "ankle": "TIO", "shoulder": "CLO", "elbow": "HUO",
           "wrist": "RAO"}


def _sample(name: str) -> Recording:
    path = SAMPLES / name
    return read_c3d(path)


@pytest.fixture(scope="module")
def pig():
    return _sample("PiG_Motion-FlatFoot-Full.c3d")


def _output(recording: Recording, node: str) -> np.ndarray:
    side, joint = node.split("_")
    return recording.point(side[0].upper() + OUTPUTS[joint])


def _without(recording: Recording, drop) -> Recording:
    """The recording without the points whose label ``drop`` says so."""
    keep = [i for i, label in enumerate(recording.labels) if not drop(label)]
    return dataclasses.replace(
        recording, labels=tuple(recording.labels[i] for i in keep),
        descriptions=tuple(recording.descriptions[i] for i in keep),
        types=tuple(recording.types[i] for i in keep),
        units=tuple(recording.units[i] for i in keep),
        base_labels=tuple(recording.base_labels[i] for i in keep),
        points=recording.points[:, keep], residuals=recording.residuals[:, keep])


def _markers_only(recording: Recording) -> Recording:
    """Plug-in Gait's skin markers alone, and TRXO (the marker radius): no LFEP, LFEO ..."""
    skin = set("LFHD RFHD LBHD RBHD C7 T10 CLAV STRN RBAK LASI RASI LPSI RPSI TRXO".split())
    for s in "LR":
        skin |= {s + m for m in "SHO ELB WRA WRB FIN THI KNE TIB ANK HEE TOE".split()}
    return _without(recording, lambda label: label not in skin)


def _with_processing(recording: Recording, **values) -> Recording:
    processing = dict(recording.parameters.get("PROCESSING", {}))
    for name, value in values.items():
        if value is None:
            processing.pop(name.upper(), None)
        else:
            processing[name.upper()] = np.array([float(value)])
    return dataclasses.replace(recording, parameters={**recording.parameters,
                                                      "PROCESSING": processing})


def _distance_mm(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.linalg.norm(a - b, axis=-1) * 1000


def test_plug_in_gait_from_markers_reproduces_the_files_own_outputs_in_every_frame(pig):
    centres = joint_centres(_markers_only(pig), "plug-in-gait")
    assert centres.marker_set == "plug-in-gait"
    for node in LIMBS:
        error = _distance_mm(centres.positions[:, INDEX[node]], _output(pig, node))
        assert np.isfinite(error).all(), node
        assert error.max() < 0.01, (node, error.max())   # 1 mm is the target; it is exact
    assert centres.rules["left_knee"] == "Plug-in Gait chord (LTHI, LHJC, LKNE)"
    assert not centres.approximate


def test_davis_hip_lies_at_the_sample_subjects_offsets_in_the_pelvis_frame(pig):
    centres = joint_centres(_markers_only(pig), "plug-in-gait")
    sacrum = midpoint(pig.point("LPSI"), pig.point("RPSI"))
    origin, x, y, z = jc.pig_pelvis_frame(pig.point("LASI"), pig.point("RASI"), sacrum)
    for node, lateral in (("left_hip", 63.18), ("right_hip", -63.18)):
        d = centres.positions[:, INDEX[node]] - origin
        local = np.stack([np.sum(d * axis, axis=-1) for axis in (x, y, z)], axis=-1) * 1000
        np.testing.assert_allclose(local, np.broadcast_to([-38.64, lateral, -83.32], local.shape),
                                   atol=0.01)


def test_auto_prefers_the_files_model_outputs_and_names_them(pig):
    centres = joint_centres(pig)
    assert centres.marker_set == "pig-outputs"
    for node in LIMBS:
        np.testing.assert_array_equal(centres.positions[:, INDEX[node]], _output(pig, node))
    assert centres.rules["left_hip"] == "Plug-in Gait output LFEP"
    assert "PELO" not in centres.rules["back"]


def test_midline_nodes_follow_the_spec(pig):
    centres = joint_centres(pig)
    p = centres.positions
    mid_asis = midpoint(pig.point("LASI"), pig.point("RASI"))
    mid_psis = midpoint(pig.point("LPSI"), pig.point("RPSI"))
    np.testing.assert_allclose(p[:, INDEX["back"]], (mid_asis + mid_psis) / 2)
    np.testing.assert_allclose(p[:, INDEX["neck"]],
                               (p[:, INDEX["left_shoulder"]] + p[:, INDEX["right_shoulder"]]) / 2)
    heads = np.stack([pig.point(m) for m in ("LFHD", "RFHD", "LBHD", "RBHD")])
    all_four = np.isfinite(heads).all(axis=(0, 2))
    assert 0 < all_four.sum() < pig.frames               # the head drops out in some frames
    np.testing.assert_allclose(p[all_four, INDEX["head"]], heads[:, all_four].mean(axis=0))
    assert np.isnan(p[~all_four, INDEX["head"]]).all()


def test_forward_points_from_the_back_of_the_thorax_to_its_front(pig):
    forward = joint_centres(pig).forward
    assert forward.shape == (pig.frames, 3)
    ok = np.isfinite(forward).all(axis=1)
    assert ok.mean() > 0.9
    np.testing.assert_allclose(np.linalg.norm(forward[ok], axis=1), 1.0)
    assert (np.sum(forward[ok] * (pig.point("CLAV") - pig.point("C7"))[ok], axis=1) > 0).all()
    no_thorax = _without(pig, lambda label: label in ("C7", "T10", "CLAV", "STRN"))
    assert joint_centres(no_thorax).forward is None


def test_gait_legs_come_from_medial_lateral_midpoints_and_its_arms_from_single_markers():
    gait = _sample("Gait.c3d")
    centres = joint_centres(gait)
    assert centres.marker_set == "mixed"
    medial = {d: i for i, d in enumerate(gait.descriptions)}
    for node, lateral, inner in (("right_knee", "R.Knee", "R.Knee.Medial"),
                                 ("left_ankle", "L.Ankle", "L.Ankle.Medial")):
        expected = midpoint(gait.points[:, medial[lateral]], gait.points[:, medial[inner]])
        np.testing.assert_allclose(centres.positions[:, INDEX[node]], expected)
        assert "Medial" in centres.rules[node] and node not in centres.approximate
    for node, marker in (("right_shoulder", "RSHO"), ("left_elbow", "LELB"),
                         ("right_wrist", "RWRI")):
        np.testing.assert_array_equal(centres.positions[:, INDEX[node]], gait.point(marker))
        assert node in centres.approximate and "approximate" in centres.rules[node]
    assert "Harrington" in centres.rules["left_hip"]
    assert np.isnan(centres.positions[:, INDEX["head"]]).all()
    assert any("HEAD" in w for w in centres.warnings)
    # Gait.c3d has no PROCESSING: the Plug-in Gait rules that need it say why they were passed.
    assert any("KneeWidth" in w for w in centres.warnings)


def test_static_trial_reads_and_zeros_in_processing_count_as_not_measured():
    static = _sample("PiG_Calibration-FlatFoot-Full.c3d")
    assert joint_centres(static).marker_set == "pig-outputs"
    centres = joint_centres(static, "plug-in-gait")       # the first PROCESSING stands
    for node in LIMBS:
        error = _distance_mm(centres.positions[:, INDEX[node]], _output(static, node))
        assert np.nanmax(error) < 1.0, node
    # The second definition's zeros (what a reader keeping the last one sees):
    zeros = _with_processing(static, InterAsisDistance=0, LAsisTrocanterDistance=0,
                             RAsisTrocanterDistance=0)
    centres = joint_centres(zeros, "plug-in-gait")
    assert any("InterAsisDistance is 0" in w for w in centres.warnings)
    assert any("AsisTrocanterDistance is 0" in w and "54.48" in w for w in centres.warnings)
    for node in ("left_hip", "right_hip"):
        error = _distance_mm(centres.positions[:, INDEX[node]], _output(static, node))
        assert np.nanmax(error) < 0.1, node


def test_missing_leg_length_falls_back_to_asis_to_ankle_in_a_named_plug_in_gait_set(pig):
    bare = _with_processing(_markers_only(pig), LLegLength=None, RLegLength=0)
    centres = joint_centres(bare, "plug-in-gait")
    assert any("LegLength" in w and "median over frames" in w for w in centres.warnings)
    error = _distance_mm(centres.positions[:, INDEX["left_hip"]], _output(pig, "left_hip"))
    assert np.nanmax(error) < 30                         # a leg length estimated, not measured
    automatic = joint_centres(bare)
    assert "Harrington" in automatic.rules["left_hip"]
    error = _distance_mm(automatic.positions[:, INDEX["left_hip"]], _output(pig, "left_hip"))
    assert np.nanmax(error) < 25                         # Harrington and Davis differ by ~2 cm
    assert any("LegLength" in w for w in automatic.warnings)


def test_missing_width_moves_that_joint_to_its_next_rule(pig):
    centres = joint_centres(_with_processing(_markers_only(pig), LKneeWidth=0))
    assert centres.rules["left_knee"] == "single marker LKNE (approximate)"
    assert "Plug-in Gait chord" in centres.rules["right_knee"]
    assert any("LKneeWidth" in w for w in centres.warnings)


def test_a_tibial_torsion_is_reported_as_not_applied(pig):
    centres = joint_centres(_with_processing(pig, LTibialTorsion=15), "plug-in-gait")
    assert any("LTibialTorsion" in w and "not applied" in w for w in centres.warnings)


def test_marker_diameter_option_overrides_the_files(pig):
    markers = _markers_only(pig)
    default = joint_centres(markers, "plug-in-gait")
    larger = joint_centres(markers, "plug-in-gait", marker_diameter=0.025)
    moved = _distance_mm(larger.positions[:, INDEX["left_knee"]],
                         default.positions[:, INDEX["left_knee"]])
    assert np.nanmin(moved) > 3                           # 4.5 mm more radius, as a chord moves
    for wrong in (14.0, 0.0, -0.01):                      # millimetres by mistake, or nonsense
        with pytest.raises(ArmsAnimationError, match="marker diameter") as caught:
            joint_centres(markers, marker_diameter=wrong)
        assert caught.value.option == "marker_diameter"


def test_a_set_lacking_a_joint_leaves_that_joint_missing_and_computes_the_rest(pig):
    centres = joint_centres(_without(_markers_only(pig), lambda label: label == "LELB"))
    assert "left_elbow" not in centres.rules
    assert np.isnan(centres.positions[:, INDEX["left_elbow"]]).all()
    assert any("LEJC" in w for w in centres.warnings)
    assert np.isfinite(centres.positions[:, INDEX["right_elbow"]]).all()
    assert centres.rules["left_wrist"] == "midpoint of LWRA and LWRB (approximate)"


def test_forcing_a_set_uses_only_its_rules(pig):
    lateral = joint_centres(pig, "lateral")
    np.testing.assert_array_equal(lateral.positions[:, INDEX["left_knee"]], pig.point("LKNE"))
    assert lateral.marker_set == "lateral" and "left_knee" in lateral.approximate
    shouted = joint_centres(pig, "LATERAL")  # a set's name in capitals is the same set
    np.testing.assert_array_equal(shouted.positions, lateral.positions)
    assert shouted.marker_set == "lateral"
    midpoints = joint_centres(pig, "midpoints")    # Plug-in Gait has no medial markers
    assert np.isnan(midpoints.positions[:, INDEX["left_knee"]]).all()
    assert any("LKJC" in w for w in midpoints.warnings)


def test_subject_prefixes_are_ignored(pig):
    markers = _markers_only(pig)
    prefixed = dataclasses.replace(markers, labels=tuple(f"Subject1:{x}" for x in markers.labels))
    a = joint_centres(markers, "plug-in-gait")
    b = joint_centres(prefixed, "plug-in-gait")
    np.testing.assert_array_equal(a.positions, b.positions)


def test_with_two_subjects_one_is_used_and_the_other_named(pig):
    markers = _markers_only(pig)
    moved = markers.points + np.array([1.0, 0, 0])
    both = dataclasses.replace(
        markers, labels=tuple(f"Ann:{x}" for x in markers.labels)
        + tuple(f"Bob:{x}" for x in markers.labels[:-5]),
        descriptions=markers.descriptions * 2, types=markers.types * 2, units=markers.units * 2,
        base_labels=(), points=np.concatenate([markers.points, moved[:, :-5]], axis=1),
        residuals=np.concatenate([markers.residuals, markers.residuals[:, :-5]], axis=1))
    centres = joint_centres(both, "plug-in-gait")
    np.testing.assert_array_equal(centres.positions,
                                  joint_centres(markers, "plug-in-gait").positions)
    assert any("Ann" in w and "Bob" in w for w in centres.warnings)


def _synthetic(labels, points, descriptions=None) -> Recording:
    return Recording(
        path="synthetic.c3d", labels=tuple(labels),
        descriptions=tuple(descriptions or [""] * len(labels)),
        types=("marker",) * len(labels), units=("mm",) * len(labels), point_units="mm",
        rate=100.0, first_frame=1, points=points, residuals=np.zeros(points.shape[:2]),
        analog=np.zeros((0, 0)), analog_labels=(), analog_units=(), analog_rate=0.0,
        parameters={}, x_screen="+X", y_screen="+Z", warnings=())


def test_our_own_labels_come_back_exactly():
    positions = np.random.default_rng(1).normal(size=(20, 15, 3))
    centres = joint_centres(_synthetic(LABELS, positions))
    assert centres.marker_set == "joint-centres"
    np.testing.assert_array_equal(centres.positions, positions)
    assert centres.rules["left_knee"] == "joint centre LKJC"


def test_a_file_generate_wrote_gives_back_its_joints_within_a_hundredth_of_a_mm(tmp_path):
    animation = build("lifting")
    path = tmp_path / "lifting.c3d"
    write_c3d(path, animation.positions, animation.fps)
    centres = joint_centres(read_c3d(path))
    assert centres.marker_set == "joint-centres" and not centres.approximate
    assert _distance_mm(centres.positions, animation.positions).max() < 0.01
    assert centres.forward is None


def test_iso_landmark_names_give_midpoints_harrington_hips_and_rab_shoulders():
    """A Qualisys-style (IOR/ISB names) set placed about a pose of our own model."""
    joints = build("lifting").positions[40:45] + np.array([0.3, 0.2, 1.0])
    at = {node: joints[:, INDEX[node]] for node in NODES}
    lateral = np.array([0.04, 0.0, 0.0])
    markers = {}
    for side, s, sign in (("left", "L", -1), ("right", "R", 1)):
        for joint, (outer, inner) in {"knee": ("FLE", "FME"), "ankle": ("FAL", "TAM"),
                                      "elbow": ("HLE", "HME"), "wrist": ("RSP", "UHE")}.items():
            markers[f"{s}_{outer}"] = at[f"{side}_{joint}"] + sign * lateral
            markers[f"{s}_{inner}"] = at[f"{side}_{joint}"] - sign * lateral
        markers[f"{s}_IAS"] = at[f"{side}_hip"] + [0, 0.06, 0.08]
        markers[f"{s}_IPS"] = at[f"{side}_hip"] * [0.3, 1, 1] + [0, -0.10, 0.10]
        markers[f"{s}_SAJ"] = at[f"{side}_shoulder"] + [0, 0, 0.04]
    for name, offset in (("SNJ", [0, 0.08, 0]), ("SXS", [0, 0.10, -0.15]),
                         ("CV7", [0, -0.08, 0.03]), ("TV8", [0, -0.10, -0.15])):
        markers[name] = at["neck"] + offset
    labels = list(markers)
    recording = _synthetic(labels, np.stack([markers[k] for k in labels], axis=1))
    centres = joint_centres(recording)
    assert centres.marker_set == "midpoints"
    for node in ("left_knee", "right_ankle", "left_elbow", "right_wrist"):
        np.testing.assert_allclose(centres.positions[:, INDEX[node]], at[node], atol=1e-12)
    assert centres.rules["left_knee"] == "midpoint of L_FLE and L_FME"
    assert "Harrington" in centres.rules["right_hip"]
    assert "Rab" in centres.rules["left_shoulder"] and "left_shoulder" in centres.approximate
    # Rab: 17 % of the acromion distance below the acromion, along the thorax's vertical.
    width = np.linalg.norm(markers["L_SAJ"] - markers["R_SAJ"], axis=-1)
    drop = np.linalg.norm(markers["L_SAJ"] - centres.positions[:, INDEX["left_shoulder"]], axis=-1)
    np.testing.assert_allclose(drop, 0.17 * width)
    forward = centres.forward
    assert (np.sum(forward * (markers["SNJ"] - markers["CV7"]), axis=-1) > 0).all()


def test_a_recording_with_no_usable_marker_set_is_refused_in_one_line():
    recording = _synthetic(["FOO", "BAR"], np.zeros((5, 2, 3)))
    with pytest.raises(ArmsAnimationError) as caught:
        joint_centres(recording)
    message = str(caught.value)
    assert "\n" not in message and "synthetic.c3d" in message
    assert "LASI" in message and "FOO BAR" in message
    assert caught.value.option == "markers"


def test_unknown_set_names_are_refused():
    with pytest.raises(ArmsAnimationError, match="plug-in-gait"):
        joint_centres(_synthetic(LABELS, np.zeros((2, 15, 3))), "vicon")
    assert "auto" not in MARKER_SETS and "lateral" in MARKER_SETS


def test_the_docs_mapping_file_reads_dynamic_c3d():
    dynamic = _sample("dynamic.C3D")
    centres = joint_centres(dynamic, str(MAPPING))
    assert centres.marker_set == "dynamic (c3d.org sample 28)"
    for node, label in (("left_hip", "l hip"), ("right_knee", "r knee"),
                        ("right_ankle", "r ankle")):
        np.testing.assert_array_equal(centres.positions[:, INDEX[node]], dynamic.point(label))
    back = jc.pelvis_back(dynamic.point("l asis_2"), dynamic.point("r asis_2"),
                          dynamic.point("sacrum_2"))
    np.testing.assert_array_equal(centres.positions[:, INDEX["back"]], back)
    # A Y-up lab stays Y-up: the hips sit about 0.8 m up the lab's Y axis.
    assert 0.6 < np.nanmedian(centres.positions[:, INDEX["left_hip"], 1]) < 1.0
    # The file's shoulder markers hold no samples: the arms are reported missing.
    assert np.isnan(centres.positions[:, INDEX["left_elbow"]]).all()
    assert any("LEJC" in w for w in centres.warnings)
    assert any("'l should' has no samples" in w for w in centres.warnings)
    assert not any("LFHD" in w for w in centres.warnings)   # a default, not the mapping's


def test_bad_mapping_files_are_refused_naming_file_and_entry(tmp_path):
    recording = _synthetic(LABELS, np.zeros((2, 15, 3)))
    cases = {
        "rule.toml": ('[nodes]\nleft_knee = { rule = "spline", markers = ["a"] }\n', "spline"),
        "node.toml": ('[nodes]\nleft_toe = "a"\n', "left_toe"),
        "count.toml": ('[nodes]\nleft_knee = { rule = "midpoint", markers = ["a"] }\n',
                       "left_knee"),
        "syntax.toml": ("[nodes\n", "TOML"),
        "up.toml": ('up = "north"\n[nodes]\nleft_knee = "a"\n', "north"),
    }
    for name, (text, expected) in cases.items():
        path = tmp_path / name
        path.write_text(text)
        with pytest.raises(ArmsAnimationError, match=expected) as caught:
            joint_centres(recording, str(path))
        assert name in str(caught.value) and "\n" not in str(caught.value)


def test_a_mapping_file_with_only_up_corrects_the_vertical_and_keeps_the_automatic_set(
        tmp_path, pig):
    path = tmp_path / "lab.toml"
    path.write_text('up = "+Y"\n')
    automatic = joint_centres(pig)
    corrected = joint_centres(pig, str(path))
    assert corrected.up == "+Y" and automatic.up is None
    assert corrected.marker_set == automatic.marker_set == "pig-outputs"
    assert corrected.rules == automatic.rules
    np.testing.assert_array_equal(corrected.positions, automatic.positions)
    assert any("up = +Y is the lab's vertical" in w for w in corrected.warnings)
    empty = tmp_path / "empty.toml"
    empty.write_text('name = "nothing"\n')
    with pytest.raises(ArmsAnimationError, match=r"needs a \[nodes\] table") as refused:
        joint_centres(pig, str(empty))
    assert "empty.toml" in str(refused.value)


def test_a_mapping_file_can_chain_rules_on_its_own_joint_centres(tmp_path, pig):
    path = tmp_path / "pig-legs.toml"
    path.write_text('[nodes]\n'
                    'LHJC = "LFEP"\n'
                    'left_knee = { rule = "pig_knee", markers = ["LTHI", "@LHJC", "LKNE"] }\n')
    centres = joint_centres(pig, str(path))
    assert centres.marker_set == "pig-legs"
    error = _distance_mm(centres.positions[:, INDEX["left_knee"]], pig.point("LFEO"))
    assert error.max() < 1.0


def test_a_mapping_marker_that_is_no_label_of_the_file_is_named_with_the_nearest(tmp_path, pig):
    path = tmp_path / "typo.toml"
    path.write_text('[nodes]\nleft_hip = "LFEPP"\nright_hip = "RFEP"\n')
    centres = joint_centres(pig, str(path))
    assert np.isnan(centres.positions[:, INDEX["left_hip"]]).all()
    np.testing.assert_array_equal(centres.positions[:, INDEX["right_hip"]], pig.point("RFEP"))
    typo = [w for w in centres.warnings if "'LFEPP'" in w]
    assert len(typo) == 1 and typo[0].startswith(
        "LHJC: the mapping's marker 'LFEPP' is not a marker label of this file (nearest: LFEP, ")


@pytest.mark.parametrize("kind", ["fifo", "directory"])
def test_a_mapping_path_that_is_no_regular_file_is_refused_at_once(tmp_path, kind, pig):
    import os

    path = tmp_path / "map.toml"
    os.mkfifo(path) if kind == "fifo" else path.mkdir()
    with pytest.raises(ArmsAnimationError, match="is not a regular file") as refused:
        joint_centres(pig, str(path))
    assert refused.value.option == "markers"


def test_every_candidate_names_a_registered_set_and_rule_with_its_inputs():
    from arms_animation.core.marker_sets import CANDIDATES, MIDLINE
    from arms_animation.core.rules import RULES

    assert set(CANDIDATES) == set(NODES)
    for node, candidates in CANDIDATES.items():
        for name, rule, inputs, _ in candidates:
            assert name in MARKER_SETS or name == MIDLINE, (node, name)
            count = RULES[rule].inputs
            assert len(inputs) == count if count else len(inputs) >= 2, (node, rule)
    used = {name for candidates in CANDIDATES.values() for name, *_ in candidates}
    assert set(MARKER_SETS) <= used   # no set in the table that no joint uses


def test_the_mapping_guide_lists_every_registered_rule_with_its_inputs():
    from arms_animation.core.rules import RULES

    guide = (REPO / "docs" / "marker-sets.md").read_text(encoding="utf-8")
    for rule in RULES.values():
        rows = [line for line in guide.splitlines()
                if line.startswith("|") and f"`{rule.name}`" in line.split("|")[1]]
        assert len(rows) == 1, rule.name
        assert rule.roles in rows[0], rule.name
