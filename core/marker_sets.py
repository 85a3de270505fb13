"""Marker sets as data: which markers make which joint centre by which rule (SPEC section 11).

Each of the 15 nodes has a list of candidate rules, best first; a candidate
is ``(set, rule, inputs, approximate)``, its inputs marker roles (Plug-in
Gait names, each with the aliases other sets use), ``A+B`` for a mid-point
of two roles, or ``@node`` for a joint centre made before. Per node the first
candidate the file allows is taken (or, with a named set, the first of that
set), and the report says which rule made each node. A user's mapping file
(TOML, ``docs/marker-sets.md``) is one more such table.
"""

from __future__ import annotations

import difflib
import re
import tomllib
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from . import joint_centres as jc
from .errors import ArmsAnimationError
from .joint_centres import MARKER_SETS, JointCentres
from .skeleton import INDEX, LABELS, NODES

if TYPE_CHECKING:
    from .c3d import Recording

__all__ = ["MARKER_SETS", "JointCentres", "centres_from_markers", "load_mapping"]

_SIDES = (("left", "L", "R"), ("right", "R", "L"))
_UNIQUE_SUFFIX = re.compile(r"[\s_#.(\-]+\d+\)?$")

# Role -> the labels it goes by, tried in order ("{S}" = L or R). "X[medial]" is a point
# labelled X whose DESCRIPTIONS entry says "medial" (Motion Analysis's Gait.c3d).
_ALIAS_TEMPLATES: dict[str, tuple[str, ...]] = {
    "{S}ASI": ("{S}ASI", "{S}_IAS", "{S}ASIS"),
    "{S}PSI": ("{S}PSI", "{S}_IPS", "{S}PSIS"),
    "SACR": ("SACR", "VSAC", "SACRUM", "LPSI+RPSI"),
    "C7": ("C7", "CV7"),
    "T10": ("T10", "TV10", "TV8", "T8"),
    "CLAV": ("CLAV", "IJ", "SNJ"),
    "STRN": ("STRN", "PX", "SXS"),
    "{S}FHD": ("{S}FHD", "{S}_HDF"),
    "{S}BHD": ("{S}BHD", "{S}_HDB"),
    "{S}KNE": ("{S}KNE", "{S}_FLE", "{S}LFC", "{S}LEK"),
    "{S}KNM": ("{S}KNM", "{S}_FME", "{S}MFC", "{S}MEK", "{S}MKN", "{S}KNE[medial]"),
    "{S}ANK": ("{S}ANK", "{S}_FAL", "{S}LMA", "{S}LMAL", "{S}LM"),
    "{S}MED": ("{S}MED", "{S}_TAM", "{S}MMA", "{S}MMAL", "{S}MM", "{S}ANK[medial]"),
    "{S}SAJ": ("{S}_SAJ",),
    "{S}ELB": ("{S}ELB", "{S}_HLE", "{S}LEE", "{S}LEL"),
    "{S}ELM": ("{S}_HME", "{S}MELB", "{S}MEE", "{S}MEL", "{S}ELB[medial]"),
    "{S}RSP": ("{S}_RSP",),
    "{S}USP": ("{S}_UHE", "{S}_USP"),
}
ALIASES: dict[str, tuple[str, ...]] = {
    key.format(S=s): tuple(v.format(S=s) for v in values)
    for key, values in _ALIAS_TEMPLATES.items() for s in "LR"
}

_PELVIS = ("LASI", "RASI", "SACR")
_THORAX = ("CLAV", "STRN", "C7", "T10")

