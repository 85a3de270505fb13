"""Functional joint centres (SCoRE and the sphere fit) on synthetic clusters and a real trial."""

import numpy as np
import pytest
from folders import SAMPLES
from synthetic_markers import generated, on_segment

from arms_animation.core.c3d import read_c3d
from arms_animation.core.functional import (
    MIN_RANGE_DEG,
    cluster_pose,
    functional_centre,
)
from arms_animation.core.marker_sets import joint_centres
from arms_animation.core.skeleton import INDEX

# Pelvis markers near the iliac spines (model frame: x right, y forward, z up), and a
# femoral cluster on the lateral thigh, all in metres in their segment's frame.
PELVIS = [(-0.12, 0.06, 0.02), (0.12, 0.06, 0.02), (-0.05, -0.10, 0.04), (0.05, -0.10, 0.04)]
THIGH = [(-0.06, 0.06, -0.14), (-0.09, -0.05, -0.18), (-0.07, 0.05, -0.30),
         (-0.10, -0.04, -0.34)]


def clusters(tmp_path, noise=0.0, seed=1):
    places, turns, _ = generated(tmp_path)
    pelvis = on_segment(places, turns, "back", PELVIS)
    thigh = on_segment(places, turns, "left_hip", THIGH)
    if noise:
        rng = np.random.default_rng(seed)
        pelvis = pelvis + rng.normal(0, noise, pelvis.shape)
        thigh = thigh + rng.normal(0, noise, thigh.shape)
    return pelvis, thigh, places[:, INDEX["left_hip"]]


@pytest.mark.parametrize("method", ["score", "sphere"])
def test_noiseless_clusters_give_the_hip_within_2_mm(tmp_path, method):
    pelvis, thigh, truth = clusters(tmp_path)
    found = functional_centre(pelvis, thigh, method=method, name="left hip")
    assert found.enough_motion and not found.warnings
    error = np.linalg.norm(found.centre - truth, axis=1)
    assert error.max() < 0.002
    assert found.residual < 0.001


@pytest.mark.parametrize("seed", [0, 1])
def test_with_3_mm_of_marker_noise_score_stays_within_8_mm(tmp_path, seed):
    pelvis, thigh, truth = clusters(tmp_path, noise=0.003, seed=seed)
    found = functional_centre(pelvis, thigh, name="left hip")
    rms = np.sqrt(np.mean(np.sum((found.centre - truth) ** 2, axis=1)))
    assert rms < 0.008  # measured 4.8-6.5 mm over four seeds (docs/marker-sets.md)
    assert 0.004 < found.residual < 0.012  # the noise shows in the residual


def test_a_two_marker_thigh_takes_the_sphere_fit(tmp_path):
    pelvis, thigh, truth = clusters(tmp_path)
    found = functional_centre(pelvis, thigh[:, :2], method="sphere", name="left hip")
    assert found.enough_motion
    assert np.linalg.norm(found.centre - truth, axis=1).max() < 0.002
    with pytest.raises(ValueError, match="three or more"):
        functional_centre(pelvis, thigh[:, :2], method="score")


def test_frames_with_fewer_than_three_cluster_markers_are_left_out_and_counted(tmp_path):
    pelvis, thigh, truth = clusters(tmp_path)
    thigh = thigh.copy()
    thigh[40:70, 1:] = np.nan  # one marker left in 30 frames
    found = functional_centre(pelvis, thigh, name="left hip")
    assert found.frames_left_out == 30
    assert found.frames_used == len(thigh) - 30
    assert any("30 frames left out" in w for w in found.warnings)
    # those frames still have the centre, as the pelvis places it
    assert np.linalg.norm(found.centre[40:70] - truth[40:70], axis=1).max() < 0.002


def test_a_side_that_moves_too_little_is_refused_with_the_threshold(tmp_path):
    places, turns, _ = generated(tmp_path)
    pelvis = on_segment(places, turns, "back", PELVIS)
    right_thigh = on_segment(places, turns, "right_hip", [(x, y, z) for x, y, z in THIGH])
    found = functional_centre(pelvis, right_thigh, name="right hip")
    assert not found.enough_motion
    assert np.isnan(found.centre).all()
    assert f"at least {MIN_RANGE_DEG:.0f}" in found.warnings[-1]
    assert found.warnings[-1].startswith("right hip: the trial moves too little")


