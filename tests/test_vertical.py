"""Which way is up: decided once (mapping, file, trunk), carried on the fitted animation."""

import dataclasses

import numpy as np
import pytest

from arms_animation.core import vertical
from arms_animation.core.angles import clinical_angles
from arms_animation.core.c3d import read_c3d
from arms_animation.core.errors import ArmsAnimationError
from arms_animation.core.fit import fit
from arms_animation.core.skeleton import INDEX


def _standing(up_axis: int, sign: float = 1.0, frames: int = 5) -> np.ndarray:
    """Joint centres of a subject standing along lab axis ``up_axis``."""
    centres = np.full((frames, 15, 3), np.nan)
    for node, height in (("back", 1.0), ("neck", 1.5), ("left_ankle", 0.1),
                         ("right_ankle", 0.1)):
        point = np.zeros(3)
        point[up_axis] = sign * height
        centres[:, INDEX[node]] = point
    return centres


def test_the_file_is_trusted_the_mapping_overrides_and_the_trunk_fills_in():
    y_up = _standing(1)
    assert vertical.decide("+Z", None, y_up) == ("+Z", ())  # the file's word stands
    up, said = vertical.decide("+Z", "+Y", y_up)
    assert up == "+Y" and "says POINT:Y_SCREEN +Z" in said[0]
    up, said = vertical.decide(None, None, y_up)
    assert up == "+Y" and "the trunk stands in" in said[0]
    assert vertical.decide(None, None, _standing(0, -1.0))[0] == "-X"
    up, said = vertical.decide(None, None, np.full((3, 15, 3), np.nan))
    assert up == "+Z" and "assumed" in said[0]


def test_legs_only_say_up_from_the_ankles_to_the_back():
    legs = _standing(1)
    legs[:, INDEX["neck"]] = np.nan
    assert vertical.trunk_up(legs) == "+Y"


def test_screen_keeps_the_files_x_unless_it_is_the_vertical():
    assert vertical.screen("+Y", "+Z") == ("+Y", "+Z")
    assert vertical.screen(None, "+Y") == ("+X", "+Y")
    assert vertical.screen("+X", "-X") == ("+Y", "-X")
    with pytest.raises(ArmsAnimationError, match="up axis 'up'"):
        vertical.axis("up")


def test_a_y_up_recording_without_y_screen_fits_upright_with_the_same_angles(trial):
    """The same trial turned Y-up, its POINT:Y_SCREEN gone: the fit finds the vertical from
    the trunk, says so, carries it on the animation, and the clinical angles are unchanged."""
    recording = read_c3d(trial)
    x, y, z = np.moveaxis(recording.points, -1, 0)
    turned = dataclasses.replace(recording, points=np.stack((x, z, -y), axis=-1),
                                 x_screen=None, y_screen=None)
    upright, lying = fit(recording), fit(turned)
    assert upright.animation.screen == ("+X", "+Z")
    assert lying.animation.screen == ("+X", "+Y")
    assert any("the trunk stands in" in w for w in lying.warnings)
    before = clinical_angles(upright.animation.articulations, up=upright.animation.screen[1])
    after = clinical_angles(lying.animation.articulations, up=lying.animation.screen[1])
    for label in ("LPelvisAngles", "RHipAngles", "LKneeAngles", "RSpineAngles"):
        both = np.isfinite(before[label]) & np.isfinite(after[label])
        assert both.mean() > 0.9
        assert np.abs(before[label][both] - after[label][both]).max() < 1e-6, label
