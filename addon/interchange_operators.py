"""Export BVH and FBX operators: Blender's exporters with the settings that round-trip."""

import bpy
from bpy.props import StringProperty

from .operators import Exporter


class ARMS_ANIMATION_OT_export_bvh(Exporter, bpy.types.Operator):
    """Write the model's animation to BVH with Blender's exporter, set to round-trip (read it
    back with Forward Y, Up Z and the scene's first frame as Start Frame)"""

    bl_idname = "arms_animation.export_bvh"
    bl_label = "Export BVH"

    filename_ext = ".bvh"
    filter_glob: StringProperty(default="*.bvh", options={"HIDDEN"})

    def write(self, scene, model, path) -> int:
        from .interchange import export_bvh

        return export_bvh(scene, model, path)


class ARMS_ANIMATION_OT_export_fbx(Exporter, bpy.types.Operator):
    """Write the model and its figure to FBX with Blender's exporter, set to round-trip (read
    it back with Animation Offset 0)"""

    bl_idname = "arms_animation.export_fbx"
    bl_label = "Export FBX"

    filename_ext = ".fbx"
    filter_glob: StringProperty(default="*.fbx", options={"HIDDEN"})

    def write(self, scene, model, path) -> int:
        from .interchange import export_fbx

        return export_fbx(scene, model, path)


def menu_export(self, context) -> None:
    self.layout.operator(ARMS_ANIMATION_OT_export_bvh.bl_idname, text="Arms Animation (.bvh)")
    self.layout.operator(ARMS_ANIMATION_OT_export_fbx.bl_idname, text="Arms Animation (.fbx)")


CLASSES = (ARMS_ANIMATION_OT_export_bvh, ARMS_ANIMATION_OT_export_fbx)
