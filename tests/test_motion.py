"""Motion files: the format of docs/motion-format.md, its interpolation, retiming and limits."""

import re
import textwrap

import numpy as np
import pytest

from arms_animation.core import motion, pipeline, skeleton
from arms_animation.core import quaternion as quat
from arms_animation.core.errors import ArmsAnimationError


def parse(body, head='fps = 25\nframes = 11\n'):
    return motion.parse(head + textwrap.dedent(body), "test.toml")


def elbow_angles(m, joint="left_elbow", **kw):
    q = motion.articulations(m, **kw)[0][:, skeleton.INDEX[joint]]
    return np.degrees(quat.to_axis_angle(q)[1])


def test_spec_example_is_exactly_the_papers_bending():
    spec_text = (motion.BUILTIN_DIR / "bending.toml").read_text()
    from_file = motion.articulations(motion.parse(spec_text, "spec.toml"))[0]
    p = 1 - np.abs(1 - 2 * np.arange(125) / 124)
    q135 = quat.from_axis_angle([1, 0, 0], np.radians(135))
    expected_left = quat.slerp(quat.identity(), q135, p)
    expected_right = quat.slerp(q135, quat.identity(), p)
    assert np.allclose(from_file[:, skeleton.INDEX["left_elbow"]], expected_left)
    assert np.allclose(from_file[:, skeleton.INDEX["right_elbow"]], expected_right)


def test_joints_not_listed_stay_identity():
    q = motion.articulations(motion.load("bending"))[0]
    others = [i for n, i in skeleton.INDEX.items() if n not in ("left_elbow", "right_elbow")]
    assert np.allclose(q[:, others], quat.identity((125, 13)))


def test_a_joint_holds_before_its_first_key_and_after_its_last():
    m = parse("""
        [joints.left_elbow]
        keys = [{ frame = 4, axis = "X", angle = 30 }, { frame = 8, axis = "X", angle = 90 }]
    """)
    angles = elbow_angles(m)
    assert np.allclose(angles[:4], 30) and np.allclose(angles[7:], 90)
    assert np.allclose(angles[3:8], [30, 45, 60, 75, 90])


def test_quaternion_keys_and_vector_axes_are_accepted():
    m = parse("""
        [joints.left_elbow]
        keys = [{ frame = 1, quaternion = [2, 0, 0, 0] },
                { frame = 11, axis = [3, 0, 0], angle = 100 }]
    """)
    assert np.allclose(elbow_angles(m), np.linspace(0, 100, 11))


def test_smooth_ease_starts_and_ends_slowly():
    m = parse("""
        [joints.left_elbow]
        ease = "smooth"
        keys = [{ frame = 1, axis = "X", angle = 0 }, { frame = 11, axis = "X", angle = 100 }]
    """)
    angles = elbow_angles(m)
    steps = np.diff(angles)
    assert np.isclose(angles[5], 50) and angles[-1] == pytest.approx(100)
    assert steps[0] < steps[4] and steps[-1] < steps[5]


def test_retiming_by_frames_stretches_the_keys():
    m = motion.retime(motion.load("bending"), frames=249)
    angles = elbow_angles(m)
    assert len(angles) == 249 and np.isclose(angles[124], 135) and np.isclose(angles[-1], 0)


def test_retiming_by_fps_keeps_the_duration():
    m = motion.retime(motion.load("bending"), fps=100)
    assert m.frames == 497 and m.fps == 100
    angles = elbow_angles(m)
    assert np.isclose(angles[248], 135)


def test_stature_from_the_file_is_used_unless_overridden(tmp_path):
    path = tmp_path / "tall.toml"
    path.write_text("fps = 25\nframes = 5\nstature = 2.0\n")
    assert pipeline.build(path).stature == 2.0
    assert pipeline.build(path, stature=1.5).stature == 1.5


@pytest.mark.parametrize("body, message", [
    ("[joints.left_elbow]\nkeys = [{ frame = 1, axis = 'X', angle = 180 }]",
     r"test.toml: joints.left_elbow key 1 \(frame 1\): .*flexion 180.0 deg exceeds 145"),
    ("[joints.right_elbow]\nkeys = [{ frame = 1, axis = 'X', angle = -20 }]",
     "joints.right_elbow key 1.*does not bend backward"),
    ("[joints.right_shoulder]\nkeys = [{ frame = 1, axis = 'X', angle = 180 }]",
     "joints.right_shoulder key 1.*extension"),
    ("[joints.left_knee]\nkeys = [{ frame = 1, axis = 'X', angle = 30 }]",
     "joints.left_knee key 1.*backward"),
])
def test_keys_outside_the_anatomical_range_are_refused(body, message):
    with pytest.raises(ArmsAnimationError, match=message):
        motion.articulations(parse(body))


