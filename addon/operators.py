"""Thin operators: collect options, call one plain function, report errors as messages."""

import bpy
from bpy.props import (
    BoolProperty,
    EnumProperty,
    FloatProperty,
    FloatVectorProperty,
    IntProperty,
    StringProperty,
)
from bpy_extras.io_utils import ExportHelper, ImportHelper

from ..core.counts import counted
from ..core.marker_sets import MARKER_SETS
from .options import enum_id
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
            self.report({"ERROR"}, self.hint(error))
            return {"CANCELLED"}
        except Exception as error:  # a bug of ours: a message for the user, details for us
            import traceback

            traceback.print_exc()
            self.report({"ERROR"}, f"internal error, please report it: "
                                   f"{type(error).__name__}: {error}")
            return {"CANCELLED"}

    def hint(self, error: Exception) -> str:
        """The message, plus the operator's setting that holds the option the core named."""
        option = getattr(error, "option", None)
        settings = self.properties.bl_rna.properties
        if option and option in settings:
            return f"{error} (setting {settings[option].name})"
        return str(error)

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
            source = _chosen_file(self, self.filepath, "a motion file")
            if source is None:
                return {"CANCELLED"}
        else:
            source = self.motion  # BENDING or LIFTING: the core knows the built-ins by name
        animation = animate(context.scene, source, self.clamp)
        for warning in animation.warnings:
            self.report({"WARNING"}, warning)
        self.report({"INFO"}, f"{animation.name}: {counted(animation.frames, 'frame')} at "
                              f"{animation.fps:g} fps")
        return {"FINISHED"}


def _chosen_file(operator, path: str, what: str) -> str | None:
    """The absolute path of a file property, or None (and an ERROR report) if it is empty."""
    if not path:
        operator.report({"ERROR"}, f"choose {what} first")
        return None
    return bpy.path.abspath(path)


class Exporter(_Guarded, ExportHelper):
    """An export of the active (else the created) model to a file; ``write(scene, model,
    path)`` says how and returns the frames written. Every export operator is one of these."""

    def invoke(self, context, event):
        if self.missing_model(context):
            return {"CANCELLED"}
        return ExportHelper.invoke(self, context, event)

    def run(self, context):
        from .armature import find_model

        if self.missing_model(context):
            return {"CANCELLED"}
        frames = self.write(context.scene, find_model(context.scene), self.filepath)
        self.report({"INFO"}, f"{self.filepath}: {counted(frames, 'frame')} written")
        return {"FINISHED"}


class ARMS_ANIMATION_OT_export_c3d(Exporter, bpy.types.Operator):
    """Write the model's animation, as Blender plays it, to a C3D file"""

    bl_idname = "arms_animation.export_c3d"
    bl_label = "Export C3D"

    filename_ext = ".c3d"
    filter_glob: StringProperty(default="*.c3d", options={"HIDDEN"})

    def write(self, scene, model, path) -> int:
        from .export import export_c3d

        return export_c3d(scene, model, path)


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
        from .stage import reframe

        reframe(context.scene, context.scene.arms_animation.view)
        path = render_output(context.scene, self.animation, self.quick)
        self.report({"INFO"}, f"rendered to {path}")
        return {"FINISHED"}


class ARMS_ANIMATION_OT_aim_camera(_Guarded, bpy.types.Operator):
    """Aim the add-on's camera at the figure from the panel's view"""

    bl_idname = "arms_animation.aim_camera"
    bl_label = "Aim Camera"

    def run(self, context):
        from .stage import reframe

        reframe(context.scene, context.scene.arms_animation.view)
        return {"FINISHED"}


# The dropdown's items come from the core's table of marker sets, so a new set appears here
# without an edit; FIT_NAMES turns the chosen identifier back into the name the fit takes.
MARKER_SET_ITEMS = (
    ("AUTO", "Automatic", "Recognise the marker set from the labels"),
    *((enum_id(s.name), s.label, s.description) for s in MARKER_SETS.values()),
    ("FILE", "Mapping file", "Your own mapping file (TOML)"),
)
FIT_NAMES = {"AUTO": "auto", **{enum_id(s.name): s.name for s in MARKER_SETS.values()}}


# How the hip centres are made: the same choice as the command line's and the mapping file's.
HIP_ITEMS = (
    ("DEFAULT", "Marker Set's", "The mapping file's choice, else the marker set's rule "
                                "(OptiTrack's clusters: functional)"),
    ("REGRESSION", "Regression", "The marker set's rule (Davis 1991, Harrington 2007 ...)"),
    ("FUNCTIONAL", "Functional", "From the pelvis and thigh markers' motion (SCoRE, Ehrig "
                                 "2006, or a sphere fit)"),
)