# Limb joint -> candidates, best first. "{side}" = left or right; "{O}" = the other side.
_LIMB_TEMPLATES: dict[str, tuple[tuple[str, str, tuple[str, ...], bool], ...]] = {
    "hip": (
        ("joint-centres", "marker", ("{S}HJC",), False),
        ("pig-outputs", "marker", ("{S}FEP",), False),
        ("plug-in-gait", "davis_hip", _PELVIS, False),
        ("midpoints", "harrington_hip", _PELVIS, False),
        ("lateral", "harrington_hip", _PELVIS, False),
    ),
    "knee": (
        ("joint-centres", "marker", ("{S}KJC",), False),
        ("pig-outputs", "marker", ("{S}FEO",), False),
        ("plug-in-gait", "pig_knee", ("{S}THI", "@{side}_hip", "{S}KNE"), False),
        ("midpoints", "midpoint", ("{S}KNE", "{S}KNM"), False),
        ("lateral", "marker", ("{S}KNE",), True),
    ),
    "ankle": (
        ("joint-centres", "marker", ("{S}AJC",), False),
        ("pig-outputs", "marker", ("{S}TIO",), False),
        ("plug-in-gait", "pig_ankle", ("{S}TIB", "@{side}_knee", "{S}ANK"), False),
        ("midpoints", "midpoint", ("{S}ANK", "{S}MED"), False),
        ("lateral", "marker", ("{S}ANK",), True),
    ),
    "shoulder": (
        ("joint-centres", "marker", ("{S}SJC",), False),
        ("pig-outputs", "marker", ("{S}CLO",), False),
        ("pig-outputs", "marker", ("{S}HUP",), False),
        ("plug-in-gait", "pig_shoulder", (*_THORAX, "{S}SHO"), False),
        ("midpoints", "rab_shoulder", ("{S}SAJ", "{O}SAJ", *_THORAX), True),
        ("lateral", "marker", ("{S}SHO",), True),
        ("lateral", "marker", ("{S}SAJ",), True),
    ),
    "elbow": (
        ("joint-centres", "marker", ("{S}EJC",), False),
        ("pig-outputs", "marker", ("{S}HUO",), False),
        ("plug-in-gait", "pig_elbow", ("@{side}_shoulder", "{S}ELB", "{S}WRA", "{S}WRB"), False),
        ("midpoints", "midpoint", ("{S}ELB", "{S}ELM"), False),
        ("lateral", "marker", ("{S}ELB",), True),
    ),
    "wrist": (
        ("joint-centres", "marker", ("{S}WJC",), False),
        ("pig-outputs", "marker", ("{S}RAO",), False),
        ("plug-in-gait", "pig_wrist", ("@{side}_elbow", "{S}WRA", "{S}WRB"), False),
        ("midpoints", "midpoint", ("{S}RSP", "{S}USP"), False),
        ("lateral", "marker", ("{S}WRI",), True),
        ("lateral", "midpoint", ("{S}WRA", "{S}WRB"), True),
    ),
}

# Midline nodes: the same rules whichever set gives the limbs ("midline"), SPEC 11.
_MIDLINE: dict[str, tuple[tuple[str, str, tuple[str, ...], bool], ...]] = {
    "back": (
        ("joint-centres", "marker", ("BACK",), False),
        ("midline", "pelvis_back", _PELVIS, False),
    ),
    "neck": (
        ("joint-centres", "marker", ("NECK",), False),
        ("midline", "midpoint", ("@left_shoulder", "@right_shoulder"), False),
    ),
    "head": (
        ("joint-centres", "marker", ("HEAD",), False),
        ("midline", "mean", ("LFHD", "RFHD", "LBHD", "RBHD"), False),
        ("midline", "marker", ("HEDO",), False),
    ),
}


def _expand() -> dict[str, tuple[tuple[str, str, tuple[str, ...], bool], ...]]:
    table = dict(_MIDLINE)
    for joint, rows in _LIMB_TEMPLATES.items():
        for side, s, o in _SIDES:
            table[f"{side}_{joint}"] = tuple(
                (name, rule, tuple(i.format(S=s, O=o, side=side) for i in inputs), approx)
                for name, rule, inputs, approx in rows
            )
    return table


CANDIDATES = _expand()

# Evaluation order: a rule's "@node" inputs come before it.
_ORDER = tuple(
    f"{side}_{joint}" for side in ("left", "right") for joint in ("hip", "knee", "ankle")
) + tuple(
    f"{side}_{joint}" for side in ("left", "right") for joint in ("shoulder", "elbow", "wrist")
) + ("back", "neck", "head")

