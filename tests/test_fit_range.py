"""The fit's out-of-range report: round-off is no violation, and its figures agree with it."""

import json
import re
import subprocess
import sys

import pytest
from folders import SAMPLES


def run(*args):
    return subprocess.run([sys.executable, "-m", "arms_animation", *map(str, args)],
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("motion", ["lifting", "bending"])
def test_a_fit_of_a_file_generate_wrote_reports_nothing_out_of_range(tmp_path, motion):
    assert run("generate", motion, "-o", tmp_path / "g.c3d").returncode == 0
    result = run("fit", tmp_path / "g.c3d", "-o", tmp_path / "f.c3d", "--report",
                 tmp_path / "f.json")
    assert result.returncode == 0, result.stderr
    assert "out of range" not in result.stdout
    assert json.loads((tmp_path / "f.json").read_text())["out_of_range"] == {}


def test_every_reported_violation_reads_as_one(tmp_path):
    gait = SAMPLES / "Gait.c3d"
    result = run("fit", gait, "-o", tmp_path / "f.c3d")
    assert result.returncode == 0, result.stderr
    lines = [line for line in result.stdout.splitlines() if line.startswith("out of range")]
    pairs = [re.search(r"(\d+\.\d+) deg exceeds (\d+(?:\.\d+)?)", line) for line in lines]
    assert [m for m in pairs if m] and all(float(m[1]) > float(m[2]) for m in pairs if m), lines
    assert not [line for line in lines if re.search(r" 0\.0 deg", line)]


def test_the_table_says_what_was_filled_filtered_and_clamped(tmp_path):
    assert run("generate", "lifting", "-o", tmp_path / "g.c3d").returncode == 0
    result = run("fit", tmp_path / "g.c3d", "-o", tmp_path / "f.c3d", "--fill-gaps", "3",
                 "--lowpass", "6")
    assert result.returncode == 0, result.stderr
    assert "gaps of up to 3 frames filled: 0 samples" in result.stdout
    assert "low-pass 6 Hz" in result.stdout
    gait = SAMPLES / "Gait.c3d"
    for clamp, said in (((), False), (("--clamp",), True)):
        out = run("fit", gait, "-o", tmp_path / "f.c3d", *clamp).stdout.splitlines()
        lines = [line for line in out if line.startswith("out of range")]
        assert lines and all(("clamped" in line) == said for line in lines)
