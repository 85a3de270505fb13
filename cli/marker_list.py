"""``fit --markers list``: every marker set the fit knows, by the name ``--markers`` takes.

No recording is read: the list is the core's table of sets, each with the
markers it looks for and one line on what it is (docs/marker-sets.md has
their rules and sources).
"""

from __future__ import annotations

from ..core.marker_sets import MARKER_SETS


def listing() -> str:
    """The sets, one paragraph each: name and description, then the markers required."""
    lines = ["auto           each joint centre by the best rule the file's labels allow"
             " (the default)"]
    for marker_set in MARKER_SETS.values():
        lines.append(f"{marker_set.name:<14} {marker_set.description}")
        lines.append(f"{'':<14} requires: {marker_set.requires}")
    lines.append("MAP.toml       your own mapping file: node -> rule and markers"
                 " (docs/marker-sets.md)")
    return "\n".join(lines)