# The rules a mapping file may name, with how many inputs each takes (None: two or more).
RULE_INPUTS: dict[str, int | None] = {
    "marker": 1, "midpoint": 2, "mean": None, "pelvis_back": 3, "harrington_hip": 3,
    "davis_hip": 3, "pig_knee": 3, "pig_ankle": 3, "pig_shoulder": 5, "pig_elbow": 4,
    "pig_wrist": 3, "rab_shoulder": 6,
}

_RULE_TEXT = {
    "midpoint": "midpoint of {0} and {1}",
    "mean": "mean of {all}",
    "pelvis_back": "half-way from mid-ASIS to the sacrum ({all})",
    "davis_hip": "Davis 1991 hip regression ({all})",
    "harrington_hip": "Harrington 2007 hip regression ({all})",
    "pig_knee": "Plug-in Gait chord ({all})",
    "pig_ankle": "Plug-in Gait chord ({all})",
    "pig_shoulder": "Plug-in Gait shoulder ({all})",
    "pig_elbow": "Plug-in Gait elbow chord ({all})",
    "pig_wrist": "Plug-in Gait wrist ({all})",
    "rab_shoulder": "Rab 2002: 17 % of the acromion distance below {0} ({all})",
}
_MARKER_TEXT = {
    "joint-centres": "joint centre {0}",
    "pig-outputs": "Plug-in Gait output {0}",
    "lateral": "single marker {0}",
}

_LOOKED_FOR = (
    "our joint centres (BACK LHJC ... RWJC)",
    "Plug-in Gait outputs (LFEP LFEO LTIO LCLO LHUO LRAO)",
    "Plug-in Gait markers (LASI RASI LPSI/SACR LTHI LKNE LTIB LANK C7 T10 CLAV STRN LSHO"
    " LELB LWRA LWRB)",
    "medial/lateral landmarks (L_IAS L_FLE L_FME L_FAL L_TAM L_HLE L_HME L_RSP L_UHE)",
    "lateral markers (LKNE LANK LSHO LELB LWRI)",
)


def _is_medial(description: str) -> bool:
    """A DESCRIPTIONS entry such as "R.Knee.Medial" or "L knee med"."""
    return bool({"medial", "med"} & set(re.split(r"[^a-z]+", description.lower())))


class _Markers:
    """The recording's markers by label: subject prefixes dropped, case ignored."""

    def __init__(self, recording: Recording, warnings: list[str]) -> None:
        self.recording = recording
        types, descriptions = recording.types, recording.descriptions
        prefixes: dict[str, int] = {}
        for label in recording.labels:
            if ":" in label:
                prefix = label.rsplit(":", 1)[0]
                prefixes[prefix] = prefixes.get(prefix, 0) + 1
        chosen = max(prefixes, key=prefixes.get) if prefixes else None
        if len(prefixes) > 1:
            others = ", ".join(p for p in prefixes if p != chosen)
            warnings.append(f"several subjects' markers in the file: using {chosen}'s"
                            f" (not {others})")
        self._found: dict[str, tuple[np.ndarray, str] | None] = {}
        self.entries: list[tuple[str, str, str, int]] = []   # (key, label, description, index)
        self.by_key: dict[str, list[tuple[str, str, str, int]]] = {}
        for i, label in enumerate(recording.labels):
            prefix, _, base = label.rpartition(":")
            if types[i] != "marker" or (prefix and prefix != chosen):
                continue
            entry = (base.strip().upper(), label, descriptions[i], i)
            self.entries.append(entry)
            # A duplicate the reader made unique (RKNE_2) still answers to RKNE.
            stripped = _UNIQUE_SUFFIX.sub("", entry[0])
            for key in {entry[0], stripped}:
                self.by_key.setdefault(key, []).append(entry)

    def _lookup(self, name: str) -> tuple[int, str] | None:
        medial = name.endswith("[medial]")
        base = name.removesuffix("[medial]").strip().upper()
        matches = [e for e in self.by_key.get(base, ())
                   if _is_medial(e[2]) == medial and self._sampled(e[3])]
        if not matches:
            return None
        best = min(matches, key=lambda e: e[0] != base)
        text = f"{best[1]} ({best[2]})" if medial else best[1]
        return best[3], text

    def _sampled(self, index: int) -> bool:
        """Whether a point holds at least one sample (a label alone does not make a marker)."""
        return bool(np.isfinite(self.recording.points[:, index, 0]).any())

    def find(self, role: str) -> tuple[np.ndarray, str] | None:
        """The points of a role (or of one of its aliases, or a mid-point ``A+B``), and its name."""
        if role not in self._found:
            self._found[role] = self._find(role)
        return self._found[role]

    def _find(self, role: str) -> tuple[np.ndarray, str] | None:
        for name in ALIASES.get(role, (role,)):
            if "+" in name:
                parts = [self.find(p) for p in name.split("+")]
                if all(parts):
                    return (jc.midpoint(parts[0][0], parts[1][0]),
                            f"mid-point of {parts[0][1]} and {parts[1][1]}")
                continue
            found = self._lookup(name)
            if found:
                return np.ascontiguousarray(self.recording.points[:, found[0]]), found[1]
        return None

    def labels(self) -> list[str]:
        return [e[1] for e in self.entries if self._sampled(e[3])]

    def absent(self, name: str) -> str:
        """Why ``name`` finds no points: a label with no samples, or no such label (a typo?)."""
        base = name.removesuffix("[medial]").strip().upper()
        if base in self.by_key:
            return "has no samples in this file"
        near = difflib.get_close_matches(base, list(self.by_key), n=3)
        hint = f" (nearest: {', '.join(self.by_key[k][0][1] for k in near)})" if near else ""
        return f"is not a marker label of this file{hint}"


