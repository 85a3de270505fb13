"""View3D > Sidebar > Arms Animation: the settings and one button per operator."""

from __future__ import annotations

import bpy


class VIEW3D_PT_arms_animation(bpy.types.Panel):
    bl_label = "Arms Animation"
    bl_idname = "VIEW3D_PT_arms_animation"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Arms Animation"

    def draw(self, context) -> None:
        from .armature import find_model, stature_of

        settings = context.scene.arms_animation
        model = find_model(context.scene)
        layout = self.layout
        layout.use_property_split = True

        box = layout.box()
        box.prop(settings, "stature")
        box.operator("arms_animation.create_model", icon="ARMATURE_DATA").stature = (
            settings.stature)
        if model is not None:
            box.label(text=f"Model: {stature_of(model):.3f} m", icon="CHECKMARK")

        box = layout.box()
        box.enabled = model is not None
        box.prop(settings, "motion")
        if settings.motion == "FILE":
            box.prop(settings, "filepath")
        box.prop(settings, "clamp")
        op = box.operator("arms_animation.animate", icon="ANIM")
        op.motion, op.filepath, op.clamp = settings.motion, settings.filepath, settings.clamp

        column = layout.column()
        column.enabled = model is not None
        column.operator("arms_animation.export_c3d", icon="EXPORT")

        box = layout.box()
        box.enabled = model is not None
        box.prop(settings, "view")
        box.prop(settings, "quick")
        row = box.row(align=True)
        still = row.operator("arms_animation.render", text="Render Frame", icon="RENDER_STILL")
        still.quick = settings.quick
        movie = row.operator("arms_animation.render", text="Render Animation",
                             icon="RENDER_ANIMATION")
        movie.animation, movie.quick = True, settings.quick