class ARMS_ANIMATION_OT_import_recording(_Guarded, bpy.types.Operator, ImportHelper):
    """Fit a C3D recording with the 15-joint model and key it onto a new armature"""

    bl_idname = "arms_animation.import_recording"
    bl_label = "Import Recording"

    filename_ext = ".c3d"
    filter_glob: StringProperty(default="*.c3d;*.C3D", options={"HIDDEN"})
    markers: EnumProperty(name="Marker Set", items=MARKER_SET_ITEMS, default="AUTO")
    mapping: StringProperty(name="Mapping File", subtype="FILE_PATH", default="",
                            description="With Marker Set = Mapping file: the TOML mapping")
    refine: BoolProperty(name="Refine", default=False,
                         description="Refine each frame by least squares (slower, closer)")
    fill_gaps: IntProperty(name="Fill Gaps", default=0, min=0,
                           description="Interpolate gaps up to this many frames (0: none)")
    lowpass: FloatProperty(name="Low-pass (Hz)", default=0.0, min=0.0,
                           description="Zero-lag Butterworth cut-off in Hz (0: no filter)")
    static: StringProperty(name="Static Trial", subtype="FILE_PATH", default="",
                           description="A standing trial of the same subject for the offsets "
                                       "(empty: from this recording)")
    marker_diameter: FloatProperty(name="Marker Diameter (mm)", default=0.0, min=0.0,
                                   description="0: the file's PROCESSING value")
    clamp: BoolProperty(name="Clamp", default=False,
                        description="Limit articulations to the anatomical ranges")
    show_markers: BoolProperty(name="Show Markers", default=False,
                               description="Also bring the recorded markers in as empties")
    z_up: BoolProperty(name="Y-up Lab to Z-up", default=False,
                       description="Turn a lab whose vertical is +Y (as the fit found it) Z-up: "
                                   "+90 degrees about X on the model's object")
    hips: EnumProperty(name="Hip Centres", items=HIP_ITEMS, default="DEFAULT")
    functional_trial: StringProperty(
        name="Functional Trial", subtype="FILE_PATH", default="",
        description="With functional hip centres: a calibration trial of the same subject to "
                    "measure them over (empty: this recording)")
    follow_camera: BoolProperty(name="Camera Follows", default=False,
                                description="The scene camera follows the subject's pelvis, "
                                            "looking the same way, instead of framing the "
                                            "whole walkway")
    trim: BoolProperty(name="Trim", default=False,
                       description="Leave the frames where the whole body is out of view "
                                   "out of the scene's range")

    @classmethod
    def poll(cls, context) -> bool:
        return _in_mode(context, ("OBJECT",))

    def run(self, context):
        from ..core.fit_options import FitOptions
        from .recording import import_recording

        if self.markers == "FILE":
            markers = _chosen_file(self, self.mapping, "a mapping file")
            if markers is None:
                return {"CANCELLED"}
        else:
            markers = FIT_NAMES[self.markers]
        path = bpy.path.abspath(self.filepath)
        options = FitOptions(
            markers=markers, refine=self.refine, fill_gaps=self.fill_gaps,
            lowpass=self.lowpass, clamp=self.clamp,
            static=bpy.path.abspath(self.static) if self.static else None,
            marker_diameter=self.marker_diameter / 1000 if self.marker_diameter else None,
            hips=None if self.hips == "DEFAULT" else self.hips.lower(),
            functional_trial=(bpy.path.abspath(self.functional_trial)
                              if self.functional_trial else None))
        _, result = import_recording(context.scene, path, options,
                                     show_markers=self.show_markers, z_up=self.z_up,
                                     follow_camera=self.follow_camera, trim=self.trim)
        for warning in result.warnings:
            self.report({"WARNING"}, warning)
        vertical = result.animation.screen[1]
        if self.z_up and vertical.upper() != "+Y":
            self.report({"WARNING"}, f"the lab's vertical is {vertical} (as the fit found it), "
                                     "not +Y: nothing turned")
        rmse = result.report.rmse_mm
        error = "" if rmse is None else f", RMSE {rmse:.1f} mm"
        self.report({"INFO"}, f"{path}: {counted(result.animation.frames, 'frame')} at "
                              f"{result.animation.fps:g} fps{error}")
        return {"FINISHED"}


class ARMS_ANIMATION_OT_side_by_side(_Guarded, bpy.types.Operator):
    """Stand the synthetic model beside the active recording, apart by an offset"""

    bl_idname = "arms_animation.side_by_side"
    bl_label = "Side by Side"

    offset: FloatVectorProperty(name="Offset", size=3, default=(1.0, 0.0, 0.0),
                                subtype="TRANSLATION", unit="LENGTH",
                                description="Where the synthetic model's root stands relative "
                                            "to the recording's root in its first frame")

    def run(self, context):
        from .armature import RECORDING_KEY, find_model, find_synthetic

        synthetic = find_synthetic(context.scene)
        recording = find_model(context.scene)
        if recording is None or RECORDING_KEY not in recording:
            recording = next((m for m in _models(context) if RECORDING_KEY in m), None)
        if synthetic is None or recording is None:
            self.report({"ERROR"}, "side by side needs a created model and an imported "
                                   "recording in the scene")
            return {"CANCELLED"}
        from .recording import place_beside

        place_beside(synthetic, recording, self.offset)
        self.report({"INFO"}, f"{synthetic.name} beside {recording.name}")
        return {"FINISHED"}


def _models(context):
    from .armature import find_models

    return find_models(context.scene)


def menu_import(self, context) -> None:
    self.layout.operator(ARMS_ANIMATION_OT_import_recording.bl_idname,
                         text="Arms Animation recording (.c3d)")


def menu_export(self, context) -> None:
    self.layout.operator(ARMS_ANIMATION_OT_export_c3d.bl_idname, text="Arms Animation (.c3d)")


CLASSES = (
    ARMS_ANIMATION_OT_create_model,
    ARMS_ANIMATION_OT_animate,
    ARMS_ANIMATION_OT_export_c3d,
    ARMS_ANIMATION_OT_render,
    ARMS_ANIMATION_OT_aim_camera,
    ARMS_ANIMATION_OT_import_recording,
    ARMS_ANIMATION_OT_side_by_side,
)
