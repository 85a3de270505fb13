"""The panel's settings, stored on the scene as ``scene.arms_animation``."""

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, StringProperty

from ..core.anthropometry import DEFAULT_STATURE, MAX_STATURE, MIN_STATURE
from .options import DEFAULT_VIEW, RESOLUTION, VIEWS, enum_id

MOTIONS = (
    ("BENDING", "Bending", "The paper's elbow-bending animation"),
    ("LIFTING", "Lifting", "The paper's arm-lifting animation"),
    ("FILE", "Motion file", "Your own motion file (TOML; see docs/motion-format.md)"),
)
VIEW_ITEMS = tuple((enum_id(name), name.replace("-", " ").capitalize(),
                    f"Look at the figure from the {name.replace('-', ' ')}") for name in VIEWS)


def stature_property() -> FloatProperty:
    return FloatProperty(name="Stature", description="Body height the segment lengths follow",
                         default=DEFAULT_STATURE, min=MIN_STATURE, max=MAX_STATURE,
                         unit="LENGTH", precision=3)


def motion_property() -> EnumProperty:
    return EnumProperty(name="Motion", items=MOTIONS, default="BENDING")


def filepath_property() -> StringProperty:
    return StringProperty(name="Motion File", description="A motion file (.toml)",
                          subtype="FILE_PATH", default="")


def clamp_property() -> BoolProperty:
    return BoolProperty(name="Clamp", default=False,
                        description="Clamp keys outside the anatomical range instead of refusing")


def quick_property() -> BoolProperty:
    return BoolProperty(name="Quick Preview", default=True,
                        description=f"Render with Workbench at {RESOLUTION[0]}x{RESOLUTION[1]} "
                                    "(seconds); off: the scene's own engine and resolution")


class ArmsAnimationSettings(bpy.types.PropertyGroup):
    stature: stature_property()
    motion: motion_property()
    filepath: filepath_property()
    clamp: clamp_property()
    # No update= callback: under the bpy 4.2 module one segfaults the interpreter at exit.
    # Aim Camera applies the view; renders from the panel use it.
    view: EnumProperty(name="View", items=VIEW_ITEMS, default=enum_id(DEFAULT_VIEW),
                       description="Where the add-on's camera looks from (Aim Camera applies it)")
    quick: quick_property()
