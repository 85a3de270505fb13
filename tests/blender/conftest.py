"""Shared fixtures for the in-process Blender tests (skipped where bpy is missing)."""

from __future__ import annotations

import importlib.util

import pytest

HAVE_BPY = importlib.util.find_spec("bpy") is not None


def _registered(empty: bool):
    """Blender's factory settings (``empty``: no startup objects) with the add-on registered,
    the scene yielded; unregistered afterwards."""
    if not HAVE_BPY:
        pytest.skip("bpy is not installed")
    import bpy

    import arms_animation

    bpy.ops.wm.read_factory_settings(use_empty=empty)
    arms_animation.register()
    try:
        yield bpy.context.scene
    finally:
        arms_animation.unregister()


@pytest.fixture
def scene():
    """A factory-empty scene with the add-on registered; unregistered afterwards."""
    yield from _registered(empty=True)


@pytest.fixture
def startup():
    """Blender's factory startup scene (its cube, light and camera) with the add-on registered."""
    yield from _registered(empty=False)


@pytest.fixture
def rigify(scene):
    """The empty scene with Blender's Rigify enabled (its metarigs, its generator)."""
    import addon_utils

    addon_utils.enable("rigify", default_set=True)
    try:
        yield scene
    finally:
        addon_utils.disable("rigify", default_set=True)


@pytest.fixture
def model(scene):
    """The scene with a 1.75 m model built through the operator."""
    import bpy

    assert bpy.ops.arms_animation.create_model(stature=1.75) == {"FINISHED"}
    from arms_animation.addon.armature import find_model

    return find_model(scene)


_EXIT_STATUS = 0


def pytest_sessionfinish(session, exitstatus):
    global _EXIT_STATUS
    _EXIT_STATUS = int(exitstatus)


def pytest_unconfigure(config):
    """The bpy 4.2 module crashes while Python shuts down once Rigify has been enabled (a
    Blender bug: ``addon_utils.enable("rigify")`` then ``exit()`` segfaults there, not in 5.0),
    which would turn a passing run into a failing one. There, and only there, the process
    ends without Python's shutdown, with pytest's own exit status, after everything is said."""
    import sys

    if not HAVE_BPY or "rigify" not in sys.modules:
        return
    import bpy

    if bpy.app.version < (4, 3, 0):
        import os

        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(_EXIT_STATUS)
