"""Labels from a file are data: made safe for a text format's header, with one warning.

A C3D label may hold spaces, tabs, commas, quotes or non-ASCII letters; as a
TRC or CSV column name any of them would split or garble the header. Each is
replaced by ``_`` (letters with accents by their plain letter where Unicode
gives one), a name left empty becomes ``POINT``, and duplicates made by the
replacement get ``_2``, ``_3`` ...
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Mapping, Sequence

import numpy as np

_UNSAFE = re.compile(r"[^A-Za-z0-9_.\-]")


def safe_names(labels: Sequence[str], taken: Sequence[str] = ()) -> tuple[list[str], str | None]:
    """The labels as safe names (distinct from each other and from ``taken``); a warning."""
    used = {name.upper() for name in taken}
    out, changed = [], []
    for label in labels:
        plain = unicodedata.normalize("NFKD", str(label)).encode("ascii", "ignore").decode()
        name = _UNSAFE.sub("_", plain.strip()) or "POINT"
        base, count = name, 1
        while name.upper() in used:
            count += 1
            name = f"{base}_{count}"
        used.add(name.upper())
        out.append(name)
        if name != label:
            changed.append(f"{label!r} as {name}")
    warning = None
    if changed:
        warning = (f"{len(changed)} label(s) renamed for the file's header: "
                   + ", ".join(changed[:5]) + (" ..." if len(changed) > 5 else ""))
    return out, warning


def extra_markers(markers: Mapping[str, np.ndarray] | None, taken: Sequence[str]
                  ) -> tuple[list[str], np.ndarray | None, str | None]:
    """A recording's markers to write after ours: their safe names, ``(frames, n, 3)``
    positions (None without markers) and the renaming warning (None if none was renamed)."""
    if not markers:
        return [], None, None
    names, warning = safe_names(list(markers), taken=taken)
    return names, np.stack([np.asarray(v, float) for v in markers.values()], 1), warning
