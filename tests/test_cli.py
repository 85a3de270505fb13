"""The command line as a user meets it: exit codes, one-line errors, files left alone."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from folders import SAMPLES, snapshot

REPO = Path(__file__).resolve().parents[1]
GOOD = 'fps = 25\nframes = 5\n[joints.left_elbow]\nkeys = [{ frame = 1, axis = "X", angle = 10 }]\n'


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "arms_animation", *map(str, args)],
                          capture_output=True, text=True, timeout=120, cwd=cwd)


def test_generate_writes_a_c3d_file(tmp_path):
    out = tmp_path / "bending.c3d"
    result = run("generate", "bending", "--output", out)
    assert result.returncode == 0, result.stderr
    assert out.stat().st_size > 0 and "125 frames at 25 fps" in result.stdout


def test_generate_retimes_and_scales(tmp_path):
    import ezc3d

    out = tmp_path / "slow.c3d"
    result = run("generate", "lifting", "-o", out, "--fps", "50", "--stature", "1.6")
    assert result.returncode == 0, result.stderr
    c3d = ezc3d.c3d(str(out))
    assert c3d["parameters"]["POINT"]["RATE"]["value"][0] == 50
    assert c3d["data"]["points"].shape[2] == 249


def test_demo_writes_both_paper_animations_that_both_readers_read_alike(tmp_path):
    import warnings

    import c3d
    import ezc3d
    import numpy as np

    from arms_animation.core import pipeline

    result = run("demo", "--out", tmp_path / "new")
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in (tmp_path / "new").iterdir()) == ["bending.c3d", "lifting.c3d"]
    for name in ("bending", "lifting"):
        path = tmp_path / "new" / f"{name}.c3d"
        expected = pipeline.build(name).positions * 1000.0
        by_ezc3d = ezc3d.c3d(str(path))["data"]["points"][:3].transpose(2, 1, 0)
        with open(path, "rb") as handle, warnings.catch_warnings():
            warnings.simplefilter("ignore")
            by_c3d = np.array([p[:, :3] for _, p, _ in c3d.Reader(handle).read_frames()])
        assert by_ezc3d.shape == by_c3d.shape == (125, 15, 3)
        assert np.abs(by_ezc3d - expected).max() < 0.01
        assert np.abs(by_c3d - by_ezc3d).max() < 0.01


@pytest.mark.parametrize("args, message", [
    (["--out", "{tmp}/typo/new"], "its parent directory"),
    (["--out", "{tmp}/new", "--stature", "9"], "plausible stature"),
    (["--out", "{tmp}/file.txt"], "exists and is not a directory"),
])
def test_demo_refuses_a_bad_output_folder_or_stature_and_makes_none(tmp_path, args, message):
    (tmp_path / "file.txt").write_text("kept")
    before = snapshot(tmp_path)
    result = run("demo", *[a.format(tmp=tmp_path) for a in args])
    assert result.returncode == 2
    assert result.stderr.startswith("error: ") and message in result.stderr
    assert len(result.stderr.splitlines()) == 1
    assert snapshot(tmp_path) == before


def test_clamp_warns_and_writes(tmp_path):
    motion = tmp_path / "far.toml"
    motion.write_text(GOOD.replace("angle = 10", "angle = 170"))
    result = run("generate", motion, "-o", tmp_path / "far.c3d", "--clamp")
    assert result.returncode == 0, result.stderr
    assert result.stderr.startswith("warning:") and "clamped" in result.stderr


@pytest.mark.parametrize("command", [[], ["generate"], ["info"], ["demo"]])
def test_help_everywhere(command):
    result = run(*command, "--help")
    assert result.returncode == 0 and "usage:" in result.stdout


BAD_MOTIONS = {
    "not TOML": "fps = 25\nframes = [\n",
    "unknown top-level key": GOOD + "tempo = 3\n",
    "unknown joint": GOOD.replace("left_elbow", "left_thumb"),
    "key frame out of range": GOOD.replace("frame = 1", "frame = 9"),
    "keys not increasing": GOOD.replace(
        'keys = [{ frame = 1, axis = "X", angle = 10 }]',
        'keys = [{ frame = 3, axis = "X", angle = 10 }, { frame = 2, axis = "X", angle = 5 }]'),
    "zero axis": GOOD.replace('axis = "X"', "axis = [0, 0, 0]"),
    "NaN axis": GOOD.replace('axis = "X"', "axis = [nan, 1, 0]"),
    "zero quaternion": GOOD.replace('axis = "X", angle = 10', "quaternion = [0, 0, 0, 0]"),
    "NaN quaternion": GOOD.replace('axis = "X", angle = 10', "quaternion = [nan, 0, 0, 1]"),
    "angle outside the anatomical range": GOOD.replace("angle = 10", "angle = 180"),
    "elbow bent backward": GOOD.replace("angle = 10", "angle = -30"),
    "fps zero": GOOD.replace("fps = 25", "fps = 0"),
    "fps negative": GOOD.replace("fps = 25", "fps = -1"),
    "fps infinite": GOOD.replace("fps = 25", "fps = inf"),
    "frames below 2": GOOD.replace("frames = 5", "frames = 1"),
    "unknown angle name": GOOD.replace('axis = "X", angle = 10', "flexon = 10"),
    "abduction on a hinge": GOOD.replace('axis = "X", angle = 10', "abduction = 10"),
    "flexion out of range": GOOD.replace('axis = "X", angle = 10', "flexion = 150"),
    "key without a frame": GOOD.replace("frame = 1, ", ""),
    "stature zero": GOOD + "stature = 0\n",
    "stature implausible": GOOD + "stature = 12\n",
}


@pytest.fixture
def existing(tmp_path):
    """An output file that is already there: bad input must leave it byte-identical."""
    out = tmp_path / "out" / "result.c3d"
    out.parent.mkdir()
    out.write_bytes(b"precious earlier result")
    return out


def assert_refused(result, folder, before, *words):
    assert result.returncode == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    assert "Traceback" not in result.stderr
    for word in words:
        assert word in lines[0], lines[0]
    assert snapshot(folder) == before


@pytest.mark.parametrize("case", sorted(BAD_MOTIONS))
def test_bad_motion_file(case, tmp_path, existing):
    motion = tmp_path / "motion.toml"
    motion.write_text(BAD_MOTIONS[case])
    before = snapshot(tmp_path)
    assert_refused(run("generate", motion, "-o", existing), tmp_path, before, "motion.toml")


@pytest.mark.parametrize("args, word", [
    (["--fps", "0"], "--fps"),
    (["--fps", "-5"], "--fps"),
    (["--fps", "nan"], "--fps"),
    (["--fps", "inf"], "--fps"),
    (["--frames", "1"], "--frames"),
    (["--frames", "x"], "--frames"),
    (["--stature", "0"], "--stature"),
    (["--stature", "-1.7"], "--stature"),
    (["--stature", "17"], "--stature"),
])
def test_bad_option(args, word, tmp_path, existing):
    before = snapshot(tmp_path)
    assert_refused(run("generate", "bending", "-o", existing, *args), tmp_path, before, word)


def test_missing_motion_file(tmp_path, existing):
    before = snapshot(tmp_path)
    assert_refused(run("generate", tmp_path / "absent.toml", "-o", existing), tmp_path, before,
                   "absent.toml")


def test_built_in_names_in_any_case_and_a_near_miss_lists_them(tmp_path, existing):
    result = run("generate", "Bending", "-o", tmp_path / "b.c3d")
    assert result.returncode == 0, result.stderr
    before = snapshot(tmp_path)
    assert_refused(run("generate", "bend", "-o", existing), tmp_path, before,
                   "bend", "bending", "lifting")


def test_a_c3d_file_given_as_a_motion_points_at_fit(tmp_path, existing):
    recording = tmp_path / "b.c3d"
    run("generate", "bending", "-o", recording)
    before = snapshot(tmp_path)
    assert_refused(run("generate", recording, "-o", existing), tmp_path, before,
                   "C3D recording", "fit")


def test_output_directory_missing(tmp_path):
    before = snapshot(tmp_path)
    assert_refused(run("generate", "bending", "-o", tmp_path / "no" / "x.c3d"), tmp_path,
                   before, "does not exist")


def test_output_directory_not_writable(read_only_dir):
    before = snapshot(read_only_dir)
    result = run("generate", "bending", "-o", read_only_dir / "new.c3d")
    assert_refused(result, read_only_dir, before, "not writable")
    result = run("generate", "bending", "-o", read_only_dir / "result.c3d")
    assert_refused(result, read_only_dir, before)


def test_wrong_output_suffix(tmp_path):
    before = snapshot(tmp_path)
    assert_refused(run("generate", "bending", "-o", tmp_path / "x.txt"), tmp_path, before, ".c3d")


def test_unknown_command_is_one_line():
    result = run("explode")
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1


def test_info_on_our_own_file(tmp_path):
    out = tmp_path / "b.c3d"
    run("generate", "bending", "-o", out)
    result = run("info", out)
    assert result.returncode == 0 and result.stderr == "", result.stderr
    assert "frames:   125 (1..125) at 25 Hz" in result.stdout
    assert "markers: coordinate range (mm, valid samples only)" in result.stdout
    assert any(line.startswith("LWJC ") for line in result.stdout.splitlines())


def test_info_json_and_points_filter(tmp_path):
    import json

    out = tmp_path / "b.c3d"
    run("generate", "bending", "-o", out)
    result = run("info", out, "--json", "--points", "l?jc")
    assert result.returncode == 0, result.stderr
    info = json.loads(result.stdout)
    assert [p["label"] for p in info["points"]] == ["LHJC", "LKJC", "LAJC", "LSJC", "LEJC",
                                                    "LWJC"]
    assert info["frames"] == 125 and info["first_frame"] == 1 and info["rate"] == 25
    assert info["units"] == "mm" and info["analog"] == {"channels": 0, "rate": 0.0,
                                                        "labels": [], "units": []}
    wrist = info["points"][-1]
    assert wrist["type"] == "marker" and wrist["units"] == "mm" and wrist["valid"] == 125
    assert all(lo <= hi for lo, hi in zip(wrist["min"], wrist["max"], strict=True))
    assert info["warnings"] == []


def test_info_pattern_matching_nothing_is_one_line(tmp_path):
    out = tmp_path / "b.c3d"
    run("generate", "bending", "-o", out)
    before = snapshot(tmp_path)
    assert_refused(run("info", out, "--points", "nothing*"), tmp_path, before,
                   "no point label matches", "--points")


def test_info_prints_each_warning_on_stderr():
    result = run("info", SAMPLES / "quirks" / "TYPE-2.C3D")
    assert result.returncode == 0
    lines = result.stderr.strip().splitlines()
    assert lines and all(line.startswith("warning: ") for line in lines)
    assert any("undefined group" in line for line in lines)


@pytest.mark.parametrize("name", ["Empty.c3d", "badParameterOffset.c3d",
                                  "bad_parameter_section.c3d"])
def test_info_on_damaged_files(name):
    result = run("info", SAMPLES / "bad" / name)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and name in lines[0]


def test_info_on_a_missing_file(tmp_path):
    result = run("info", tmp_path / "none.c3d")
    assert result.returncode == 2 and result.stderr.startswith("error: ")


def test_generate_angles_writes_the_twelve_angle_points_after_the_centres(tmp_path):
    import ezc3d

    out = tmp_path / "bending.c3d"
    result = run("generate", "bending", "-o", out, "--angles")
    assert result.returncode == 0, result.stderr
    c3d = ezc3d.c3d(str(out))
    point = c3d["parameters"]["POINT"]
    labels = [label.strip() for label in point["LABELS"]["value"]]
    from arms_animation.core.angles import ANGLE_LABELS
    from arms_animation.core.skeleton import LABELS

    assert labels == list(LABELS) + list(ANGLE_LABELS)
    assert [a.strip() for a in point["ANGLES"]["value"]] == list(ANGLE_LABELS)
    described = [d.strip() for d in point["DESCRIPTIONS"]["value"]][len(LABELS):]
    assert described == ["from the fitted tree"] * len(ANGLE_LABELS)  # Plug-in Gait's, the tree's
    elbow = c3d["data"]["points"][:3, labels.index("LElbowAngles")]  # (xyz, frames)
    assert np.allclose(elbow[0, [0, 62, 124]], [0, 135, 0], atol=0.01)


def test_anatomical_keys_come_back_in_the_angles_at_their_key_frames(tmp_path):
    from arms_animation.core.c3d import read_c3d

    keys = {  # joint: (label, [(frame, flexion, abduction, rotation)])
        # Plug-in Gait's shoulder has flexion in the middle of its X-Y-Z: within 90 it comes back
        "right_shoulder": ("RShoulderAngles", [(1, 30, 40, -20), (20, 70, 40, 20)]),
        "left_shoulder": ("LShoulderAngles", [(5, -30, 10, 60), (15, 85, -20, 0)]),
        "right_hip": ("RHipAngles", [(1, 20, 10, 5), (20, -10, -30, -30)]),  # y: adduction
        "left_knee": ("LKneeAngles", [(1, 10, 0, 0), (20, 120, 0, 0)]),
        "right_elbow": ("RElbowAngles", [(3, 45, 0, 0), (18, 140, 0, 0)]),
        "neck": ("RSpineAngles", [(1, 20, -15, 30), (20, -10, 10, -20)]),
        "back": ("RPelvisAngles", [(1, 5, 10, 90), (20, -15, -20, -170)]),
    }
    text = "fps = 25\nframes = 20\n"
    for joint, (_, rows) in keys.items():
        hinge = joint.endswith(("elbow", "knee"))
        y_name = "adduction" if joint.endswith("hip") else "abduction"  # Plug-in Gait's y
        cells = [f"{{ frame = {f}, flexion = {x}" + ("" if hinge else f", {y_name} = {y}, "
                                                          f"rotation = {z}") + " }"
                 for f, x, y, z in rows]
        text += f"[joints.{joint}]\nkeys = [{', '.join(cells)}]\n"
    motion = tmp_path / "keys.toml"
    motion.write_text(text)
    out = tmp_path / "keys.c3d"
    result = run("generate", motion, "-o", out, "--angles")
    assert result.returncode == 0, result.stderr
    recording = read_c3d(out)
    for label, rows in keys.values():
        values = recording.point(label)
        for frame, *expected in rows:
            assert np.allclose(values[frame - 1], expected, atol=0.01), (label, frame)


@pytest.fixture
def wide(tmp_path):
    """A file of 3,000 points: its ``info --json`` (about 1 MB) outgrows any pipe buffer."""
    import numpy as np

    from arms_animation.core.c3d import write_c3d

    n = 3000
    path = tmp_path / "wide.c3d"
    write_c3d(path, np.zeros((3, n, 3)), 25, [f"P{k}" for k in range(n)], [""] * n)
    return path


def _one_line(stderr: str, code: int, returncode: int) -> None:
    lines = stderr.strip().splitlines()
    assert returncode == code and len(lines) == 1 and lines[0].startswith("error: "), stderr
    assert "Traceback" not in stderr


def _start_info(path, **kwargs):
    return subprocess.Popen([sys.executable, "-m", "arms_animation", "info", str(path),
                             "--json"], stderr=subprocess.PIPE, text=True, **kwargs)


def _into_head(producer: str) -> subprocess.CompletedProcess:
    """``PRODUCER | head -1`` under ``set -o pipefail``: the status is the producer's."""
    return subprocess.run(["bash", "-c", f"set -o pipefail; {producer} | head -1 >/dev/null"],
                          capture_output=True, text=True, timeout=60)


