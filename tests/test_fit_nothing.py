"""A recording of which no frame can be fitted is refused in one line, in a batch a failed file.

Markers all at (0, 0, 0) (a system that writes its gaps as zeros) are such a file.
"""

import csv
import subprocess
import sys

import numpy as np
import pytest
from folders import snapshot

from arms_animation.core.c3d import write_c3d


def run(*args):
    return subprocess.run([sys.executable, "-m", "arms_animation", *map(str, args)],
                          capture_output=True, text=True, timeout=120)


@pytest.fixture
def zeros(tmp_path):
    path = tmp_path / "in" / "zeros.c3d"
    path.parent.mkdir()
    write_c3d(path, np.zeros((40, 15, 3)), 100.0)
    return path


def test_a_fit_of_no_frame_is_refused_in_one_line_and_writes_nothing(zeros, tmp_path):
    before = snapshot(tmp_path)
    result = run("fit", zeros, "-o", tmp_path / "f.c3d", "--report", tmp_path / "f.json")
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and result.stderr.startswith("error: ")
    assert "no frame could be fitted" in result.stderr and "one point" in result.stderr
    assert "Warning" not in result.stderr
    assert snapshot(tmp_path) == before


def test_in_a_batch_a_fit_of_no_frame_is_a_failed_file(zeros, tmp_path):
    result = run("fit", zeros, "--output-dir", tmp_path / "out")
    assert result.returncode == 1 and "Warning" not in result.stderr
    with open(tmp_path / "out" / "summary.csv", newline="") as stream:
        (row,) = csv.DictReader(stream)
    assert row["status"] == "failed" and "no frame could be fitted" in row["error"]
    assert not (tmp_path / "out" / "zeros.c3d").exists()


def test_a_refusal_keeps_the_warning_that_says_which_mapping_entry_is_wrong(tmp_path):
    recording = tmp_path / "lifting.c3d"
    assert run("generate", "lifting", "-o", recording).returncode == 0
    mapping = tmp_path / "typo.toml"
    mapping.write_text('[nodes]\nback = "BACK"\nleft_hip = "LHJCX"\nright_hip = "RHJC"\n')
    result = run("fit", recording, "-o", tmp_path / "f.c3d", "--markers", mapping)
    assert result.returncode == 2 and result.stderr.count("\n") == 1
    assert "no frame could be fitted" in result.stderr and "'LHJCX'" in result.stderr


@pytest.mark.parametrize("role", ["recording", "static", "mapping"])
def test_an_output_that_is_an_input_is_refused_and_the_input_kept(tmp_path, role):
    recording = tmp_path / "lifting.c3d"
    assert run("generate", "lifting", "-o", recording).returncode == 0
    mapping = tmp_path / "map.toml"
    mapping.write_text('[nodes]\nback = "BACK"\n')
    static = tmp_path / "static.c3d"
    static.write_bytes(recording.read_bytes())
    options = {"recording": ("-o", recording),
               "static": ("-o", static, "--static", static),
               "mapping": ("-o", tmp_path / "f.c3d", "--markers", mapping,
                           "--motion-out", mapping)}[role]
    before = snapshot(tmp_path)
    result = run("fit", recording, *options)
    assert result.returncode == 2 and "itself" in result.stderr, result.stderr
    assert snapshot(tmp_path) == before


def test_processes_without_a_batch_are_refused(tmp_path):
    recording = tmp_path / "lifting.c3d"
    assert run("generate", "lifting", "-o", recording).returncode == 0
    for options in (("--jobs", "2"), ("--scheduler", "tcp://127.0.0.1:1")):
        result = run("fit", recording, "-o", tmp_path / "f.c3d", *options)
        assert result.returncode == 2 and "only to a batch" in result.stderr
        assert not (tmp_path / "f.c3d").exists()
