"""A stand-in for Blender's UILayout, to draw the add-on's panel and menu entries in a test."""

from __future__ import annotations

import bpy


class Layout:
    """Keeps every label, property and operator drawn; with ``strict``, checks each one exists."""

    def __init__(self, log: list, strict: bool = True) -> None:
        self.log, self.strict = log, strict

    def __getattr__(self, name):
        return lambda *args, **kwargs: self

    def label(self, text="", **kwargs):
        self.log.append(text)

    def prop(self, data, name, **kwargs):
        assert not self.strict or name in data.bl_rna.properties, name
        self.log.append(name)

    def operator(self, idname, **kwargs):
        module, name = idname.split(".")
        assert not self.strict or hasattr(getattr(bpy.ops, module), name), idname
        self.log.append(idname)
        return type("Options", (), {})()


def drawn(menu_or_panel, strict: bool = True) -> list:
    """What ``menu_or_panel.draw`` puts on the screen, as Blender would call it."""
    log: list = []
    menu_or_panel.draw(type("Layout", (), {"layout": Layout(log, strict)})(), bpy.context)
    return log


def menu_entries(menu, idname: str) -> int:
    """How many times ``menu`` (File > Import, File > Export ...), as drawn, offers ``idname``."""
    return drawn(menu, strict=False).count(idname)
