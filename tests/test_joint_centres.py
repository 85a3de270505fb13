"""The joint-centre rules against their defining properties and their papers' numbers."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from arms_animation.core import joint_centres as jc
from arms_animation.core.vectors import mean_point, unit

coords = st.floats(-2.0, 2.0, allow_nan=False, width=64)
point = arrays(np.float64, 3, elements=coords)


def _rotation(seed: int) -> np.ndarray:
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))


@settings(max_examples=200)
@given(point, point, point, st.floats(0.01, 0.2))
def test_chord_point_is_delta_from_the_marker_at_a_right_angle_in_the_plane(a, b, c, delta):
    d = np.linalg.norm(b - c)
    normal = np.cross(a - c, b - c)
    if d < 3 * delta or np.linalg.norm(normal) < 1e-3 * max(1.0, d * np.linalg.norm(a - c)):
        return
    for signed in (delta, -delta):
        j = jc.chord(a, b, c, signed)
        assert np.linalg.norm(j - c) == pytest.approx(delta, abs=1e-9)
        assert np.dot(j - c, j - b) == pytest.approx(0.0, abs=1e-9)
        assert np.dot(j - c, unit(normal)) == pytest.approx(0.0, abs=1e-9)
    # The sign of delta picks the side of the line b-c: the two answers mirror each other.
    plus, minus = jc.chord(a, b, c, delta), jc.chord(a, b, c, -delta)
    assert np.dot(np.cross(b - c, plus - c), normal) * np.dot(np.cross(b - c, minus - c),
                                                              normal) < 0


def test_chord_is_nan_where_no_point_exists_and_where_a_marker_is_missing():
    a, b, c = np.array([0.0, 1, 0]), np.array([0.0, 0, 0.05]), np.zeros(3)
    assert np.isnan(jc.chord(a, b, c, 0.1)).all()          # delta beyond |b - c|
    frames = np.stack([c, [np.nan] * 3])
    out = jc.chord(np.stack([a, a]), np.stack([b * 10, b * 10]), frames, 0.1)
    assert np.isfinite(out[0]).all() and np.isnan(out[1]).all()


def _pelvis(rotation=None, shift=None, half_width=0.1, depth=0.15):
    """ASIS and sacrum markers of a pelvis whose Plug-in Gait frame is ``rotation`` at ``shift``."""
    rotation = np.eye(3) if rotation is None else rotation
    shift = np.zeros(3) if shift is None else shift
    local = np.array([[0, half_width, 0], [0, -half_width, 0], [-depth, 0, 0]])
    return [shift + rotation @ p for p in local]


def test_davis_hip_gives_the_sample_subjects_published_offsets():
    """Davis hip: LegLength 800, ATD 54.48, r 8 mm give X, Y, Z = -38.64, +-63.18, -83.32 mm."""
    lasi, rasi, sacr = _pelvis(half_width=0.1999019928 / 2)
    options = dict(leg_length=0.8, asis_trochanter=0.05448, inter_asis=0.1999019928,
                   marker_radius=0.008)
    left = jc.davis_hip(lasi, rasi, sacr, "left", **options)
    right = jc.davis_hip(lasi, rasi, sacr, "right", **options)
    np.testing.assert_allclose(left * 1000, [-38.64, 63.18, -83.32], atol=0.01)
    np.testing.assert_allclose(right * 1000, [-38.64, -63.18, -83.32], atol=0.01)


def test_the_asis_trochanter_fallback_gives_the_dynamic_trials_measured_value():
    assert jc.davis_asis_trochanter(0.8) * 1000 == pytest.approx(54.48, abs=1e-6)


def test_harrington_hip_follows_its_regression_in_the_pelvis_frame():
    lasi, rasi, sacr = _pelvis(half_width=0.125, depth=0.15)
    left = jc.harrington_hip(lasi, rasi, sacr, "left", pelvis_width=0.25, pelvis_depth=0.15)
    right = jc.harrington_hip(lasi, rasi, sacr, "right", pelvis_width=0.25, pelvis_depth=0.15)
    # Harrington et al. 2007 (J Biomech 40:595-602), PD 150 mm, PW 250 mm, in their axes:
    # x (forward) -0.24 PD - 9.9 = -45.9 mm, y (up) -0.30 PW - 10.9 = -85.9 mm,
    # z (lateral) 0.33 PW + 7.3 = 89.8 mm; here x forward, y left, z up.
    expected = np.array([-45.9, 89.8, -85.9]) / 1000
    np.testing.assert_allclose(left, expected, atol=1e-12)
    np.testing.assert_allclose(right, expected * [1, -1, 1], atol=1e-12)


@settings(max_examples=50)
@given(st.integers(0, 10_000), point)
def test_hip_regressions_move_with_the_pelvis(seed, shift):
    rotation = _rotation(seed)
    still = _pelvis()
    moved = _pelvis(rotation, shift)
    davis = dict(leg_length=0.9, asis_trochanter=0.07, inter_asis=0.2, marker_radius=0.007)
    for side in ("left", "right"):
        np.testing.assert_allclose(jc.davis_hip(*moved, side, **davis),
                                   shift + rotation @ jc.davis_hip(*still, side, **davis),
                                   atol=1e-12)
        harrington = dict(pelvis_width=0.2, pelvis_depth=0.15)
        np.testing.assert_allclose(jc.harrington_hip(*moved, side, **harrington),
                                   shift + rotation @ jc.harrington_hip(*still, side, **harrington),
                                   atol=1e-12)


def _thorax():
    """CLAV, STRN, C7, T10 of an upright trunk facing +X (Plug-in Gait's thorax axes)."""
    return (np.array([0.05, 0, 1.40]), np.array([0.07, 0, 1.25]),
            np.array([-0.07, 0, 1.45]), np.array([-0.09, 0, 1.25]))


def test_thorax_frame_faces_forward_and_its_origin_sits_one_radius_behind_clav():
    clav, strn, c7, t10 = _thorax()
    origin, x, y, z = jc.pig_thorax(clav, strn, c7, t10, 0.008)
    np.testing.assert_allclose(np.stack([x, y, z]) @ np.stack([x, y, z]).T, np.eye(3), atol=1e-12)
    assert x[0] > 0.99 and z[2] < -0.9                  # forward; z down the trunk, as given
    np.testing.assert_allclose(origin, clav - 0.008 * x)


def test_shoulder_elbow_and_wrist_lie_their_measured_distances_from_their_markers():
    clav, strn, c7, t10 = _thorax()
    origin, x, _, _ = jc.pig_thorax(clav, strn, c7, t10, 0.008)
    for side, lateral in (("left", 1.0), ("right", -1.0)):
        sho = np.array([0.0, 0.19 * lateral, 1.42])
        sjc = jc.pig_shoulder(origin, x, sho, side, shoulder_offset=0.05, marker_radius=0.008)
        assert np.linalg.norm(sjc - sho) == pytest.approx(0.058)
        assert sjc[2] < sho[2]                            # below the acromion marker
        elb = np.array([0.02, 0.22 * lateral, 1.12])
        wra = np.array([0.22, 0.24 * lateral, 1.05])
        wrb = np.array([0.22, 0.20 * lateral, 1.05])
        ejc = jc.pig_elbow(sjc, elb, wra, wrb, side, elbow_width=0.08, marker_radius=0.008)
        assert np.linalg.norm(ejc - elb) == pytest.approx(0.048)
        assert abs(ejc[1]) < abs(elb[1])                  # medial of the lateral marker
        wjc = jc.pig_wrist(ejc, wra, wrb, side, wrist_width=0.04, marker_radius=0.008)
        wri = (wra + wrb) / 2
        assert np.linalg.norm(wjc - wri) == pytest.approx(0.028)
        assert np.dot(wjc - wri, wra - wrb) == pytest.approx(0.0, abs=1e-12)
        assert np.dot(wjc - wri, ejc - wri) == pytest.approx(0.0, abs=1e-12)


def test_rab_shoulder_is_17_percent_of_the_acromion_width_below_the_acromion():
    left, right = np.array([0.0, 0.2, 1.4]), np.array([0.0, -0.2, 1.4])
    np.testing.assert_allclose(jc.rab_shoulder(left, right, np.array([0.0, 0, 1])),
                               [0.0, 0.2, 1.4 - 0.17 * 0.4])


def test_head_mean_is_missing_in_a_frame_where_any_of_its_markers_is():
    markers = [np.array([[1.0, 0, 0], [1, 0, 0]]), np.array([[0.0, 1, 0], [np.nan] * 3]),
               np.array([[0.0, 0, 1], [0, 0, 1]]), np.array([[1.0, 1, 1], [1, 1, 1]])]
    head = mean_point(*markers)
    np.testing.assert_allclose(head[0], [0.5, 0.5, 0.5])
    assert np.isnan(head[1]).all()


def test_back_is_half_way_between_mid_asis_and_the_sacrum():
    lasi, rasi, sacr = _pelvis()
    np.testing.assert_allclose(jc.pelvis_back(lasi, rasi, sacr), [-0.075, 0, 0])


def test_thorax_forward_is_a_unit_vector_from_back_to_front():
    forward = jc.thorax_forward(np.array([[0.1, 0.0, 1.3]]), np.array([[-0.1, 0.0, 1.3]]))
    np.testing.assert_allclose(forward, [[1.0, 0, 0]])
    assert np.isnan(unit(np.zeros(3))).all()
