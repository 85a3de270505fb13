"""The Retarget operator: an imported take onto the user's own character's armature."""

import bpy
from bpy.props import BoolProperty, StringProperty

from .operators import _Guarded


class ARMS_ANIMATION_OT_retarget(_Guarded, bpy.types.Operator):
    """Bake an imported take onto your character's armature (Rigify, Mixamo, MakeHuman/MPFB
    or your own bone map): keys on the character's own bones"""

    bl_idname = "arms_animation.retarget"
    bl_label = "Retarget onto Character"

    source: StringProperty(name="Take", default="",
                           description="The imported take (empty: the active one)")
    target: StringProperty(name="Character", default="",
                           description="The character's armature (empty: the active armature "
                                       "that is not a take)")
    bone_map: StringProperty(name="Bone Map", default="AUTO",
                             description="AUTO (recognise the rig), RIGIFY_METARIG, RIGIFY, "
                                         "MIXAMO, MPFB, or a bone map file (.toml, .json)")
    follow_take: BoolProperty(name="Follow the Take's Direction", default=False,
                              description="Walk the way the take walks in the world, instead "
                                          "of along the character's own forward")

    def run(self, context):
        from ..core.errors import ArmsAnimationError
        from .armature import RECORDING_KEY, find_model, is_model
        from .retarget import retarget

        scene = context.scene
        source = _named(scene, self.source, "take")
        if source is None:
            source = find_model(scene)
            if source is not None and RECORDING_KEY not in source:
                source = next((o for o in scene.objects if is_model(o) and RECORDING_KEY in o),
                              source)
        target = _named(scene, self.target, "character")
        if target is None:
            active = context.view_layer.objects.active if context.view_layer else None
            if active is None or active.type != "ARMATURE" or is_model(active):
                raise ArmsAnimationError("choose the character: make its armature active or "
                                         "name it in Character", option="target")
            target = active
        bone_map = self.bone_map
        if bone_map.strip().upper() not in ("AUTO", "RIGIFY_METARIG", "RIGIFY", "MIXAMO",
                                            "MPFB"):
            bone_map = bpy.path.abspath(bone_map)
        done = retarget(scene, source, target, bone_map, self.follow_take)
        self.report({"INFO"}, f"{source.name} onto {target.name} ({done.bone_map}): "
                              f"{len(done.frames)} frames, {len(done.bones)} bones, legs "
                              f"x{done.scale:.2f}")
        return {"FINISHED"}


def _named(scene, name: str, what: str):
    from ..core.errors import ArmsAnimationError

    if not name:
        return None
    obj = scene.objects.get(name)
    if obj is None:
        raise ArmsAnimationError(f"no object named {name!r} in this scene for the {what}",
                                 option="source" if what == "take" else "target")
    return obj


CLASSES = (ARMS_ANIMATION_OT_retarget,)