def test_clamp_limits_out_of_range_keys_with_a_warning():
    m = parse("[joints.left_elbow]\nkeys = [{ frame = 1, axis = 'X', angle = 170 }]")
    angles = elbow_angles(m, clamp=True)
    assert np.allclose(angles, 145)
    assert "clamped" in motion.articulations(m, clamp=True)[1][0]


def test_frames_between_in_range_keys_are_checked_too():
    # arm up, then arm down a little behind: both legal, but the shorter arc
    # between them (200 degrees the other way round) swings the arm back over the top
    m = parse("""
        [joints.right_shoulder]
        keys = [{ frame = 1, axis = "X", angle = 90 }, { frame = 11, axis = "X", angle = -110 }]
    """)
    with pytest.raises(ArmsAnimationError, match="between keys 1 and 2"):
        motion.articulations(m)


@pytest.mark.parametrize("text, message", [
    ("fps = 25\nframes = 3\ncolour = 1\n", "unknown top-level key 'colour'"),
    ("frames = 3\n", "missing required key 'fps'"),
    ("fps = 0\nframes = 3\n", "fps: 0 must be a finite number > 0"),
    ("fps = -25\nframes = 3\n", "fps"),
    ("fps = nan\nframes = 3\n", "fps: nan"),
    ("fps = inf\nframes = 3\n", "fps: inf"),
    ("fps = 25\nframes = 1\n", "frames: 1 must be a whole number from 2"),
    ("fps = 25\nframes = 2.5\n", "frames: 2.5"),
    ("fps = 25\nframes = 3\nstature = 0\n", "stature"),
    ("fps = 25\nframes = 3\nstature = 9\n", "not a plausible stature"),
    ("fps = 25\nframes = 3\n[joints.left_finger]\nkeys = []\n", "unknown joint 'left_finger'"),
    ("fps = 25\nframes = 3\n[joints.neck]\nkeys = [{ frame = 4, axis = 'X', angle = 1 }]\n",
     r"joints.neck key 1: frame 4 is outside 1..3"),
    ("fps = 25\nframes = 3\n[joints.neck]\nkeys = [{ frame = 2, axis = 'X', angle = 1 },"
     " { frame = 2, axis = 'X', angle = 2 }]\n", "key 2: frame 2 is not after"),
    ("fps = 25\nframes = 3\n[joints.neck]\nkeys = [{ frame = 1, axis = [0, 0, 0], angle = 1 }]\n",
     "key 1: axis .* has zero length"),
    ("fps = 25\nframes = 3\n[joints.neck]\nkeys = [{ frame = 1, axis = [nan, 0, 0], angle = 1 }]\n",
     "key 1: axis .* is not finite"),
    ("fps = 25\nframes = 3\n[joints.neck]\nkeys = [{ frame = 1, axis = 'W', angle = 1 }]\n",
     "axis 'W'"),
    ("fps = 25\nframes = 3\n[joints.neck]\nkeys = [{ frame = 1, quaternion = [0, 0, 0, 0] }]\n",
     "quaternion .* has zero length"),
    ("fps = 25\nframes = 3\n[joints.neck]\nkeys = [{ frame = 1, quaternion = [1, nan, 0, 0] }]\n",
     "quaternion .* is not finite"),
    ("fps = 25\nframes = 3\n[joints.neck]\nkeys = [{ frame = 1, axis = 'X', angle = nan }]\n",
     "angle nan"),
    ("fps = 25\nframes = 3\n[joints.neck]\nkeys = [{ frame = 1, axis = 'X' }]\n",
     "needs axis and angle"),
    ("fps = 25\nframes = 3\n[joints.neck]\nspeed = 2\nkeys = []\n", "unknown key 'speed'"),
    ("fps = 25\nframes = 3\n[joints.neck]\nease = 'bouncy'\n"
     "keys = [{ frame = 1, axis = 'X', angle = 1 }]\n", "ease 'bouncy'"),
    ("fps = 25\nframes = 3\n[joints\n", "not valid TOML"),
])
def test_bad_motion_files_name_what_is_wrong(text, message):
    with pytest.raises(ArmsAnimationError, match=message) as caught:
        motion.parse(text, "test.toml")
    assert str(caught.value).startswith("test.toml")
    assert "\n" not in str(caught.value)


def test_a_missing_motion_file_is_named(tmp_path):
    with pytest.raises(ArmsAnimationError, match="no such motion file"):
        motion.load(tmp_path / "nope.toml")


def doc_examples():
    doc = (motion.BUILTIN_DIR.parents[1] / "docs" / "motion-format.md").read_text()
    return re.findall(r"```toml\n(.*?)```", doc, re.S)


