"""The Blender side: armature, figure, keys, C3D export, operators and the sidebar panel.

``register``/``unregister`` add and remove every class, the File > Import and
File > Export entries and ``Scene.arms_animation``; disable then enable leaves
nothing behind.
A Blender older than 4.2 is refused before anything is registered. The
modules load only then, so ``addon.headless`` and ``addon.options`` import
without ``bpy`` (the command line parses its options before Blender loads).
No module here imports the command line (``cli``).
"""

from __future__ import annotations


def _classes() -> tuple:
    from . import interchange_operators, operators, panel, properties, retarget_operator

    return (properties.ArmsAnimationSettings, *operators.CLASSES, *retarget_operator.CLASSES,
            *interchange_operators.CLASSES, panel.VIEW3D_PT_arms_animation)


def register() -> None:
    import bpy

    from . import compat, interchange_operators, operators, properties

    compat.check_blender(bpy.app.version)
    for cls in _classes():
        bpy.utils.register_class(cls)
    bpy.types.Scene.arms_animation = bpy.props.PointerProperty(
        type=properties.ArmsAnimationSettings)
    bpy.types.TOPBAR_MT_file_export.append(operators.menu_export)
    bpy.types.TOPBAR_MT_file_export.append(interchange_operators.menu_export)
    bpy.types.TOPBAR_MT_file_import.append(operators.menu_import)


def unregister() -> None:
    import bpy

    from . import interchange_operators, operators

    bpy.types.TOPBAR_MT_file_import.remove(operators.menu_import)
    bpy.types.TOPBAR_MT_file_export.remove(interchange_operators.menu_export)
    bpy.types.TOPBAR_MT_file_export.remove(operators.menu_export)
    if hasattr(bpy.types.Scene, "arms_animation"):
        del bpy.types.Scene.arms_animation
    for cls in reversed(_classes()):
        bpy.utils.unregister_class(cls)
