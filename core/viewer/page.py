"""One self-contained HTML page of a :class:`Scene`: the page, its style, its script, its data.

The arrays travel as base64 of little-endian float32 (a third larger than
the bytes, a fraction of the text of the numbers); everything else as JSON
inside ``<script type="application/json">`` with ``<``, ``>``, ``&`` and every
non-ASCII character written as ``\\uXXXX``, so no label can close the element or
open another. The Content-Security-Policy lets only this page's own script and
style run (by their SHA-256) and allows no request to any address.
"""

from __future__ import annotations

import base64
import hashlib
import json
import re
from importlib import resources

import numpy as np

from .scene import Scene

_PLACEHOLDER = re.compile(r"%%([A-Z]+)%%")
_JSON_ESCAPES = {"<": "\\u003c", ">": "\\u003e", "&": "\\u0026"}


def packed(values: np.ndarray) -> str:
    """``values`` as base64 of little-endian float32 (NaN stays NaN: a gap)."""
    return base64.b64encode(np.ascontiguousarray(values, dtype="<f4").tobytes()).decode("ascii")


def script_json(value) -> str:
    """JSON that is safe as the text of a ``<script>`` element, whatever its strings hold."""
    text = json.dumps(value, ensure_ascii=True, allow_nan=False, separators=(",", ":"))
    return re.sub(r"[<>&]", lambda m: _JSON_ESCAPES[m.group(0)], text)


def bounds(scene: Scene) -> tuple[list[float], float]:
    """Centre and radius (world axes, metres) of what is drawn, outliers aside."""
    world = scene.lab_to_world
    chunks = [g.positions.reshape(-1, 3) for g in scene.groups]
    chunks += [p.corners for p in scene.plates]
    points = np.concatenate(chunks) if chunks else np.zeros((0, 3))
    points = points[np.isfinite(points).all(axis=1)]
    if len(points) > 200_000:  # a sample is enough for a view's extent
        points = points[:: len(points) // 200_000]
    if not len(points):
        return [0.0, 0.0, 1.0], 1.0
    points = points @ world.T
    low, high = np.percentile(points, [1, 99], axis=0)
    centre = (low + high) / 2
    radius = float(max(np.linalg.norm(high - low) / 2, 0.25))
    return [float(v) for v in centre], radius


def scene_data(scene: Scene) -> dict:
    """The page's data: plain JSON, the arrays packed."""
    centre, radius = bounds(scene)
    return {
        "title": scene.title, "rate": scene.rate, "firstFrame": scene.first_frame,
        "frames": scene.frames, "labToWorld": [float(v) for v in scene.lab_to_world.ravel()],
        "bounds": {"centre": centre, "radius": radius},
        "groups": [{"name": g.name, "labels": list(g.labels),
                    "descriptions": list(g.descriptions), "positions": packed(g.positions),
                    "segments": [list(s) for s in g.segments]} for g in scene.groups],
        "curves": [{"label": c.label, "unit": c.unit, "group": c.group,
                    "values": packed(c.values)} for c in scene.curves],
        "events": [{"context": e.context, "label": e.label, "frame": e.frame}
                   for e in scene.events],
        "plates": [{"number": p.number, "type": p.plate_type,
                    "corners": [float(v) for v in p.corners.ravel()],
                    "force": packed(p.force), "cop": packed(p.cop)} for p in scene.plates],
        "warnings": list(scene.warnings),
    }


def _asset(name: str) -> str:
    return resources.files(__package__).joinpath(name).read_text(encoding="utf-8")


def _sha256(text: str) -> str:
    return "'sha256-" + base64.b64encode(hashlib.sha256(text.encode()).digest()).decode() + "'"


def build_page(scene: Scene, version: str = "") -> str:
    """The whole HTML page of ``scene``."""
    script, style = _asset("viewer.js"), _asset("viewer.css")
    if "</" in script or "</" in style:
        raise AssertionError("the viewer's script or style would close its own element")
    csp = (f"default-src 'none'; script-src {_sha256(script)}; style-src {_sha256(style)}; "
           "img-src 'none'; connect-src 'none'; base-uri 'none'; form-action 'none'")
    parts = {"CSP": csp, "VERSION": re.sub(r"[^\w.+-]", "", version), "STYLE": style,
             "SCRIPT": script, "DATA": script_json(scene_data(scene))}
    # one pass over the template: nothing put in is looked at again
    return _PLACEHOLDER.sub(lambda m: parts[m.group(1)], _asset("page.html"))