class _Measurements:
    """PROCESSING subject measurements in metres; 0 counts as not measured (Nexus writes 0)."""

    def __init__(self, recording: Recording, markers: _Markers, marker_diameter: float | None,
                 warnings: list[str]) -> None:
        self.recording, self.markers, self.warnings = recording, markers, warnings
        self.diameter = marker_diameter
        self._radius: float | None = None

    def raw(self, name: str) -> float | None:
        """PROCESSING:name as the file gives it (mm, degrees); None where missing or 0."""
        value = self.recording.parameter("PROCESSING", name)
        try:
            number = float(np.asarray(value, dtype=float).ravel()[0])
        except (TypeError, ValueError, IndexError):
            return None
        return number if np.isfinite(number) and number != 0 else None

    def get(self, name: str) -> float | None:
        """A length from PROCESSING (millimetres in the file) in metres; None where missing or 0."""
        number = self.raw(name)
        return None if number is None else number / 1000.0

    def missing(self, name: str) -> str:
        value = self.recording.parameter("PROCESSING", name)
        return (f"PROCESSING:{name} is missing" if value is None
                else f"PROCESSING:{name} is 0 (not measured)")

    def radius(self) -> float:
        """Marker radius: MarkerDiameter/2, else |TRXO - CLAV| else 7 mm (warned)."""
        if self._radius is None:
            if self.diameter is not None:
                self._radius = self.diameter / 2.0
            elif (diameter := self.get("MarkerDiameter")) is not None:
                self._radius = diameter / 2.0
            else:
                trxo, clav = self.markers.find("TRXO"), self.markers.find("CLAV")
                gap = (np.linalg.norm(trxo[0] - clav[0], axis=-1) if trxo and clav
                       else np.array([np.nan]))
                if np.isfinite(gap).any():
                    self._radius = float(np.nanmedian(gap))
                else:
                    self._radius = 0.007
                    self.warnings.append("no marker diameter in the file (PROCESSING:"
                                         "MarkerDiameter, or TRXO and CLAV): 14 mm assumed")
        return self._radius


def _median_distance(a: np.ndarray, b: np.ndarray) -> float:
    d = np.linalg.norm(a - b, axis=-1)
    return float(np.nanmedian(d)) if np.isfinite(d).any() else float("nan")


