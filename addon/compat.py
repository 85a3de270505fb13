"""The few places Blender 4.2 to 5.0 differ, kept in this one module (the rest of
the add-on calls these functions and never tests ``bpy.app.version`` itself).

- Older than 4.2: refused (``check_blender``), with the version found and needed.
- Actions: 4.4 brought slots and channelbags (``Action.fcurves`` is gone in
  5.0); 4.2-4.3 keep F-curves on the action itself.
- EEVEE's engine id is ``BLENDER_EEVEE_NEXT`` in 4.2-4.x, ``BLENDER_EEVEE`` in 5.0.
- Video output: 5.0 asks for ``image_settings.media_type = 'VIDEO'`` before
  ``file_format = 'FFMPEG'``.
- Node trees: 4.x makes a material's or world's tree on ``use_nodes = True``;
  5.0 always has one (and deprecates ``use_nodes``).
"""

from __future__ import annotations

import bpy

from ..core.errors import ArmsAnimationError

MIN_BLENDER = (4, 2, 0)  # as blender_manifest.toml's blender_version_min
LAYERED_ACTIONS = bpy.app.version >= (4, 4, 0)


def check_blender(version: tuple[int, ...]) -> None:
    """Refuse a Blender older than ``MIN_BLENDER`` in one line naming both versions."""
    if tuple(version[:3]) < MIN_BLENDER:
        found, needed = (".".join(map(str, v[:3])) for v in (version, MIN_BLENDER))
        raise ArmsAnimationError(f"Arms Animation needs Blender {needed} or newer; "
                                 f"this is Blender {found}")


def engine_id(name: str) -> str:
    """Blender's id of a render engine named WORKBENCH, CYCLES or EEVEE (``options.ENGINES``)."""
    if name == "EEVEE":
        available = {item.identifier for item in
                     bpy.types.RenderSettings.bl_rna.properties["engine"].enum_items}
        return "BLENDER_EEVEE_NEXT" if "BLENDER_EEVEE_NEXT" in available else "BLENDER_EEVEE"
    return {"WORKBENCH": "BLENDER_WORKBENCH", "CYCLES": "CYCLES"}[name]


def node_tree(owner) -> bpy.types.NodeTree:
    """A material's or world's node tree, made first where 4.x has none yet."""
    if owner.node_tree is None:
        owner.use_nodes = True
    return owner.node_tree


def channels(obj: bpy.types.Object, action: bpy.types.Action):
    """Assign ``action`` to ``obj``; return what holds its F-curves and groups.

    That is the slot's channelbag (4.4+) or the action itself (4.2-4.3); both
    have ``.fcurves`` and ``.groups``.
    """
    data = obj.animation_data or obj.animation_data_create()
    data.action = action
    if not LAYERED_ACTIONS:
        return action
    from bpy_extras.anim_utils import action_ensure_channelbag_for_slot

    slot = data.action_slot
    if slot is None:
        slot = action.slots[0] if len(action.slots) else action.slots.new("OBJECT", obj.name)
        data.action_slot = slot
    return action_ensure_channelbag_for_slot(action, slot)


def new_fcurve(bag, data_path: str, index: int, group: str) -> bpy.types.FCurve:
    """One F-curve in the named group, on either action layout."""
    if not LAYERED_ACTIONS:
        return bag.fcurves.new(data_path, index=index, action_group=group)
    fcurve = bag.fcurves.new(data_path, index=index)
    fcurve.group = bag.groups.get(group) or bag.groups.new(group)
    return fcurve


def clear(bag) -> None:
    """Remove every F-curve and group, so re-keying replaces rather than piles up."""
    for fcurve in list(bag.fcurves):
        bag.fcurves.remove(fcurve)
    for group in list(bag.groups):
        bag.groups.remove(group)


def use_video_output(settings: bpy.types.ImageFormatSettings) -> None:
    """Switch an output format to FFMPEG video."""
    if "media_type" in settings.bl_rna.properties:
        settings.media_type = "VIDEO"
    settings.file_format = "FFMPEG"


def use_image_output(settings: bpy.types.ImageFormatSettings, file_format: str = "PNG") -> None:
    if "media_type" in settings.bl_rna.properties:
        settings.media_type = "IMAGE"
    settings.file_format = file_format


def fcurves(obj: bpy.types.Object) -> list[bpy.types.FCurve]:
    """The F-curves animating ``obj`` through its assigned action (and slot)."""
    data = obj.animation_data
    if data is None or data.action is None:
        return []
    if not LAYERED_ACTIONS:
        return list(data.action.fcurves)
    from bpy_extras.anim_utils import action_get_channelbag_for_slot

    bag = action_get_channelbag_for_slot(data.action, data.action_slot)
    return list(bag.fcurves) if bag is not None else []
