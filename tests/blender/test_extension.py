"""The extension zip as Blender itself builds, validates and installs it.

Everything runs in subprocesses: the build goes through Blender's extension tool, and the
install needs a fresh bpy session whose user resources are a temp dir, so the developer's
own Blender configuration is never touched. The first build fetches the ezc3d wheels from
PyPI into ./wheels/; later builds reuse them.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(
    importlib.util.find_spec("bpy") is None, reason="bpy is not installed"
)

ROOT = Path(__file__).resolve().parents[2]
BUILD = ROOT / "scripts" / "build_extension.py"
SESSION = Path(__file__).with_name("extension_session.py")
MANIFEST = tomllib.loads((ROOT / "blender_manifest.toml").read_text())
WHEELS = {w.removeprefix("./") for w in MANIFEST["wheels"]}


def run(cmd: list[str], timeout: float, env: dict[str, str] | None = None) -> str:
    """Run a command; on failure show its whole output, which is where the reason is."""
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    if proc.returncode != 0:
        pytest.fail(
            f"{cmd} exited {proc.returncode}\n--- stdout\n{proc.stdout}\n--- stderr\n{proc.stderr}",
            pytrace=False,
        )
    return proc.stdout


def build(out: Path, *options: str) -> list[Path]:
    stdout = run([sys.executable, str(BUILD), "--output-dir", str(out), *options], timeout=300)
    return [Path(line) for line in stdout.splitlines() if line.endswith(".zip")]


@pytest.fixture(scope="module")
def built_zip(tmp_path_factory: pytest.TempPathFactory) -> Path:
    (zip_path,) = build(tmp_path_factory.mktemp("extension"))
    return zip_path


def test_zip_holds_the_package_its_data_and_every_wheel(built_zip: Path) -> None:
    names = set(zipfile.ZipFile(built_zip).namelist())
    expected = {
        "blender_manifest.toml",
        "LICENSE",
        "__init__.py",
        "addon/__init__.py",
        "core/__init__.py",
        "core/motions/bending.toml",
        "core/motions/lifting.toml",
    }
    assert expected <= names
    assert {n for n in names if n.endswith(".whl")} == WHEELS
    assert not any("numpy" in n for n in names), "Blender ships numpy: do not bundle it"
    left_out = ("tests/", "scripts/", "docs/", "benchmarks/", ".", "pyproject.toml", "Makefile")
    assert not [n for n in names if n.startswith(left_out) or "__pycache__" in n]


def test_split_platforms_gives_each_zip_only_its_own_wheels(tmp_path: Path) -> None:
    zips = build(tmp_path, "--split-platforms")
    assert len(zips) == len(MANIFEST["platforms"])
    for zip_path in zips:
        wheels = [n for n in zipfile.ZipFile(zip_path).namelist() if n.endswith(".whl")]
        assert len(wheels) == 2, (zip_path.name, wheels)  # cp311 (Blender 4.2-5.0) and cp313


def test_installed_zip_runs_exports_and_survives_disable_enable(
    built_zip: Path, tmp_path: Path
) -> None:
    user_dir = tmp_path / "blender-user"
    env = {k: v for k, v in os.environ.items() if not k.startswith("BLENDER_USER_")}
    env["BLENDER_USER_RESOURCES"] = str(user_dir)
    stdout = run([sys.executable, str(SESSION), str(built_zip), str(tmp_path)], 120, env)
    result = json.loads(stdout.split("RESULT ", 1)[1])

    assert result["installed"], "Blender did not enable bl_ext.user_default.arms_animation"
    assert result["first_run"] == ["FINISHED"] * 3
    assert result["first_c3d_bytes"] > 0
    assert result["ezc3d_file"].startswith(str(user_dir)), "ezc3d must come from the zip's wheel"
    assert result["disabled"]
    assert result["reenabled"]
    assert result["second_run"] == ["FINISHED"] * 3
    assert result["second_c3d_bytes"] > 0


def test_the_zip_holds_only_tracked_files_whatever_lies_in_the_tree(tmp_path: Path) -> None:
    """A checkout with stray files (a C3D from the README's example, a scratch module)."""
    tree = tmp_path / "checkout"
    tracked = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-z"], capture_output=True,
                             text=True, check=True).stdout.split("\0")
    for name in filter(None, tracked):
        if (ROOT / name).is_file():
            (tree / name).parent.mkdir(parents=True, exist_ok=True)
            (tree / name).write_bytes((ROOT / name).read_bytes())
    git = ["git", "-C", str(tree), "-c", "user.name=t", "-c", "user.email=t@example.org"]
    for step in (["init", "-q"], ["add", "-A"], ["commit", "-q", "-m", "checkout"]):
        subprocess.run([*git, *step], check=True, capture_output=True)
    (ROOT / "wheels").mkdir(exist_ok=True)
    (tree / "wheels").symlink_to(ROOT / "wheels")  # the fetched wheels, as in the real tree
    strays = ["bending.c3d", "core/scratch.py", "addon/notes.txt", "core/motions/mine.toml"]
    for name in strays:
        (tree / name).write_text("stray\n")
    stdout = run([sys.executable, str(tree / "scripts" / "build_extension.py"),
                  "--output-dir", str(tmp_path / "zip")], timeout=300)
    (zip_path,) = [Path(line) for line in stdout.splitlines() if line.endswith(".zip")]
    names = set(zipfile.ZipFile(zip_path).namelist())
    assert "addon/figure.py" in names and "core/motions/bending.toml" in names
    assert not names & set(strays)


def test_a_missing_blender_is_one_line(tmp_path: Path) -> None:
    proc = subprocess.run([sys.executable, str(BUILD), "--output-dir", str(tmp_path),
                           "--blender", str(tmp_path / "no-blender")],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.strip() == f"error: --blender: {tmp_path / 'no-blender'} is not an " \
                                  "executable Blender"
    assert list(tmp_path.iterdir()) == []


def test_an_output_dir_under_a_missing_folder_is_one_line(tmp_path: Path) -> None:
    target = tmp_path / "typo" / "ext"
    proc = subprocess.run([sys.executable, str(BUILD), "--output-dir", str(target)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.strip() == f"error: --output-dir: {target}: its parent directory " \
                                  f"{tmp_path / 'typo'} does not exist"
    assert list(tmp_path.iterdir()) == []
