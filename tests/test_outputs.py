"""One rule for every output: a file's folder must exist, a folder's parent must exist.

And every output is an ordinary file others may read (the umask's mode), as the C3D is.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest
from folders import snapshot


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "arms_animation", *map(str, args)],
                          capture_output=True, text=True, timeout=120, cwd=cwd)


@pytest.fixture(scope="module")
def lifting(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("recording") / "lifting.c3d"
    result = run("generate", "lifting", "-o", path)
    assert result.returncode == 0, result.stderr
    return path


def refused(result, words: str) -> None:
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and words in lines[0], lines
    assert "Traceback" not in result.stderr and ".tmp" not in result.stderr


@pytest.mark.parametrize("options, missing", [
    (("--output-dir", "{m}/b"), "{m}"),
    (("-o", "f.c3d", "--report", "{m}/f.json"), "{m}"),
    (("-o", "f.c3d", "--motion-out", "{m}/f.toml"), "{m}"),
    (("-o", "f.c3d", "--plot", "{m}/a/plots"), "{m}/a"),
    (("-o", "{m}/f.c3d"), "{m}"),
])
def test_fit_into_a_missing_folder_is_refused_and_makes_nothing(lifting, tmp_path, options,
                                                                 missing):
    m = tmp_path / "missing"
    before = snapshot(tmp_path)
    result = run("fit", lifting, *(o.format(m=m) for o in options), cwd=tmp_path)
    refused(result, "does not exist")
    assert missing.format(m=m) in result.stderr
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("options", [("--json", "{m}/x.json"), ("--plot", "{m}/a/b")])
def test_compare_into_a_missing_folder_is_refused_before_any_work(lifting, tmp_path, options):
    m = tmp_path / "missing"
    before = snapshot(tmp_path)
    result = run("compare", lifting, lifting, *(o.format(m=m) for o in options))
    refused(result, "does not exist")
    assert str(m) in result.stderr
    assert snapshot(tmp_path) == before


def test_generate_into_a_missing_folder_is_refused(tmp_path):
    refused(run("generate", "lifting", "-o", tmp_path / "missing" / "x.c3d"),
            f"the output directory {tmp_path / 'missing'} does not exist")
    assert list(tmp_path.iterdir()) == []


def test_an_output_folder_whose_parent_exists_is_made(lifting, tmp_path):
    result = run("fit", lifting, "--output-dir", tmp_path / "new")
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "new" / "summary.csv").is_file()


def test_every_output_gets_the_umask_mode(lifting, tmp_path):
    pytest.importorskip("matplotlib")
    old = os.umask(0o022)
    try:
        fit = run("fit", lifting, "-o", tmp_path / "f.c3d", "--report", tmp_path / "f.json",
                  "--motion-out", tmp_path / "f.toml", "--plot", tmp_path / "plots")
        batch = run("fit", lifting, "--output-dir", tmp_path / "batch")
        compare = run("compare", lifting, tmp_path / "f.c3d", "--json", tmp_path / "c.json",
                      "--plot", tmp_path / "cplots")
    finally:
        os.umask(old)
    for result in (fit, batch, compare):
        assert result.returncode == 0, result.stderr
    files = [p for p in tmp_path.rglob("*") if p.is_file()]
    assert {p.suffix for p in files} == {".c3d", ".json", ".toml", ".png", ".csv"}
    assert {p: oct(p.stat().st_mode & 0o777) for p in files} == {p: oct(0o644) for p in files}
    assert not [p for p in tmp_path.rglob(".*")]  # no temporary left behind


def test_a_write_that_fails_leaves_nothing_and_names_the_target(tmp_path):
    from arms_animation.core.errors import ArmsAnimationError
    from arms_animation.core.paths import write_atomic

    (tmp_path / "taken.json").mkdir()  # the rename onto a folder fails
    with pytest.raises(ArmsAnimationError, match="taken.json: could not write"):
        write_atomic(tmp_path / "taken.json", "{}\n")
    assert snapshot(tmp_path) == {Path("taken.json"): None}
