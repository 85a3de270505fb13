"""The panel's settings, stored on the scene as ``scene.arms_animation``."""

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, StringProperty

MOTIONS = (
    ("BENDING", "Bending", "The paper's elbow-bending animation"),
    ("LIFTING", "Lifting", "The paper's arm-lifting animation"),
    ("FILE", "Motion file", "Your own motion file (TOML; see docs/motion-format.md)"),
)


def stature_property() -> FloatProperty:
    return FloatProperty(name="Stature", description="Body height the segment lengths follow",
                         default=1.75, min=0.5, max=2.75, unit="LENGTH", precision=3)


def motion_property() -> EnumProperty:
    return EnumProperty(name="Motion", items=MOTIONS, default="BENDING")


def filepath_property() -> StringProperty:
    return StringProperty(name="Motion File", description="A motion file (.toml)",
                          subtype="FILE_PATH", default="")


def clamp_property() -> BoolProperty:
    return BoolProperty(name="Clamp", default=False,
                        description="Clamp keys outside the anatomical range instead of refusing")


class ArmsAnimationSettings(bpy.types.PropertyGroup):
    stature: stature_property()
    motion: motion_property()
    filepath: filepath_property()
    clamp: clamp_property()
