"""Run by test_extension.py in a fresh bpy session: install the built zip as Blender does,
use the add-on, disable and re-enable it, and print what happened as one ``RESULT`` line.

    BLENDER_USER_RESOURCES=TMP python extension_session.py ZIP OUT_DIR

The developer's own ezc3d (in the venv beside bpy) is hidden, so the export can only work
through the wheel that Blender unpacked from the zip, as in a real Blender install.
"""

import importlib.machinery
import json
import os
import sys
from pathlib import Path

MODULE = "bl_ext.user_default.arms_animation"
USER_DIR = os.environ["BLENDER_USER_RESOURCES"]


class BundledEzc3dOnly:
    """Meta-path finder: ``ezc3d`` resolves only under the temp Blender user directory."""

    def find_spec(
        self, name: str, path: object = None, target: object = None
    ) -> importlib.machinery.ModuleSpec | None:
        if name != "ezc3d":
            return None
        dirs = [p for p in sys.path if p.startswith(USER_DIR)]
        spec = importlib.machinery.PathFinder.find_spec(name, dirs)
        if spec is None:
            raise ModuleNotFoundError(f"no ezc3d under {USER_DIR}", name=name)
        return spec


def registered(op: str) -> bool:
    return hasattr(bpy.types, f"ARMS_ANIMATION_OT_{op}")


def use_addon(c3d_path: Path) -> list[str]:
    """The three operators in order, as a user would run them; Blender raises on failure."""
    return [
        *bpy.ops.arms_animation.create_model(stature=1.75),
        *bpy.ops.arms_animation.animate(motion="BENDING"),
        *bpy.ops.arms_animation.export_c3d(filepath=str(c3d_path)),
    ]


sys.meta_path.insert(0, BundledEzc3dOnly())
import bpy  # noqa: E402

zip_path, out_dir = sys.argv[1], Path(sys.argv[2])
result: dict = {}
addons = bpy.context.preferences.addons

bpy.ops.extensions.package_install_files(
    filepath=zip_path, repo="user_default", enable_on_install=True
)
result["installed"] = MODULE in addons.keys()
result["first_run"] = use_addon(out_dir / "first.c3d")
result["first_c3d_bytes"] = (out_dir / "first.c3d").stat().st_size
result["ezc3d_file"] = sys.modules["ezc3d"].__file__

bpy.ops.preferences.addon_disable(module=MODULE)
result["disabled"] = MODULE not in addons.keys() and not registered("create_model")

bpy.ops.preferences.addon_enable(module=MODULE)
result["reenabled"] = MODULE in addons.keys() and registered("create_model")
result["second_run"] = use_addon(out_dir / "second.c3d")
result["second_c3d_bytes"] = (out_dir / "second.c3d").stat().st_size

print("RESULT " + json.dumps(result))