class _Evaluator:
    """Applies the rules; knows which subject measurements each needs and their fallbacks."""

    def __init__(self, markers: _Markers, measurements: _Measurements, forced: bool,
                 warnings: list[str]) -> None:
        self.markers, self.m, self.forced, self.warnings = markers, measurements, forced, warnings
        self._said: set[str] = set()

    def warn(self, text: str) -> None:
        if text not in self._said:
            self._said.add(text)
            self.warnings.append(text)

    def leg_length(self) -> float | None:
        """Mean of L/RLegLength; else (a named Plug-in Gait set) ASIS to medial malleolus."""
        given = [v for v in (self.m.get("LLegLength"), self.m.get("RLegLength")) if v]
        if given:
            return sum(given) / len(given)
        if not self.forced:
            return None
        lengths = []
        for s in "LR":
            asis = self.markers.find(f"{s}ASI")
            ankle = self.markers.find(f"{s}MED") or self.markers.find(f"{s}ANK")
            if asis and ankle:
                lengths.append(_median_distance(asis[0], ankle[0]))
        lengths = [v for v in lengths if np.isfinite(v)]
        if not lengths:
            return None
        value = sum(lengths) / len(lengths)
        self.warn(f"no PROCESSING:LLegLength or RLegLength (missing or 0): leg length"
                  f" {value * 1000:.0f} mm from ASIS to ankle markers (median over frames)")
        return value

    def first_usable(self, node: str, candidates, positions: np.ndarray, rules: dict,
                     approximate: set, mapping_name: str | None = None):
        """The first candidate the file allows: ``(set, positions, rule text, approximate)``."""
        side = node.split("_")[0]
        for name, rule, inputs, approx in candidates:
            points, texts = [], []
            for role in inputs:
                if role.startswith("@"):
                    if role[1:] not in rules:
                        break
                    points.append(positions[:, INDEX[role[1:]]])
                    texts.append(_node_label(role[1:]))
                    approx = approx or role[1:] in approximate
                    continue
                hit = self.markers.find(role)
                if hit is None:
                    if name == mapping_name:
                        self.warn(f"{_node_label(node)}: the mapping's marker {role!r}"
                                  f" {self.markers.absent(role)}")
                    break
                points.append(hit[0])
                texts.append(hit[1])
            else:
                reason = self.usable(rule, side)
                if reason:
                    self.warn(f"{_node_label(node)} not by the"
                              f" {_RULE_TEXT[rule].split(' (')[0]}: {reason}")
                    continue
                with np.errstate(invalid="ignore", divide="ignore"):
                    value = self.apply(rule, points, side)
                return name, value, _describe(name, rule, texts), approx
        return None

    def usable(self, rule: str, side: str) -> str | None:
        """Why a rule cannot be used on this file (a missing measurement), or None."""
        s = side[0].upper()
        width = {"pig_knee": "KneeWidth", "pig_ankle": "AnkleWidth",
                 "pig_shoulder": "ShoulderOffset", "pig_elbow": "ElbowWidth",
                 "pig_wrist": "WristWidth"}.get(rule)
        if width and self.m.get(f"{s}{width}") is None:
            return self.m.missing(f"{s}{width}")
        if rule == "davis_hip" and self.leg_length() is None:
            return "no PROCESSING:LLegLength or RLegLength (missing or 0)"
        return None

    def apply(self, rule: str, p: list[np.ndarray], side: str) -> np.ndarray:
        s = side[0].upper()
        if rule == "marker":
            return p[0]
        if rule == "midpoint":
            return jc.midpoint(p[0], p[1])
        if rule == "mean":
            return jc.mean_point(*p)
        if rule == "pelvis_back":
            return jc.pelvis_back(*p)
        if rule == "harrington_hip":
            width = _median_distance(p[0], p[1])
            depth = _median_distance(jc.midpoint(p[0], p[1]), p[2])
            return jc.harrington_hip(*p, side, pelvis_width=width, pelvis_depth=depth)
        if rule == "davis_hip":
            return self._davis(p, side)
        r = self.m.radius()
        if rule == "pig_knee":
            return jc.pig_knee(*p, knee_width=self.m.get(f"{s}KneeWidth"), marker_radius=r)
        if rule == "pig_ankle":
            torsion = self.m.raw(f"{s}TibialTorsion")
            if torsion:
                self.warn(f"PROCESSING:{s}TibialTorsion is {torsion:g}: not applied (the"
                          f" ankle centre is Plug-in Gait's chord without it)")
            return jc.pig_ankle(*p, ankle_width=self.m.get(f"{s}AnkleWidth"), marker_radius=r)
        if rule == "pig_shoulder":
            origin, x, _, _ = jc.pig_thorax(*p[:4], r)
            return jc.pig_shoulder(origin, x, p[4], side,
                                   shoulder_offset=self.m.get(f"{s}ShoulderOffset"),
                                   marker_radius=r)
        if rule == "pig_elbow":
            return jc.pig_elbow(*p, side, elbow_width=self.m.get(f"{s}ElbowWidth"),
                                marker_radius=r)
        if rule == "pig_wrist":
            return jc.pig_wrist(*p, side, wrist_width=self.m.get(f"{s}WristWidth"),
                                marker_radius=r)
        if rule == "rab_shoulder":
            _, _, _, down = jc.pig_thorax(*p[2:6], 0.0)
            return jc.rab_shoulder(p[0], p[1], -down)
        raise ValueError(rule)

    def _davis(self, p: list[np.ndarray], side: str) -> np.ndarray:
        s = side[0].upper()
        leg = self.leg_length()
        inter_asis = self.m.get("InterAsisDistance")
        if inter_asis is None:
            inter_asis = _median_distance(p[0], p[1])
            self.warn(f"{self.m.missing('InterAsisDistance')}: {inter_asis * 1000:.1f} mm"
                      " measured between the ASIS markers (median over frames)")
        trochanter = self.m.get(f"{s}AsisTrocanterDistance")
        if trochanter is None:
            trochanter = jc.davis_asis_trochanter(leg)
            self.warn(f"{self.m.missing(f'{s}AsisTrocanterDistance')}: "
                      f"{trochanter * 1000:.2f} mm from the leg length (0.1288 LL - 48.56 mm)")
        return jc.davis_hip(*p, side, leg_length=leg, asis_trochanter=trochanter,
                            inter_asis=inter_asis, marker_radius=self.m.radius())