def test_info_into_head_ends_quietly_as_cat_does(wide, tmp_path):
    """``info X | head -1``: head goes away long before the output is written; no error."""
    import shlex

    ours = _into_head(f"{shlex.quote(sys.executable)} -m arms_animation info "
                      f"{shlex.quote(str(wide))} --json")
    text = tmp_path / "as-long.json"
    text.write_text("x\n" * 600_000)  # as long as the JSON: more than any pipe holds
    cat = _into_head(f"cat {shlex.quote(str(text))}")
    assert ours.stderr == "" and cat.stderr == ""
    assert cat.returncode == 141  # bash's 128 + SIGPIPE
    assert ours.returncode == cat.returncode


def test_info_onto_a_full_disk_is_one_line_exit_1(wide):
    if not Path("/dev/full").exists():
        pytest.skip("no /dev/full here")
    with open("/dev/full", "w") as full:
        proc = _start_info(wide, stdout=full)
        _, err = proc.communicate(timeout=60)
    _one_line(err, 1, proc.returncode)
    assert "could not write" in err


def test_info_interrupted_is_one_line_exit_130(wide):
    import signal

    proc = _start_info(wide, stdout=subprocess.PIPE)
    proc.stdout.read(10)  # it is writing; the pipe fills and it blocks there
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    _one_line(err, 130, proc.returncode)


def test_version_is_the_manifests_and_the_packages():
    import tomllib

    manifest = tomllib.loads((REPO / "blender_manifest.toml").read_text())["version"]
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["version"]
    result = run("--version")
    assert result.returncode == 0
    assert result.stdout.split() == ["arms-animation", manifest]
    assert project == manifest


def test_a_count_of_one_reads_in_the_singular():
    from arms_animation.core.counts import counted

    assert [counted(n, "frame") for n in (0, 1, 2)] == ["0 frames", "1 frame", "2 frames"]


def test_a_command_built_alone_has_the_options_it_has_among_all():
    """The command line builds only the command named; its options must not depend on that."""
    from arms_animation.cli import COMMANDS, chosen, parser

    def options(top, name):
        return top._subparsers._group_actions[0].choices[name].format_help()

    every = parser()
    for name in COMMANDS:
        assert chosen([name, "FILE", "--flag"]) == name
        assert options(parser(name), name) == options(every, name)
    assert chosen(["--help"]) is None and chosen(["inof", "x.c3d"]) is None
