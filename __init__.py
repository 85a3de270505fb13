"""Arms Animation: the paper's 15-node quaternion human model, as a Python package
and a Blender extension. Importing it never needs ``bpy``; Blender calls
``register``/``unregister``, which load the add-on layer only then.
"""


def register() -> None:
    from .addon import register as register_addon

    register_addon()


def unregister() -> None:
    from .addon import unregister as unregister_addon

    unregister_addon()
