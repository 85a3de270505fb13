"""The project's version: the one in ``blender_manifest.toml`` (the one Blender shows).

Outside a checkout or the extension (an installed wheel), the wheel's own.
"""

from __future__ import annotations

import functools


@functools.cache
def version() -> str:
    """The version in ``blender_manifest.toml``, else the installed wheel's, else ``unknown``."""
    import tomllib
    from pathlib import Path

    manifest = Path(__file__).resolve().parent.parent / "blender_manifest.toml"
    try:
        return tomllib.loads(manifest.read_text(encoding="utf-8"))["version"]
    except (OSError, KeyError, ValueError):
        from importlib.metadata import PackageNotFoundError
        from importlib.metadata import version as installed

        try:
            return installed("arms-animation")
        except PackageNotFoundError:
            return "unknown"
