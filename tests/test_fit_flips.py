"""No flips: no articulation of the fitted tree spins between two frames unless the
measured joint centres do, on the repository's recordings and through a hyperextended knee."""

from __future__ import annotations

import numpy as np
import pytest
from folders import SAMPLES

from arms_animation.core import anthropometry, model
from arms_animation.core import quaternion as quat
from arms_animation.core.c3d import read_c3d
from arms_animation.core.errors import ArmsAnimationError
from arms_animation.core.fit import fit, fit_centres
from arms_animation.core.fit_options import FitOptions
from arms_animation.core.marker_sets import JointCentres
from arms_animation.core.skeleton import INDEX, MAIN_CHILD, NODES

MAPPING = SAMPLES.parents[1] / "docs" / "examples" / "dynamic-mapping.toml"
LIMIT = 15.0  # degrees between two frames at 100 Hz


def steps(q: np.ndarray) -> np.ndarray:
    """(F - 1, ...) degrees each unit quaternion turns from one frame to the next."""
    cosine = np.abs(np.sum(q[1:] * q[:-1], axis=-1)).clip(0.0, 1.0)
    return np.degrees(2 * np.arccos(cosine))


def segment_steps(points: np.ndarray) -> np.ndarray:
    """(F - 1, 15) degrees each node's measured segment (to its main child) turns per frame;
    0 for the leaves."""
    out = np.zeros((len(points) - 1, len(NODES)))
    for node, child in MAIN_CHILD.items():
        d = points[:, INDEX[child]] - points[:, INDEX[node]]
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        out[:, INDEX[node]] = np.degrees(np.arccos(np.sum(d[1:] * d[:-1], axis=1).clip(-1, 1)))
    return out


@pytest.mark.parametrize("name, markers", [
    ("PiG_Motion-FlatFoot-Full.c3d", "auto"),
    ("Gait.c3d", "auto"),
    ("dynamic.C3D", str(MAPPING)),
    ("BTS.c3d", "auto"),
])
def test_no_articulation_turns_more_than_its_joint_centres_allow(name, markers):
    recording = read_c3d(str(SAMPLES / name))
    try:
        result = fit(recording, FitOptions(markers=markers))
    except ArmsAnimationError as error:  # a file the fit cannot read has nothing to flip
        assert "no usable marker set" in str(error)
        return
    animation = result.animation
    limit = LIMIT * 100.0 / animation.fps
    turned = steps(animation.articulations)
    allowed = np.maximum(limit, np.nan_to_num(segment_steps(result.centres.positions), nan=0.0))
    over = np.nan_to_num(turned, nan=0.0) > allowed
    where = [(NODES[n], int(f) + animation.first_frame, round(float(turned[f, n]), 1))
             for f, n in np.argwhere(over)]
    assert not where, where[:8]


def test_a_knee_straightened_past_zero_in_noise_turns_no_hip():
    """A knee swinging from 46 degrees of flexion to 4 of hyperextension, joint centres with
    2 mm of noise: the hip keeps its twist, and the knee reads as hyperextended."""
    frames = 400
    t = np.arange(frames) / 100.0
    art = quat.identity((frames, len(NODES)))
    knee = np.radians(-46.0 * (0.5 + 0.5 * np.cos(2 * np.pi * t)) + 4.0)  # +: extension
    hip = quat.multiply(quat.from_axis_angle([1, 0, 0], np.radians(25.0) * np.sin(2 * np.pi * t)),
                        quat.from_axis_angle([0, 0, 1], np.full(frames, np.radians(20.0))))
    for side in ("left", "right"):
        art[:, INDEX[f"{side}_knee"]] = quat.from_axis_angle([1, 0, 0], knee)
        art[:, INDEX[f"{side}_hip"]] = hip
    offsets = anthropometry.offsets(1.75)
    root = np.column_stack((np.linspace(0, 4, frames), np.zeros(frames), np.full(frames, 0.95)))
    measured = model.positions(art, offsets, root)
    measured += np.random.default_rng(3).normal(scale=0.002, size=measured.shape)
    centres = JointCentres(positions=measured, rules={}, approximate=frozenset(),
                           marker_set="joint-centres", forward=None, warnings=())
    fitted = fit_centres(centres, 100.0).animation.articulations
    for side in ("left", "right"):
        i, k = INDEX[f"{side}_hip"], INDEX[f"{side}_knee"]
        assert steps(fitted[:, i]).max() < LIMIT
        off = np.degrees(2 * np.arccos(np.abs(np.sum(fitted[:, i] * hip, axis=1)).clip(0, 1)))
        assert off.max() < 30.0  # never near the half turn that would make it a flexion
        extended = knee > np.radians(3.0)
        angle = np.degrees(2 * np.arctan2(fitted[extended, k, 1], fitted[extended, k, 0]))
        assert np.all(angle > 0.0) and abs(np.median(angle) - 3.7) < 1.5, angle
