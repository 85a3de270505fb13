"""Export BVH and FBX operators: Blender's exporters with the settings that round-trip."""

import bpy
from bpy.props import StringProperty
from bpy_extras.io_utils import ExportHelper

from .operators import _Guarded


class _Export(_Guarded, ExportHelper):
    def invoke(self, context, event):
        if self.missing_model(context):
            return {"CANCELLED"}
        return ExportHelper.invoke(self, context, event)

    def run(self, context):
        from . import interchange
        from .armature import find_model

        if self.missing_model(context):
            return {"CANCELLED"}
        write = getattr(interchange, f"export_{self.filename_ext[1:]}")
        frames = write(context.scene, find_model(context.scene), self.filepath)
        self.report({"INFO"}, f"{self.filepath}: {frames} frames written")
        return {"FINISHED"}


class ARMS_ANIMATION_OT_export_bvh(_Export, bpy.types.Operator):
    """Write the model's animation to BVH with Blender's exporter, set to round-trip (read it
    back with Forward Y, Up Z and the scene's first frame as Start Frame)"""

    bl_idname = "arms_animation.export_bvh"
    bl_label = "Export BVH"

    filename_ext = ".bvh"
    filter_glob: StringProperty(default="*.bvh", options={"HIDDEN"})


class ARMS_ANIMATION_OT_export_fbx(_Export, bpy.types.Operator):
    """Write the model and its figure to FBX with Blender's exporter, set to round-trip (read
    it back with Animation Offset 0)"""

    bl_idname = "arms_animation.export_fbx"
    bl_label = "Export FBX"

    filename_ext = ".fbx"
    filter_glob: StringProperty(default="*.fbx", options={"HIDDEN"})


def menu_export(self, context) -> None:
    self.layout.operator(ARMS_ANIMATION_OT_export_bvh.bl_idname, text="Arms Animation (.bvh)")
    self.layout.operator(ARMS_ANIMATION_OT_export_fbx.bl_idname, text="Arms Animation (.fbx)")


CLASSES = (ARMS_ANIMATION_OT_export_bvh, ARMS_ANIMATION_OT_export_fbx)