def test_a_hinge_leaves_the_centre_free_along_its_axis_and_is_refused(tmp_path):
    hinge = """
name = "hinge"
fps = 50
frames = 100
[joints.left_hip]
keys = [ { frame = 1, flexion = -10 }, { frame = 50, flexion = 60 }, { frame = 100, flexion = 0 } ]
"""
    places, turns, _ = generated(tmp_path, hinge)
    found = functional_centre(on_segment(places, turns, "back", PELVIS),
                              on_segment(places, turns, "left_hip", THIGH), name="left hip")
    assert found.ranges_deg[0] > 60 and found.ranges_deg[1] < 1
    assert not found.enough_motion


# --- the BTKData functional left-hip trial ----------------------------------------------

def _independent_score(pelvis, thigh):
    """SCoRE written out plainly: a Kabsch fit (SVD) per frame, then one stacked lstsq."""
    def poses(cluster):
        reference = cluster[0] - cluster[0].mean(axis=0)
        rotations, origins = [], []
        for frame in cluster:
            centroid = frame.mean(axis=0)
            u, _, vt = np.linalg.svd((frame - centroid).T @ reference)
            d = np.sign(np.linalg.det(u @ vt))
            rotations.append(u @ np.diag([1, 1, d]) @ vt)
            origins.append(centroid)
        return np.array(rotations), np.array(origins)

    rp, tp = poses(pelvis)
    rf, tf = poses(thigh)
    a = np.concatenate((rp, -rf), axis=2).reshape(-1, 6)
    b = (tf - tp).reshape(-1)
    solution = np.linalg.lstsq(a, b, rcond=None)[0]
    from_pelvis = np.einsum("fij,j->fi", rp, solution[:3]) + tp
    from_thigh = np.einsum("fij,j->fi", rf, solution[3:]) + tf
    return (from_pelvis + from_thigh) / 2


@pytest.fixture(scope="module")
def hip_trial():
    recording = read_c3d(SAMPLES / "FunctionalLHip.c3d")
    stack = lambda labels: np.stack([recording.point(x) for x in labels], axis=1)  # noqa: E731
    return (recording, stack(["LASI", "RASI", "LPSI", "RPSI"]),
            stack([f"LF0{i}" for i in range(1, 6)]))


def test_the_functional_left_hip_trial_has_a_small_residual(hip_trial):
    _, pelvis, thigh = hip_trial
    found = functional_centre(pelvis, thigh, name="left hip")
    assert found.enough_motion and found.frames_used == len(pelvis)
    assert found.residual < 0.010  # measured 5.1 mm
    assert found.ranges_deg[0] > 40 and found.ranges_deg[1] > 20


def test_the_left_hip_agrees_with_an_independent_score_within_3_mm(hip_trial):
    _, pelvis, thigh = hip_trial
    ours = functional_centre(pelvis, thigh, name="left hip").centre
    theirs = _independent_score(pelvis, thigh)
    rms = np.sqrt(np.mean(np.sum((ours - theirs) ** 2, axis=1)))
    assert rms < 0.003


def test_the_sphere_fit_lands_near_score_on_the_trial(hip_trial):
    _, pelvis, thigh = hip_trial
    score = functional_centre(pelvis, thigh).centre
    sphere = functional_centre(pelvis, thigh, method="sphere").centre
    assert np.sqrt(np.mean(np.sum((score - sphere) ** 2, axis=1))) < 0.010


def test_the_functional_hip_lies_a_few_centimetres_from_the_davis_regression(hip_trial):
    recording, pelvis, thigh = hip_trial
    davis = joint_centres(recording, "plug-in-gait").positions[:, INDEX["left_hip"]]
    functional = functional_centre(pelvis, thigh).centre
    distance = np.nanmedian(np.linalg.norm(functional - davis, axis=1))
    assert 0.005 < distance < 0.040  # stated in docs/marker-sets.md


def test_a_cluster_pose_reproduces_its_markers_with_one_missing(tmp_path):
    _, thigh, _ = clusters(tmp_path)
    gappy = thigh.copy()
    gappy[::3, 0] = np.nan
    pose = cluster_pose(gappy)
    rebuilt = pose.to_lab(pose.template[0])
    assert np.abs(rebuilt - thigh[:, 0]).max() < 1e-9
