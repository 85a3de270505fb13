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
        row = box.row(align=True)
        row.prop(settings, "view")
        row.operator("arms_animation.aim_camera", text="", icon="CAMERA_DATA")
        box.prop(settings, "quick")
        row = box.row(align=True)
        still = row.operator("arms_animation.render", text="Render Frame", icon="RENDER_STILL")
        still.quick = settings.quick
        movie = row.operator("arms_animation.render", text="Render Animation",
                             icon="RENDER_ANIMATION")
        movie.animation, movie.quick = True, settings.quick

        draw_recording(layout, context, model)


def draw_recording(layout, context, model) -> None:
    """Import, side by side, and the fit's error per joint for the model the user means."""
    from .armature import RECORDING_KEY, find_models
    from .recording import report_of

    box = layout.box()
    box.operator("arms_animation.import_recording", icon="IMPORT")
    models = find_models(context.scene)
    row = box.row()
    row.enabled = (any(RECORDING_KEY in m for m in models)
                   and any(RECORDING_KEY not in m for m in models))
    row.operator("arms_animation.side_by_side", icon="MOD_ARRAY")
    row = box.row()  # onto the character: the active armature that is not a take
    row.enabled = any(RECORDING_KEY in m for m in models)
    row.operator("arms_animation.retarget", icon="ARMATURE_DATA")
    report = report_of(model) if model is not None else None
    if report is None:
        return
    name = str(model.get(RECORDING_KEY, "")).replace("\\", "/").rsplit("/", 1)[-1]
    box.label(text=f"Fit of {name}", icon="CHECKMARK")
    if isinstance(report.get("markers"), str):
        box.label(text=f"Marker set: {report['markers']}")
    if "fitted_frames" in report and "frames" in report:
        box.label(text=f"Frames fitted: {report['fitted_frames']} of {report['frames']}")
    if isinstance(report.get("rmse_mm"), (int, float)):
        box.label(text=f"RMSE: {report['rmse_mm']:.1f} mm (limb joints)")
    column = box.column(align=True)
    for joint, error in (report.get("joints") or {}).items():
        rmse, worst = error.get("rmse_mm"), error.get("max_mm")
        if isinstance(rmse, (int, float)) and isinstance(worst, (int, float)):
            column.label(text=f"{joint}: {rmse:.1f} mm RMSE, {worst:.1f} max")
        else:
            column.label(text=f"{joint}: not fitted")
