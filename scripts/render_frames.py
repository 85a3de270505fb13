"""Render the model's animation without a window.

    blender -b -P scripts/render_frames.py -- --motion bending --frames 1,67 --out out/
    python scripts/render_frames.py --motion lifting --video lifting.mp4   # with the bpy module

Options: --motion bending|lifting|FILE, --frames 1,67,108|1-125, --out DIR,
--engine WORKBENCH|CYCLES|EEVEE, --resolution 640x480,
--view front|side|three-quarter|top, --video FILE.mp4|.mkv|.avi,
--save FILE.blend, --stature METRES, --clamp (``arms-animation render`` takes the
same). Bad input, or a Blender older than 4.2: one ``error:`` line, exit
status 2, nothing written.
"""

import importlib.util
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def _import_package():
    """This clone's package as ``arms_animation``, whatever its directory is called."""
    if (REPO / "__init__.py").is_file() and (REPO / "core").is_dir():
        spec = importlib.util.spec_from_file_location(
            "arms_animation", REPO / "__init__.py", submodule_search_locations=[str(REPO)])
        module = importlib.util.module_from_spec(spec)
        sys.modules["arms_animation"] = module
        spec.loader.exec_module(module)
        return module
    import arms_animation  # the installed package

    return arms_animation


def _options(argv: list[str]) -> list[str]:
    if "--" in argv:
        return argv[argv.index("--") + 1:]
    if argv and Path(argv[0]).resolve() == Path(__file__).resolve():
        return argv[1:]  # python scripts/render_frames.py ...
    return []  # inside Blender, without "--": its own arguments are not ours


def _check_blender() -> None:
    """Before the rest of the package loads: an old Blender's Python may not even parse it."""
    try:
        import bpy
    except ImportError:
        return  # the render command says what to install
    from arms_animation.addon.compat import check_blender  # parses on old Pythons too
    from arms_animation.core.errors import ArmsAnimationError

    try:
        check_blender(bpy.app.version)
    except ArmsAnimationError as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    try:
        _import_package()
        _check_blender()
        from arms_animation.cli.render import main
    except ImportError as error:
        print(f"error: cannot import arms_animation ({error}); "
              "run from a clone of the repository or pip install it", file=sys.stderr)
        sys.exit(2)
    sys.exit(main(_options(sys.argv)))
