"""Build the Blender extension zip(s) of Arms Animation and validate them.

    python scripts/build_extension.py --output-dir DIR [--blender PATH] [--split-platforms]

The zip is built by Blender's own extension tool, so it follows exactly the rules Blender
checks on install: ``blender --command extension build`` when a Blender binary is given,
otherwise the same tool (``blender_ext.py``) inside the installed ``bpy`` package, run with
this Python. The ezc3d wheels named in ``blender_manifest.toml`` are fetched first into
``./wheels/`` with ``pip download`` (only files not already there, so a second build needs
no network).

The zip holds what the repository tracks (``git ls-files``) and those wheels, nothing
else: the tracked files are copied to a temporary directory and the zip is built from
there, so a stray file in the working tree (a ``bending.c3d`` from the README's first
example) never gets in. Modified tracked files go in as they are in the working tree.
"""

from __future__ import annotations

import argparse
import importlib.util
import shutil
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MANIFEST = ROOT / "blender_manifest.toml"


class BuildError(Exception):
    """A failure worth one line to the user (exit status 2)."""


def read_manifest() -> dict:
    with MANIFEST.open("rb") as fh:
        return tomllib.load(fh)


def fetch_wheels(wheels: list[str], root: Path = ROOT) -> None:
    """Download each listed wheel that is missing, insisting on the exact file name.

    pip chooses a file from the name's tags; checking the name afterwards catches PyPI
    serving a different build than the one the manifest promises Blender.
    """
    for rel in wheels:
        target = (root / rel).resolve()
        if target.is_file():
            continue
        dist, version, py_tag, abi_tag, platform_tag = target.name[: -len(".whl")].split("-")
        platform_args = [arg for tag in platform_tag.split(".") for arg in ("--platform", tag)]
        with tempfile.TemporaryDirectory() as tmp:
            cmd = [sys.executable, "-m", "pip", "download", "--quiet", "--no-deps"]
            cmd += ["--only-binary=:all:", "--implementation", py_tag[:2], "--abi", abi_tag]
            cmd += ["--python-version", py_tag[2:], *platform_args]
            cmd += ["--dest", tmp, f"{dist}=={version}"]
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
            got = Path(tmp) / target.name
            if not got.is_file():
                errors = [line for line in proc.stderr.splitlines() if "ERROR" in line]
                got_names = [p.name for p in Path(tmp).iterdir()]
                reason = errors[-1] if errors else f"pip downloaded {got_names} instead"
                raise BuildError(f"cannot fetch wheel {target.name}: {reason}")
            target.parent.mkdir(parents=True, exist_ok=True)
            got.replace(target)
        print(f"fetched {rel}")


def bpy_extension_tool() -> tuple[Path, Path]:
    """Locate ``blender_ext.py`` and Blender's tag list in the bpy package.

    ``find_spec`` reads only the file system: importing bpy would start Blender (seconds).
    """
    spec = importlib.util.find_spec("bpy")
    if spec is None or not spec.submodule_search_locations:
        raise BuildError("bpy is not installed: pass --blender PATH to a Blender binary")
    bpy_dir = Path(next(iter(spec.submodule_search_locations)))
    tools = sorted(bpy_dir.glob("*/scripts/addons_core/bl_pkg/cli/blender_ext.py"))
    if not tools:
        raise BuildError(f"no bl_pkg/cli/blender_ext.py under {bpy_dir}")
    scripts_dir = tools[-1].parents[3]
    return tools[-1], scripts_dir / "modules" / "_bpy_internal" / "extensions" / "tags.py"


def extension_command(blender: str | None) -> list[str]:
    """The command prefix of Blender's extension CLI (``build``/``validate`` follow)."""
    if blender:
        return [blender, "--command", "extension"]
    tool, _ = bpy_extension_tool()
    return [sys.executable, str(tool)]


def tag_args(blender: str | None) -> list[str]:
    # Blender's own CLI checks tags against its list by default; the bare tool needs the path.
    return [] if blender else ["--valid-tags", str(bpy_extension_tool()[1])]


def tracked_files(root: Path = ROOT) -> list[str]:
    """The repository's tracked files that exist in the working tree, relative to ``root``."""
    try:
        proc = subprocess.run(["git", "-C", str(root), "ls-files", "-z"], capture_output=True,
                              text=True, timeout=60)
    except OSError as error:
        raise BuildError(f"cannot run git to list the tracked files ({error.strerror})") from None
    if proc.returncode != 0:
        raise BuildError(f"{root} is not a git checkout: the zip holds only tracked files")
    return [name for name in proc.stdout.split("\0") if name and (root / name).is_file()]


def stage_source(target: Path, wheels: list[str], root: Path = ROOT) -> None:
    """Copy the tracked files and the manifest's wheels from ``root`` into ``target``."""
    for name in [*tracked_files(root), *(w.removeprefix("./") for w in wheels)]:
        (target / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(root / name, target / name)


def check_blender_path(blender: str | None) -> None:
    if blender and shutil.which(blender) is None:
        raise BuildError(f"--blender: {blender} is not an executable Blender")


def run_tool(cmd: list[str]) -> None:
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    except OSError as error:
        raise BuildError(f"cannot run {cmd[0]} ({error.strerror})") from None
    if proc.returncode != 0:
        lines = (proc.stderr.strip() or proc.stdout.strip()).splitlines()
        detail = lines[-1] if lines else f"exit status {proc.returncode}"
        step = next(arg for arg in cmd if arg in ("build", "validate"))
        raise BuildError(f"extension {step} failed: {detail}")


def build(
    output_dir: Path, blender: str | None = None, split_platforms: bool = False
) -> list[Path]:
    """Fetch the wheels, build the zip(s) into ``output_dir``, validate them, return their paths."""
    check_blender_path(blender)
    if not output_dir.parent.is_dir():  # one level is made, never a tree (a typo costs nothing)
        raise BuildError(f"--output-dir: {output_dir}: its parent directory {output_dir.parent}"
                         " does not exist")
    manifest = read_manifest()
    fetch_wheels(manifest.get("wheels", []))
    output_dir.mkdir(exist_ok=True)
    stem = f"{manifest['id']}-{manifest['version']}"
    if split_platforms:
        zips = [output_dir / f"{stem}-{p.replace('-', '_')}.zip" for p in manifest["platforms"]]
    else:
        zips = [output_dir / f"{stem}.zip"]
    tool = extension_command(blender)
    with tempfile.TemporaryDirectory(prefix="arms-animation-source-") as source:
        stage_source(Path(source), manifest.get("wheels", []))
        cmd = [*tool, "build", "--source-dir", source, "--output-dir", str(output_dir)]
        run_tool(cmd + tag_args(blender) + (["--split-platforms"] if split_platforms else []))
    for zip_path in zips:
        if not zip_path.is_file():
            raise BuildError(f"the build did not make {zip_path}")
        run_tool([*tool, "validate", *tag_args(blender), str(zip_path)])
    return zips


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output-dir", type=Path, required=True, help="where the zip(s) go")
    parser.add_argument("--blender", help="a Blender binary (default: the bpy package's tool)")
    parser.add_argument(
        "--split-platforms", action="store_true", help="one zip per platform, each with its wheels"
    )
    args = parser.parse_args(argv)
    try:
        zips = build(args.output_dir.resolve(), args.blender, args.split_platforms)
    except (BuildError, subprocess.TimeoutExpired) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    for zip_path in zips:
        print(zip_path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