def test_the_documented_example_loads_and_stays_in_range(tmp_path):
    path = tmp_path / "my_wave.toml"
    path.write_text(doc_examples()[0])
    animation = pipeline.build(path)
    assert (animation.name, animation.frames, animation.stature) == ("wave", 150, 1.8)
    assert animation.warnings == ()
    at = {j: animation.positions[44, skeleton.INDEX[f"right_{j}"]] for j in ("wrist", "elbow")}
    forearm = at["wrist"] - at["elbow"]
    assert forearm[2] > 0.95 * np.linalg.norm(forearm)  # the forearm points up
    from arms_animation.core.angles import clinical_angles

    shoulder = clinical_angles(animation.articulations)["RShoulderAngles"]
    assert np.allclose(shoulder[[0, 29, 99, 149]], [[0, 0, 0], [0, 80, -80], [0, 80, -80],
                                                     [0, 0, 0]], atol=0.01)


def test_the_documented_three_ways_are_one_pose():
    text = next(t for t in doc_examples() if "quaternion = [" in t and "plane =" in t)
    q = motion.articulations(motion.parse(text, "doc"))[0][:, skeleton.INDEX["right_shoulder"]]
    q = q * np.sign(q[:, :1])
    assert len(q) == 4 and np.allclose(q, q[0], atol=1e-9)


def clinical(m, label):
    from arms_animation.core.angles import clinical_angles

    return clinical_angles(motion.articulations(m)[0])[label]


def test_a_hip_key_takes_adduction_as_plug_in_gait_reads_it_or_abduction_its_negative():
    m = parse("""
        [joints.left_hip]
        keys = [{ frame = 1, adduction = 20 }, { frame = 11, abduction = 20 }]
    """)
    hip = clinical(m, "LHipAngles")
    assert np.allclose(hip[[0, 10]], [[0, 20, 0], [0, -20, 0]], atol=1e-9)
    knee_x = pipeline.build(m).positions[[0, 10], skeleton.INDEX["left_knee"], 0]
    assert knee_x[0] > knee_x[1]  # adducted toward the midline (+X), then abducted out (-X)
    with pytest.raises(ArmsAnimationError, match="abduction and adduction"):
        parse("""
            [joints.left_hip]
            keys = [{ frame = 1, adduction = 20, abduction = 5 }]
        """)
    with pytest.raises(ArmsAnimationError, match="right_shoulder has no adduction"):
        parse("""
            [joints.right_shoulder]
            keys = [{ frame = 1, adduction = 20 }]
        """)


def test_anatomical_keys_any_subset_missing_components_zero():
    m = parse("""
        [joints.right_shoulder]
        keys = [{ frame = 1 }, { frame = 6, flexion = 60, abduction = 30, rotation = -20 },
                { frame = 11, abduction = 45 }]
        [joints.left_knee]
        keys = [{ frame = 1, flexion = 0 }, { frame = 11, flexion = 90 }]
    """)
    shoulder = clinical(m, "RShoulderAngles")
    assert np.allclose(shoulder[[0, 5, 10]], [[0, 0, 0], [60, 30, -20], [0, 45, 0]], atol=0.01)
    assert np.allclose(clinical(m, "LKneeAngles")[[0, 10], 0], [0, 90], atol=0.01)


def test_anatomical_keys_are_slerped_like_every_key():
    m = parse("""
        [joints.left_hip]
        keys = [{ frame = 1, flexion = 10, abduction = 20 }, { frame = 11, rotation = 30 }]
    """)
    q = motion.articulations(m)[0][:, skeleton.INDEX["left_hip"]]
    assert np.allclose(q, quat.slerp(q[0], q[-1], np.linspace(0, 1, 11)), atol=1e-12)


def test_the_three_ways_to_write_a_key_give_one_pose():
    arm_out = [
        "{ frame = 1, abduction = 90 }",  # clinical (Cardan) angles
        "{ frame = 1, plane = 0, elevation = 90 }",  # ISB globe angles
        "{ frame = 1, axis = [-1, -1, -1], angle = 120 }",
        "{ frame = 1, quaternion = [0.5, -0.5, -0.5, -0.5] }",
    ]
    poses = [motion.articulations(parse(f"[joints.right_shoulder]\nkeys = [{key}]"))[0][0]
             for key in arm_out]
    for pose in poses[1:]:
        assert np.allclose(pose, poses[0], atol=1e-9) or np.allclose(pose, -poses[0], atol=1e-9)


