"""Blender-independent core: the 15-node model, quaternions, motions, limits, C3D.

Nothing here imports ``bpy``: the same code serves the command line, the tests
and the Blender add-on.
"""
