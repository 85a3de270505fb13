"""The quaternion algebra, property-based: what the paper's equations promise."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from arms_animation.core import quaternion as quat

finite = st.floats(-10, 10, allow_nan=False, allow_infinity=False)
vectors = arrays(float, 3, elements=finite)
raw = arrays(float, 4, elements=st.floats(-1, 1, allow_nan=False)).filter(
    lambda q: np.linalg.norm(q) > 0.1
)
units = raw.map(quat.normalize)
fractions = st.floats(0, 1)


@given(units, vectors)
def test_rotation_preserves_length(q, v):
    assert np.isclose(np.linalg.norm(quat.rotate(q, v)), np.linalg.norm(v), atol=1e-9)


@given(units, units, vectors)
def test_composition_is_the_product(p, q, v):  # eq. 3 and 7
    assert np.allclose(quat.rotate(quat.multiply(p, q), v),
                       quat.rotate(p, quat.rotate(q, v)), atol=1e-9)


@given(units, vectors)
def test_inverse_undoes_rotation(q, v):  # eq. 4 and 8
    assert np.allclose(quat.rotate(quat.inverse(q), quat.rotate(q, v)), v, atol=1e-9)


@given(raw, vectors)
def test_rotation_matches_the_papers_sandwich_product(q, v):  # eq. 2: q [0, v] q^-1
    unit = quat.normalize(q)
    pure = np.concatenate(([0.0], v))
    sandwich = quat.multiply(quat.multiply(q, pure), quat.inverse(q))
    assert np.allclose(sandwich[0], 0.0, atol=1e-9)
    assert np.allclose(sandwich[1:], quat.rotate(unit, v), atol=1e-9)


@given(units, vectors)
def test_q_and_minus_q_rotate_alike(q, v):
    assert np.allclose(quat.rotate(q, v), quat.rotate(-q, v), atol=1e-9)


@given(units, units)
def test_slerp_hits_both_ends(q0, q1):
    start, end = quat.slerp(q0, q1, 0.0), quat.slerp(q0, q1, 1.0)
    assert np.allclose(start, q0, atol=1e-9)
    assert np.allclose(end, q1, atol=1e-9) or np.allclose(end, -q1, atol=1e-9)


@given(units, units, fractions)
def test_slerp_keeps_unit_norm(q0, q1, t):
    assert np.isclose(quat.norm(quat.slerp(q0, q1, t)), 1.0, atol=1e-12)


def _angle_between(p, q):
    return 2.0 * np.arccos(np.clip(np.abs(quat.dot(p, q)), 0.0, 1.0))


@settings(max_examples=200)
@given(units, units)
def test_slerp_has_constant_angular_speed(q0, q1):
    t = np.linspace(0.0, 1.0, 11)
    path = quat.slerp(q0, q1, t)
    steps = _angle_between(path[1:], path[:-1])
    total = _angle_between(q0, q1)
    assert np.allclose(steps, total / 10, atol=1e-6)


@given(units, units, fractions)
def test_slerp_takes_the_shorter_arc(q0, q1, t):
    """Every point lies within the rotation angle between the ends: never the long way."""
    total = _angle_between(q0, q1)
    q = quat.slerp(q0, q1, t)
    assert np.isclose(_angle_between(q0, q), t * total, atol=1e-6)


def test_slerp_flips_the_far_hemisphere():
    q0 = quat.identity()
    q1 = -quat.from_axis_angle([1, 0, 0], np.radians(90))  # same rotation, negated
    half = quat.slerp(q0, q1, 0.5)
    assert np.isclose(np.degrees(2 * np.arccos(abs(half[0]))), 45.0)


def test_slerp_near_parallel_is_stable():
    q0 = quat.identity()
    q1 = quat.from_axis_angle([0, 0, 1], 1e-12)
    q = quat.slerp(q0, q1, np.linspace(0, 1, 5))
    assert np.all(np.isfinite(q))
    assert np.allclose(quat.norm(q), 1.0)


@given(units)
def test_matrix_round_trip(q):
    back = quat.from_matrix(quat.to_matrix(q))
    assert np.allclose(back, q, atol=1e-9) or np.allclose(back, -q, atol=1e-9)


@given(units, vectors)
def test_matrix_rotates_like_the_quaternion(q, v):
    assert np.allclose(quat.to_matrix(q) @ v, quat.rotate(q, v), atol=1e-9)


@given(vectors.filter(lambda v: np.linalg.norm(v) > 1e-3), st.floats(0, np.pi))
def test_axis_angle_round_trip(axis, angle):
    axis_back, angle_back = quat.to_axis_angle(quat.from_axis_angle(axis, angle))
    assert np.isclose(angle_back, angle, atol=1e-7)
    if angle > 1e-6:
        assert np.allclose(axis_back, axis / np.linalg.norm(axis), atol=1e-6)


def test_axis_angle_is_the_papers_equation_5():
    q = quat.from_axis_angle([1, 0, 0], np.radians(135))
    assert np.allclose(q, [np.cos(np.radians(67.5)), np.sin(np.radians(67.5)), 0, 0])


def test_functions_broadcast_over_frames_and_joints():
    rng = np.random.default_rng(1)
    q = quat.normalize(rng.normal(size=(7, 15, 4)))
    v = rng.normal(size=(7, 15, 3))
    one_by_one = np.array([[quat.rotate(q[i, j], v[i, j]) for j in range(15)] for i in range(7)])
    assert np.allclose(quat.rotate(q, v), one_by_one)
    assert quat.slerp(q[0], q[1], np.full(15, 0.3)).shape == (15, 4)


@given(arrays(float, (6, 4), elements=st.floats(-1, 1)).filter(
    lambda a: np.all(np.linalg.norm(a, axis=1) > 0.1)))
def test_same_hemisphere_keeps_rotations_and_continuity(q):
    q = quat.normalize(q)
    fixed = quat.same_hemisphere(q)
    assert np.all(np.sum(fixed[1:] * fixed[:-1], axis=-1) >= 0)
    assert np.allclose(np.abs(fixed), np.abs(q))


def test_long_slerp_treats_every_row_alone():
    """However long the input (the code may cut it into blocks), row i depends on row i only."""
    rng = np.random.default_rng(5)
    n = 100_003
    q0, q1 = quat.normalize(rng.normal(size=(n, 4))), quat.normalize(rng.normal(size=(n, 4)))
    t = rng.random(n)
    long = quat.slerp(q0, q1, t)
    for i in (0, 1, 16383, 16384, 50_000, n - 1):
        assert np.allclose(long[i], quat.slerp(q0[i], q1[i], t[i]), atol=1e-15), i
    one_start = quat.slerp(q0[0], q1, t)  # broadcasting one start over every row
    assert np.allclose(one_start[-1], quat.slerp(q0[0], q1[-1], t[-1]), atol=1e-15)
    assert quat.slerp(q0[0], q1[0], 0.5).shape == (4,)


@given(units, units, units)
def test_product_is_associative(p, q, r):
    assert np.allclose(quat.multiply(quat.multiply(p, q), r),
                       quat.multiply(p, quat.multiply(q, r)), atol=1e-12)


@given(raw)
def test_identity_is_neutral_on_both_sides(q):
    one = quat.identity()
    assert np.allclose(quat.multiply(one, q), q, atol=1e-15)
    assert np.allclose(quat.multiply(q, one), q, atol=1e-15)


@given(raw, raw)
def test_norm_of_a_product_is_the_product_of_norms(p, q):
    assert np.isclose(quat.norm(quat.multiply(p, q)), quat.norm(p) * quat.norm(q), atol=1e-12)


def _well_conditioned(m: np.ndarray) -> bool:
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # subnormal draws
        return abs(np.linalg.det(m)) > 0.05


@settings(max_examples=200)
@given(arrays(float, (3, 3), elements=st.floats(-1, 1)).filter(_well_conditioned))
def test_from_matrix_reads_any_rotation_matrix(m):
    """Rotation matrices made without quaternions: orthonormalised (QR) random matrices."""
    rotation, upper = np.linalg.qr(m)
    rotation = rotation * np.sign(np.diag(upper))  # a unique, continuous choice of factor
    if np.linalg.det(rotation) < 0:
        rotation[:, 0] = -rotation[:, 0]
    q = quat.from_matrix(rotation)
    assert np.isclose(quat.norm(q), 1.0) and q[0] >= 0
    assert np.allclose(quat.to_matrix(q), rotation, atol=1e-9)


@pytest.mark.parametrize("degrees", [0, 90, 179.9, 180])
def test_from_matrix_of_elementary_rotations(degrees):
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    about_z = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    axis, angle = quat.to_axis_angle(quat.from_matrix(about_z))
    assert np.isclose(np.degrees(angle), degrees, atol=1e-6)
    if degrees:
        assert np.allclose(np.abs(axis), [0, 0, 1], atol=1e-6)


@given(vectors.filter(lambda v: np.linalg.norm(v) > 1e-3), vectors.filter(
    lambda v: np.linalg.norm(v) > 1e-3))
def test_arc_takes_one_direction_to_the_other_the_shortest_way(a, b):
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    q = quat.arc(a, b)
    assert np.isclose(quat.norm(q), 1.0)
    assert np.allclose(quat.rotate(q, a), b, atol=1e-9)
    turned = np.degrees(quat.to_axis_angle(q)[1])
    assert np.isclose(turned, np.degrees(np.arccos(np.clip(a @ b, -1, 1))), atol=1e-5)


def test_arc_between_opposite_directions_is_a_half_turn():
    for a in np.eye(3):
        q = quat.arc(a, -a)
        assert np.allclose(quat.rotate(q, a), -a, atol=1e-12)


@given(units, units, vectors)
def test_component_form_is_the_matrix_algebra(p, q, v):
    """The component form the fast evaluator uses, held against rotation matrices."""
    product = np.array(quat.multiply_components(tuple(p), tuple(q)))
    assert np.allclose(quat.to_matrix(product), quat.to_matrix(p) @ quat.to_matrix(q), atol=1e-9)
    assert np.allclose(quat.rotate_components(tuple(q), tuple(v)), quat.to_matrix(q) @ v,
                       atol=1e-9)
    assert np.allclose(quat.multiply(p, q), product) and np.allclose(
        quat.rotate(q, v), quat.to_matrix(q) @ v, atol=1e-9)
