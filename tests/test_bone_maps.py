"""Bone maps: the built-in tables, a user's map saved and read back, bad map files."""

from __future__ import annotations

import pytest

from arms_animation.core.bone_maps import (
    BUILT_IN,
    REQUIRED,
    BoneMap,
    best_map,
    bone_map,
    load,
    resolve,
    save,
)
from arms_animation.core.errors import ArmsAnimationError


def test_every_built_in_map_names_the_required_nodes_once_per_bone():
    for key, found in BUILT_IN.items():
        nodes = [node for node, _ in found.bones]
        assert set(REQUIRED) <= set(nodes), key
        assert len({bone for _, bone in found.bones}) == len(found.bones), key


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_a_saved_map_reads_back_the_same(tmp_path, suffix):
    own = BoneMap('my "rig"', tuple((node, f"{bone} \\ é") for node, bone
                                    in BUILT_IN["MPFB"].bones))
    save(own, tmp_path / f"rig{suffix}")
    assert load(tmp_path / f"rig{suffix}") == own
    assert bone_map(str(tmp_path / f"rig{suffix}")) == own


def test_built_in_maps_by_name_in_any_case():
    assert bone_map("mixamo") is BUILT_IN["MIXAMO"]


@pytest.mark.parametrize("text, match", [
    ("[bones]\nback = 'pelvis'\n", "names no bone for left_hip"),
    ("[bones]\nspine = 'pelvis'\n", "'spine' is not one of the tree's nodes"),
    ("name = 'x'\n", "needs a \\[bones\\] table"),
    ("[bones\n", "not a valid bone map file"),
])
def test_a_bad_map_file_is_refused_in_one_line_naming_it(tmp_path, text, match):
    path = tmp_path / "map.toml"
    path.write_text(text)
    with pytest.raises(ArmsAnimationError, match=match) as error:
        load(path)
    assert str(path) in str(error.value) and "\n" not in str(error.value)


def test_an_unknown_map_name_lists_the_built_in_ones():
    with pytest.raises(ArmsAnimationError, match="RIGIFY_METARIG, RIGIFY, MIXAMO, MPFB"):
        bone_map("UNREAL")


def test_mixamo_names_are_found_under_another_namespace():
    names = [bone.replace("mixamorig:", "mixamorig1:") for _, bone in BUILT_IN["MIXAMO"].bones]
    assert resolve(BUILT_IN["MIXAMO"], names)["left_hip"] == "mixamorig1:LeftUpLeg"
    assert best_map(names)[0] == "MIXAMO"
    assert best_map(["Bone", "Bone.001"]) is None
