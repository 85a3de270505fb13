"""Thin operators: collect options, call one plain function, report errors as messages."""

import bpy
from bpy.props import BoolProperty, StringProperty
from bpy_extras.io_utils import ExportHelper

from .properties import (
    clamp_property,
    filepath_property,
    motion_property,
    quick_property,
    stature_property,
)


def _in_mode(context, modes=("OBJECT", "POSE")) -> bool:
    return context.scene is not None and context.mode in modes


def _has_model(context) -> bool:
    from .armature import find_model

    return find_model(context.scene) is not None


class _Guarded:
    """Run ``run(context)``; a user error (ours or the OS's) becomes an ERROR report."""

    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context) -> bool:
        return _in_mode(context)

    def execute(self, context):
        from ..core.errors import ArmsAnimationError

        try:
            return self.run(context)
        except (ArmsAnimationError, OSError) as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        except Exception as error:  # a bug of ours: a message for the user, details for us
            import traceback

            traceback.print_exc()
            self.report({"ERROR"}, f"internal error, please report it: "
                                   f"{type(error).__name__}: {error}")
            return {"CANCELLED"}

    def missing_model(self, context) -> bool:
        from .armature import NO_MODEL

        if _has_model(context):
            return False
        self.report({"ERROR"}, NO_MODEL)
        return True


class ARMS_ANIMATION_OT_create_model(_Guarded, bpy.types.Operator):
    """Build the 15-bone model (armature, figure, camera, light, ground) for a stature, beside
    what the scene already holds; the add-on's camera becomes the scene camera"""

    bl_idname = "arms_animation.create_model"
    bl_label = "Create Model"

    stature: stature_property()

    @classmethod
    def poll(cls, context) -> bool:
        return _in_mode(context, ("OBJECT",))

    def run(self, context):
        from .build import create_model
        from .stage import reframe

        create_model(context.scene, self.stature)
        reframe(context.scene, context.scene.arms_animation.view)
        self.report({"INFO"}, f"model created for a stature of {self.stature:.3f} m")
        return {"FINISHED"}


class ARMS_ANIMATION_OT_animate(_Guarded, bpy.types.Operator):
    """Key a motion onto the model, one key per frame (replaces the old keys)"""

    bl_idname = "arms_animation.animate"
    bl_label = "Animate"

    motion: motion_property()
    filepath: filepath_property()
    clamp: clamp_property()

    def run(self, context):
        from .build import animate

        if self.missing_model(context):
            return {"CANCELLED"}
        if self.motion == "FILE":
            if not self.filepath:
                self.report({"ERROR"}, "choose a motion file first")
                return {"CANCELLED"}
            source = bpy.path.abspath(self.filepath)
        else:
            source = self.motion  # BENDING or LIFTING: the core knows the built-ins by name
        animation = animate(context.scene, source, self.clamp)
        for warning in animation.warnings:
            self.report({"WARNING"}, warning)
        self.report({"INFO"}, f"{animation.name}: {animation.frames} frames at "
                              f"{animation.fps:g} fps")
        return {"FINISHED"}


class ARMS_ANIMATION_OT_export_c3d(_Guarded, bpy.types.Operator, ExportHelper):
    """Write the model's animation, as Blender plays it, to a C3D file"""

    bl_idname = "arms_animation.export_c3d"
    bl_label = "Export C3D"

    filename_ext = ".c3d"
    filter_glob: StringProperty(default="*.c3d", options={"HIDDEN"})

    def invoke(self, context, event):
        if self.missing_model(context):
            return {"CANCELLED"}
        return ExportHelper.invoke(self, context, event)

    def run(self, context):
        from .armature import find_model
        from .export import export_c3d

        if self.missing_model(context):
            return {"CANCELLED"}
        frames = export_c3d(context.scene, find_model(context.scene), self.filepath)
        self.report({"INFO"}, f"{self.filepath}: {frames} frames written")
        return {"FINISHED"}


class ARMS_ANIMATION_OT_render(_Guarded, bpy.types.Operator):
    """Render the current frame, or the animation, to the scene's output path: a quick
    Workbench preview, or with the scene's own render settings"""

    bl_idname = "arms_animation.render"
    bl_label = "Render"

    animation: BoolProperty(name="Animation", default=False,
                            description="Render every frame instead of the current one")
    quick: quick_property()

    def run(self, context):
        from .render import render_output

        path = render_output(context.scene, self.animation, self.quick)
        self.report({"INFO"}, f"rendered to {path}")
        return {"FINISHED"}


def menu_export(self, context) -> None:
    self.layout.operator(ARMS_ANIMATION_OT_export_c3d.bl_idname, text="Arms Animation (.c3d)")


CLASSES = (
    ARMS_ANIMATION_OT_create_model,
    ARMS_ANIMATION_OT_animate,
    ARMS_ANIMATION_OT_export_c3d,
    ARMS_ANIMATION_OT_render,
)
