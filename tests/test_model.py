"""The tree, the neutral pose and the two evaluators (recursive reference vs vectorised)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from arms_animation.core import anthropometry, model, skeleton
from arms_animation.core import quaternion as quat
from arms_animation.core.errors import ArmsAnimationError


def neutral(stature=1.75):
    return model.positions(quat.identity((1, 15)), anthropometry.offsets(stature))[0]


def at(points, node):
    return points[..., skeleton.INDEX[node], :]


def test_tree_is_the_papers():
    assert len(skeleton.NODES) == 15
    assert skeleton.CHILDREN["back"] == ("left_hip", "right_hip", "neck")
    assert set(skeleton.CHILDREN["neck"]) == {"head", "left_shoulder", "right_shoulder"}
    assert [n for n in skeleton.NODES if not skeleton.CHILDREN[n]] == [
        "left_ankle", "right_ankle", "head", "left_wrist", "right_wrist"]
    assert all(len(label) <= 16 for label in skeleton.LABELS)


def test_neutral_pose_follows_spec_section_3():
    p = neutral()
    h = 1.75
    assert np.allclose(at(p, "back"), 0)
    assert np.allclose(at(p, "neck")[:2], 0) and at(p, "neck")[2] > 0
    assert np.allclose(at(p, "head")[:2], 0) and at(p, "head")[2] > at(p, "neck")[2]
    for s, sign in (("left", -1), ("right", 1)):
        hip, knee, ankle = (at(p, f"{s}_{j}") for j in ("hip", "knee", "ankle"))
        assert hip[2] < 0 and np.sign(hip[0]) == sign
        assert np.isclose(abs(hip[0]), anthropometry.HIP_WIDTH * h / 2)
        assert np.allclose(knee[:2], hip[:2]) and np.allclose(ankle[:2], hip[:2])
        assert ankle[2] < knee[2] < hip[2]
        shoulder, elbow, wrist = (at(p, f"{s}_{j}") for j in ("shoulder", "elbow", "wrist"))
        assert np.isclose(shoulder[2], at(p, "neck")[2]) and np.sign(shoulder[0]) == sign
        assert np.isclose(abs(shoulder[0]), anthropometry.SHOULDER_WIDTH * h / 2)
        assert np.allclose(elbow, shoulder + anthropometry.UPPER_ARM * h * np.array([0, 1, 0]))
        assert np.allclose(wrist, elbow + anthropometry.FOREARM * h * np.array([0, 1, 0]))


def test_lengths_scale_with_stature():
    assert np.allclose(neutral(2.0), neutral(1.0) * 2.0)


@pytest.mark.parametrize("stature", [0, -1, 0.1, 3.5, float("nan"), float("inf")])
def test_implausible_stature_is_refused(stature):
    with pytest.raises(ArmsAnimationError, match="stature"):
        anthropometry.offsets(stature)


def test_articulation_moves_descendants_not_the_node():
    q = quat.identity((1, 15))
    q[0, skeleton.INDEX["left_elbow"]] = quat.from_axis_angle([1, 0, 0], np.pi / 2)
    moved = model.positions(q, anthropometry.offsets())[0]
    still = neutral()
    changed = {skeleton.NODES[i] for i in np.flatnonzero(np.any(moved != still, axis=1))}
    assert changed == {"left_wrist"}


def subject_offsets(rng):
    """A subject's own offsets: the stature's, each node moved by up to 5 cm in 3-D."""
    moved = anthropometry.offsets(rng.uniform(1.4, 2.0)) + rng.uniform(-0.05, 0.05, (15, 3))
    moved[skeleton.INDEX["back"]] = 0.0  # the root's offset is zero: the root carries it
    return moved


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.booleans())
def test_vectorised_evaluator_agrees_with_the_recursive_reference(seed, with_root):
    rng = np.random.default_rng(seed)
    frames = 20
    articulations = quat.normalize(rng.normal(size=(frames, 15, 4)))
    offsets = subject_offsets(rng)
    root = rng.normal(size=(frames, 3)) if with_root else None
    reference = model.HierarchicalModel(frames=frames, node_offsets=offsets).animate(
        articulations, root)
    fast = model.positions(articulations, offsets, root)
    assert np.max(np.abs(fast - reference)) < 1e-9


def test_vectorised_evaluator_agrees_on_long_motions():
    rng = np.random.default_rng(7)
    frames = 10_007
    articulations = quat.normalize(rng.normal(size=(frames, 15, 4)))
    root = rng.normal(size=(frames, 3))
    fast = model.positions(articulations, anthropometry.offsets(), root)
    picks = rng.choice(frames, 40, replace=False)
    reference = model.HierarchicalModel(frames=len(picks)).animate(articulations[picks],
                                                                    root[picks])
    assert np.max(np.abs(fast[picks] - reference)) < 1e-9


def test_root_translates_the_whole_tree():
    rng = np.random.default_rng(5)
    articulations = quat.normalize(rng.normal(size=(30, 15, 4)))
    root = rng.normal(size=(30, 3))
    offsets = subject_offsets(rng)
    moved = model.positions(articulations, offsets, root)
    assert np.allclose(moved - model.positions(articulations, offsets), root[:, None, :])
    assert np.allclose(moved[:, skeleton.INDEX["back"]], root)


def test_global_rotations_place_each_child():
    """A node's global rotation turns each child's offset into where the child is."""
    rng = np.random.default_rng(11)
    articulations = quat.normalize(rng.normal(size=(30, 15, 4)))
    offsets = subject_offsets(rng)
    p, turns = model.evaluate(articulations, offsets)
    for i, parent in enumerate(skeleton.PARENT_INDEX):
        if parent >= 0:
            assert np.allclose(p[:, i] - p[:, parent], quat.rotate(turns[:, parent], offsets[i]))
    assert np.allclose(turns[:, 0], articulations[:, 0])


def test_neutral_positions_of_a_subject():
    rng = np.random.default_rng(2)
    offsets = subject_offsets(rng)
    neutral_pose = model.neutral_positions(offsets)
    for i, parent in enumerate(skeleton.PARENT_INDEX):
        if parent >= 0:
            assert np.allclose(neutral_pose[i] - neutral_pose[parent], offsets[i])
    assert np.allclose(model.neutral_positions(anthropometry.offsets(1.75)), neutral())


def test_segment_lengths_survive_any_rotation():
    rng = np.random.default_rng(3)
    articulations = quat.normalize(rng.normal(size=(50, 15, 4)))
    offsets = subject_offsets(rng)
    p = model.positions(articulations, offsets, rng.normal(size=(50, 3)))
    for i, parent in enumerate(skeleton.PARENT_INDEX):
        if parent >= 0:
            lengths = np.linalg.norm(p[:, i] - p[:, parent], axis=1)
            assert np.allclose(lengths, np.linalg.norm(offsets[i]))


def test_lab_turns_are_the_evaluators_and_leave_nothing_for_the_garbage_collector():
    """The turns composed on demand are the evaluator's global rotations, and dropping the
    composer frees them at once: a cycle would keep every block's turns until the garbage
    collector ran (a long export's memory doubled so)."""
    import gc

    rng = np.random.default_rng(5)
    q = rng.normal(size=(50, len(skeleton.NODES), 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    _, turns = model.evaluate(q, np.zeros((len(skeleton.NODES), 3)))
    turn = model.lab_turns(model.component_major(q))
    for node in reversed(range(len(skeleton.NODES))):
        assert np.allclose(np.stack(turn(node), axis=-1), turns[:, node], atol=1e-12)
    gc.collect()
    gc.disable()
    try:
        composer = model.lab_turns(model.component_major(q))
        composer(len(skeleton.NODES) - 1)
        del composer
        assert gc.collect() == 0
    finally:
        gc.enable()