def test_globe_angles_reach_overhead_where_the_cardan_angles_lock():
    m = parse("""
        [joints.left_shoulder]
        keys = [{ frame = 1, plane = 0, elevation = 170 },
                { frame = 11, plane = 90, elevation = 170 }]
    """)
    left = motion.articulations(m)[0][:, skeleton.INDEX["left_shoulder"]]
    arm = quat.rotate(left, [0, 1, 0])
    assert np.allclose(np.degrees(np.arccos(arm[:, 2])), 10, atol=1e-9)  # 10 degrees off vertical


@pytest.mark.parametrize("joint, key, message", [
    ("left_elbow", "{ frame = 1, abduction = 10 }", "left_elbow has no abduction (a hinge"),
    ("right_knee", "{ frame = 1, rotation = 10 }", "right_knee has no rotation (a hinge"),
    ("left_hip", "{ frame = 1, elevation = 10 }", "left_hip has no elevation"),
    ("neck", "{ frame = 1, flex = 10 }", "unknown field 'flex'"),
    ("left_elbow", "{ frame = 1, pronation = 10 }", "unknown field 'pronation'"),
    ("left_shoulder", "{ frame = 1, flexion = 10, plane = 0 }", "give one set"),
    ("left_shoulder", "{ frame = 1, flexion = 10, angle = 3 }", "not both"),
    ("left_shoulder", "{ frame = 1, flexion = 'ten' }", "flexion 'ten' must be a finite number"),
    ("left_shoulder", "{ flexion = 10 }", "key 1: the field 'frame' is missing"),
    ("left_elbow", "{ frame = 1, flexion = 170 }", "flexion 170.0 deg exceeds 145"),
])
def test_bad_anatomical_keys_name_file_joint_and_key(joint, key, message):
    with pytest.raises(ArmsAnimationError, match=re.escape(message)) as caught:
        motion.articulations(parse(f"[joints.{joint}]\nkeys = [{key}]"))
    assert str(caught.value).startswith(f"test.toml: joints.{joint} key 1")


def test_out_of_range_names_the_clamp_option_without_a_flag():
    with pytest.raises(ArmsAnimationError) as caught:
        motion.articulations(parse("[joints.left_elbow]\nkeys = [{ frame = 1, flexion = 170 }]"))
    assert caught.value.option == "clamp" and "--" not in str(caught.value)


def test_angles_that_look_like_radians_are_warned_about_naming_the_joint():
    m = parse("""
        [joints.right_elbow]
        keys = [{ frame = 1, axis = "X", angle = 0 }, { frame = 11, axis = "X", angle = 2.36 }]
        [joints.left_elbow]
        keys = [{ frame = 1, axis = "X", angle = 0 }, { frame = 11, axis = "X", angle = 90 }]
    """)
    warnings = motion.articulations(m)[1]
    assert len(warnings) == 1 and "joints.right_elbow" in warnings[0]
    assert "radians" in warnings[0]
    whole = parse('[joints.left_elbow]\nkeys = [{ frame = 1, axis = "X", angle = 3 }]')
    assert motion.articulations(whole)[1] == []


def test_keys_on_leaf_joints_are_warned_about_once():
    m = parse("""
        [joints.right_wrist]
        keys = [{ frame = 1, flexion = 20 }]
        [joints.head]
        keys = [{ frame = 1, flexion = 20 }]
    """)
    warnings = motion.articulations(m)[1]
    assert len(warnings) == 1
    assert "right_wrist" in warnings[0] and "head" in warnings[0] and "C3D" in warnings[0]


@pytest.mark.parametrize("name", ["bending", "Bending", "LIFTING", " lifting"])
def test_built_in_names_in_any_case(name):
    assert motion.load(name).name == name.strip().lower()


def test_an_unknown_name_lists_the_built_in_motions():
    with pytest.raises(ArmsAnimationError, match="bend: no such motion file.*bending, lifting"):
        motion.load("bend")


def test_a_c3d_recording_given_as_a_motion_points_at_fit(tmp_path):
    recording = tmp_path / "walk.dat"
    recording.write_bytes(b"\x02\x50" + bytes(range(128, 256)) * 4)
    for path in (recording, tmp_path / "walk.c3d"):
        path.write_bytes(recording.read_bytes())
        with pytest.raises(ArmsAnimationError, match="is a C3D recording.*fit"):
            motion.load(path)


def test_retiming_errors_name_the_option_not_a_flag():
    for kwargs, option in (({"fps": 0}, "fps"), ({"frames": 1}, "frames"),
                           ({"fps": 1e9}, "fps")):
        with pytest.raises(ArmsAnimationError) as caught:
            motion.retime(motion.load("bending"), **kwargs)
        assert caught.value.option == option and "--" not in str(caught.value)
    with pytest.raises(ArmsAnimationError) as caught:
        pipeline.build("bending", stature=9)
    assert caught.value.option == "stature" and "--" not in str(caught.value)
