"""A user's marker set from a TOML mapping file (``docs/marker-sets.md``).

Node -> one rule over the file's own labels, and optionally ``up``, the lab's
vertical. Checked whole before any point is computed: a mistake is refused with
one line naming the file and the entry.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from .errors import ArmsAnimationError
from .rules import RULES
from .skeleton import INDEX, LABELS, NODES

UPS = ("+X", "-X", "+Y", "-Y", "+Z", "-Z")


@dataclass(frozen=True)
class Mapping:
    """``nodes``: node -> its one candidate ``(name, rule, inputs, approximate)``, empty when
    the file only gives ``up`` (the lab's vertical, ``"+Y"`` ..., or None)."""

    name: str
    nodes: dict[str, tuple] = field(default_factory=dict)
    up: str | None = None


def load_mapping(path: str | Path) -> Mapping:
    """A user's marker set from TOML: its name, node -> one rule, and the lab's vertical.

    ``up`` (e.g. ``"+Y"``) says which way is up in a lab whose file does not say
    (no POINT:Y_SCREEN); None leaves the file's own (see ``docs/marker-sets.md``).
    A file with ``up`` and no ``[nodes]`` only corrects the vertical: the marker
    set is then chosen from the labels, as with "auto".
    """
    path = Path(path)
    where = str(path)
    if path.exists() and not path.is_file():  # a FIFO would block the read for ever
        raise ArmsAnimationError(f"{where}: is not a regular file (a directory, a pipe or a"
                                 " device), not a mapping file", option="markers")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as error:
        raise ArmsAnimationError(f"{where}: cannot read the mapping file ({error.strerror})",
                                 option="markers") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as error:
        raise ArmsAnimationError(f"{where}: not a valid TOML mapping file ({error})",
                                 option="markers") from None
    name = data.get("name", path.stem)
    up = data.get("up")
    if up is not None and (not isinstance(up, str)
                           or up.strip().upper() not in UPS):
        raise ArmsAnimationError(f"{where}: up = {up!r} must be one of +X -X +Y -Y +Z -Z"
                                 " (the lab's vertical)", option="markers")
    nodes = data.get("nodes")
    if up is not None and nodes is None and isinstance(name, str):
        return Mapping(name, {}, up.strip().upper())
    if not isinstance(name, str) or not isinstance(nodes, dict) or not nodes:
        raise ArmsAnimationError(f"{where}: a mapping file needs a [nodes] table, or an"
                                 " up = \"+Y\" ... alone (and optionally a name string)",
                                 option="markers")
    by_label = {label: node for node, label in zip(NODES, LABELS, strict=True)}
    table: dict[str, tuple] = {}
    for key, entry in nodes.items():
        node = by_label.get(key, key)
        if node not in INDEX:
            raise ArmsAnimationError(f"{where}: nodes.{key}: not one of our nodes"
                                     f" ({', '.join(NODES)} or {', '.join(LABELS)})",
                                     option="markers")
        if isinstance(entry, str):
            entry = {"rule": "marker", "markers": [entry]}
        if not isinstance(entry, dict):
            raise ArmsAnimationError(f"{where}: nodes.{key}: give a marker label or a table"
                                     " {rule = ..., markers = [...]}", option="markers")
        rule, inputs = entry.get("rule", "marker"), entry.get("markers")
        if rule not in RULES:
            raise ArmsAnimationError(f"{where}: nodes.{key}: unknown rule {rule!r}"
                                     f" (one of {', '.join(RULES)})", option="markers")
        count = RULES[rule].inputs
        if (not isinstance(inputs, list) or not all(isinstance(i, str) for i in inputs)
                or (count is not None and len(inputs) != count)
                or (count is None and len(inputs) < 2)):
            wanted = f"{count}" if count is not None else "two or more"
            raise ArmsAnimationError(f"{where}: nodes.{key}: rule {rule} takes {wanted} marker"
                                     " labels in a list", option="markers")
        inputs = ["@" + by_label.get(i[1:], i[1:]) if i.startswith("@") else i for i in inputs]
        table[node] = ((name, rule, tuple(inputs), bool(entry.get("approximate", False))),)
    return Mapping(name, table, None if up is None else up.strip().upper())