def _describe(name: str, rule: str, texts: list[str]) -> str:
    if rule == "marker":
        return _MARKER_TEXT.get(name, "marker {0}").format(*texts)
    return _RULE_TEXT[rule].format(*texts, all=", ".join(texts))


def _node_label(name: str) -> str:
    return LABELS[INDEX[name]]


def load_mapping(path: str | Path) -> tuple[str, dict[str, tuple], str | None]:
    """A user's marker set from TOML: its name, node -> one rule, and the lab's vertical.

    ``up`` (e.g. ``"+Y"``) says which way is up in a lab whose file does not say
    (no POINT:Y_SCREEN); None leaves the file's own (see ``docs/marker-sets.md``).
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
                           or up.strip().upper() not in ("+X", "-X", "+Y", "-Y", "+Z", "-Z")):
        raise ArmsAnimationError(f"{where}: up = {up!r} must be one of +X -X +Y -Y +Z -Z"
                                 " (the lab's vertical)", option="markers")
    nodes = data.get("nodes")
    if not isinstance(name, str) or not isinstance(nodes, dict) or not nodes:
        raise ArmsAnimationError(f"{where}: a mapping file needs a [nodes] table (and"
                                 " optionally a name string)", option="markers")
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
        if rule not in RULE_INPUTS:
            raise ArmsAnimationError(f"{where}: nodes.{key}: unknown rule {rule!r}"
                                     f" (one of {', '.join(RULE_INPUTS)})", option="markers")
        count = RULE_INPUTS[rule]
        if (not isinstance(inputs, list) or not all(isinstance(i, str) for i in inputs)
                or (count is not None and len(inputs) != count)
                or (count is None and len(inputs) < 2)):
            wanted = f"{count}" if count is not None else "two or more"
            raise ArmsAnimationError(f"{where}: nodes.{key}: rule {rule} takes {wanted} marker"
                                     " labels in a list", option="markers")
        inputs = ["@" + by_label.get(i[1:], i[1:]) if i.startswith("@") else i for i in inputs]
        table[node] = ((name, rule, tuple(inputs), bool(entry.get("approximate", False))),)
    return name, table, None if up is None else up.strip().upper()


def centres_from_markers(recording: Recording, markers: str = "auto",
                         marker_diameter: float | None = None) -> JointCentres:
    """The body of :func:`joint_centres.joint_centres`: see there."""
    if marker_diameter is not None and not 0 < marker_diameter < 0.1:
        raise ArmsAnimationError(f"marker diameter {marker_diameter * 1000:g} mm is not a"
                                 " marker's (between 0 and 100 mm)", option="marker_diameter")
    warnings: list[str] = []
    found = _Markers(recording, warnings)
    table, set_name, up = CANDIDATES, None, None
    if markers not in ("auto", *MARKER_SETS):
        if not str(markers).lower().endswith(".toml"):
            raise ArmsAnimationError(
                f"unknown marker set {markers!r}: give auto, {', '.join(MARKER_SETS)}"
                " or a mapping file ending in .toml", option="markers")
        set_name, mapping, up = load_mapping(markers)
        table = {node: mapping.get(node, tuple(c for c in CANDIDATES[node] if c[0] == "midline"))
                 for node in NODES}
    forced = markers != "auto"
    evaluator = _Evaluator(found, _Measurements(recording, found, marker_diameter, warnings),
                           forced=forced, warnings=warnings)
    frames = recording.points.shape[0]
    positions = np.full((frames, len(NODES), 3), np.nan)
    rules: dict[str, str] = {}
    approximate: set[str] = set()
    chosen_sets: list[str] = []
    for node in _ORDER:
        candidates = table[node]
        if markers in MARKER_SETS:
            keep = (markers,) if markers == "joint-centres" else (markers, "midline")
            candidates = tuple(c for c in candidates if c[0] in keep)
        made = evaluator.first_usable(node, candidates, positions, rules, approximate,
                                      mapping_name=set_name)
        if made:
            name, value, text, approx = made
            positions[:, INDEX[node]] = value
            rules[node] = text + (" (approximate)" if approx else "")
            if approx:
                approximate.add(node)
            chosen_sets.append(name)
    if not rules:
        labels = found.labels()
        shown = " ".join(labels[:12]) + (f" ... ({len(labels)} in all)" if len(labels) > 12
                                         else "")
        looked = "the mapping file's markers" if set_name else "; ".join(
            t for t, n in zip(_LOOKED_FOR, MARKER_SETS, strict=True)
            if markers in ("auto", n))
        raise ArmsAnimationError(
            f"{recording.path}: no usable marker set: looked for {looked}; found"
            f" {shown or 'no markers'}", option="markers")
    missing = [_node_label(n) for n in NODES if n not in rules]
    if missing:
        warnings.append(f"no rule of the marker set can make {' '.join(missing)} from this"
                        " file's markers: left missing (NaN)")
    limb_sets = {s for s in chosen_sets if s != "midline"}
    marker_set = set_name or (limb_sets.pop() if len(limb_sets) == 1 else "mixed")
    rules = {node: rules[node] for node in NODES if node in rules}    # skeleton order
    if up is not None and up != recording.y_screen.strip().upper():
        said = ("has no POINT:Y_SCREEN (read as +Z)"
                if recording.parameter("POINT", "Y_SCREEN") is None
                else f"says POINT:Y_SCREEN {recording.y_screen}")
        warnings.append(f"the file {said}; the mapping file's up = {up} is the lab's vertical")
    return JointCentres(positions=positions, rules=rules, approximate=frozenset(approximate),
                        marker_set=marker_set, forward=_forward(found), warnings=tuple(warnings),
                        up=up)


def _forward(found: _Markers) -> np.ndarray | None:
    """The thorax forward, C7/T10 -> CLAV/STRN, from whichever of each pair a frame has."""

    def mean_of(roles: tuple[str, str]) -> np.ndarray | None:
        hits = [h[0] for h in map(found.find, roles) if h]
        if not hits:
            return None
        stack = np.stack(hits)
        count = np.isfinite(stack).all(axis=-1).sum(axis=0)[..., None]
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(count > 0, np.nansum(stack, axis=0) / count, np.nan)

    front, back = mean_of(("CLAV", "STRN")), mean_of(("C7", "T10"))
    if front is None or back is None:
        return None
    return jc.thorax_forward(front, back)
