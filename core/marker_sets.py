"""Marker sets as data: which markers make which joint centre by which rule.

Each of the 15 nodes has a list of candidate rules, best first; a candidate
is ``(set, rule, inputs, approximate)``, its inputs marker roles (Plug-in
Gait names, each with the aliases other sets use), ``A+B`` for a mid-point
of two roles, or ``@node`` for a joint centre made before. Per node the first
candidate the file allows is taken (or, with a named set, the first of that
set), and the report says which rule made each node. A user's mapping file
(TOML, ``docs/marker-sets.md``, read by ``mapping``) is one more such table.
The rules themselves are in ``rules`` (registry) and ``joint_centres`` (maths).
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .errors import ArmsAnimationError
from .isb_labels import ARM, unsided_arm
from .joint_centres import thorax_forward
from .mapping import HIPS, Mapping, load_mapping
from .rules import RULES
from .skeleton import INDEX, LABELS, NODES
from .vectors import median_distance, midpoint
from .vertical import MODEL_UP, decide

if TYPE_CHECKING:
    from .c3d import Recording

__all__ = ["MARKER_SETS", "JointCentres", "MarkerSet", "joint_centres", "load_mapping"]


@dataclass(frozen=True)
class MarkerSet:
    """A named marker set: ``name`` is what the fit's ``markers`` takes, ``label`` and
    ``description`` what the add-on's dropdown shows, ``requires`` the markers it
    looks for (named when a file has none of them), ``marker_text`` how the report
    names a joint centre taken straight from one of its markers."""

    name: str
    label: str
    description: str
    requires: str
    marker_text: str = "marker {0}"


# The sets ``joint_centres`` accepts for ``markers`` besides "auto" and a mapping file's path,
# in the order "auto" tries them.
MARKER_SETS: dict[str, MarkerSet] = {s.name: s for s in (
    MarkerSet("joint-centres", "Joint centres",
              "Our own 15 labels (a file arms-animation wrote)",
              "our joint centres (BACK LHJC ... RWJC)", "joint centre {0}"),
    MarkerSet("pig-outputs", "Plug-in Gait outputs",
              "The joint centres Vicon Nexus wrote in the file",
              "Plug-in Gait outputs (LFEP LFEO LTIO LCLO LHUO LRAO)",
              "Plug-in Gait output {0}"),
    MarkerSet("plug-in-gait", "Plug-in Gait markers",
              "Plug-in Gait markers and PROCESSING measurements",
              "Plug-in Gait markers (LASI RASI LPSI/SACR LTHI LKNE LTIB LANK C7 T10 CLAV STRN"
              " LSHO LELB LWRA LWRB)"),
    MarkerSet("midpoints", "Medial and lateral",
              "Midpoints of medial and lateral landmarks (IOR, CAST, ISB labels)",
              "medial/lateral landmarks (L_IAS L_FLE L_FME L_FAL L_TAM L_HLE L_HME L_RSP L_UHE,"
              " or ISB's ASISr STER XIPH ACRO_tip EPICl EPICm STYLr STYLu)"),
    MarkerSet("lateral", "Single lateral",
              "Single lateral markers (approximate centres)",
              "lateral markers (LKNE LANK LSHO LELB LWRI)", "single marker {0}"),
    MarkerSet("bts", "BTS / Davis",
              "Davis 1991's protocol as BTS labels it (Y-up lab)",
              "BTS/Davis markers (c7 sacrum r asis l asis r knee 1 r should)",
              "single marker {0}"),
    MarkerSet("motive", "OptiTrack Motive",
              "OptiTrack Motive's baseline clusters (functional hips and shoulders)",
              "OptiTrack/Motive baseline (Skeleton_Hip1-4 Chest1-3 LThigh1-2 LShin1-2 LUArm1-2"
              " LHand1-3 ...)", "single marker {0}"),
)}
MIDLINE = "midline"  # the candidates every limb set shares (back, neck, head)
_FINISHED = ("joint-centres", "pig-outputs")  # sets that read joint centres, not markers


@dataclass(frozen=True)
class JointCentres:
    """The 15 joint centres measured in a recording, and how each was made.

    ``positions`` (frames, 15, 3) metres in the lab frame, skeleton order, NaN
    where missing; ``rules`` node -> the rule that made it; ``approximate`` the
    nodes made by an approximate rule; ``forward`` the thorax's unit forward
    per frame (C7/T10 to CLAV/STRN), None when the file has no such markers.
    """

    positions: np.ndarray
    rules: dict[str, str]
    approximate: frozenset[str]
    marker_set: str
    forward: np.ndarray | None
    warnings: tuple[str, ...]
    up: str | None = None  # the lab's vertical a mapping file gives; None: the file's Y_SCREEN
    vertical: str = MODEL_UP  # the lab's vertical as decided (``vertical.decide``)


_SIDES = (("left", "L", "R"), ("right", "R", "L"))
_MOTIVE_NAME = re.compile(
    r"^.+_((?:HIP|CHEST|HEAD|[LR](?:SHOULDER|UARM|FARM|HAND|THIGH|SHIN|FOOT|TOE))\d+)$")

# Role -> the labels it goes by, tried in order ("{S}" = L or R). "X[medial]" is a point
# labelled X whose DESCRIPTIONS entry says "medial" (Motion Analysis's Gait.c3d).
_ALIAS_TEMPLATES: dict[str, tuple[str, ...]] = {
    "{S}ASI": ("{S}ASI", "{S}_IAS", "{S}ASIS", "ASIS{S}"),
    "{S}PSI": ("{S}PSI", "{S}_IPS", "{S}PSIS", "PSIS{S}"),
    "SACR": ("SACR", "VSAC", "SACRUM", "LPSI+RPSI"),
    "C7": ("C7", "CV7"),
    "T10": ("T10", "TV10", "TV8", "T8"),
    "CLAV": ("CLAV", "IJ", "SNJ", "STER"),
    "STRN": ("STRN", "PX", "SXS", "XIPH"),
    "{S}FHD": ("{S}FHD", "{S}_HDF"),
    "{S}BHD": ("{S}BHD", "{S}_HDB"),
    "{S}KNE": ("{S}KNE", "{S}_FLE", "{S}LFC", "{S}LEK"),
    "{S}KNM": ("{S}KNM", "{S}_FME", "{S}MFC", "{S}MEK", "{S}MKN", "{S}KNE[medial]"),
    "{S}ANK": ("{S}ANK", "{S}_FAL", "{S}LMA", "{S}LMAL", "{S}LM"),
    "{S}MED": ("{S}MED", "{S}_TAM", "{S}MMA", "{S}MMAL", "{S}MM", "{S}ANK[medial]"),
    "{S}SAJ": ("{S}_SAJ", "{S}_ACRO_TIP", "{S}ACRO_TIP", "ACRO_TIP_{S}"),
    "{S}ELB": ("{S}ELB", "{S}_HLE", "{S}LEE", "{S}LEL", "{S}_EPICL", "{S}EPICL", "EPICL_{S}"),
    "{S}ELM": ("{S}_HME", "{S}MELB", "{S}MEE", "{S}MEL", "{S}ELB[medial]", "{S}_EPICM",
               "{S}EPICM", "EPICM_{S}"),
    "{S}RSP": ("{S}_RSP", "{S}_STYLR", "{S}STYLR", "STYLR_{S}"),
    "{S}USP": ("{S}_UHE", "{S}_USP", "{S}_STYLU", "{S}STYLU", "STYLU_{S}"),
}
ALIASES: dict[str, tuple[str, ...]] = {
    key.format(S=s): tuple(v.format(S=s) for v in values)
    for key, values in _ALIAS_TEMPLATES.items() for s in "LR"
}

_PELVIS = ("LASI", "RASI", "SACR")
_THORAX = ("CLAV", "STRN", "C7", "T10")
_BTS_PELVIS = ("L ASIS", "R ASIS", "SACRUM")  # BTS's labels, lower case in its files
_MOTIVE_PELVIS = ("HIP1", "HIP2", "HIP3+HIP4")  # front left, front right, the back pair

# Limb joint -> candidates, best first. "{side}" = left or right; "{O}" = the other side.
_LIMB_TEMPLATES: dict[str, tuple[tuple[str, str, tuple[str, ...], bool], ...]] = {
    "hip": (
        ("joint-centres", "marker", ("{S}HJC",), False),
        ("pig-outputs", "marker", ("{S}FEP",), False),
        ("plug-in-gait", "davis_hip", _PELVIS, False),
        ("midpoints", "harrington_hip", _PELVIS, False),
        ("lateral", "harrington_hip", _PELVIS, False),
        ("bts", "harrington_hip", _BTS_PELVIS, False),
        ("motive", "harrington_hip", _MOTIVE_PELVIS, True),
    ),
    "knee": (
        ("joint-centres", "marker", ("{S}KJC",), False),
        ("pig-outputs", "marker", ("{S}FEO",), False),
        ("plug-in-gait", "pig_knee", ("{S}THI", "@{side}_hip", "{S}KNE"), False),
        ("midpoints", "midpoint", ("{S}KNE", "{S}KNM"), False),
        ("lateral", "marker", ("{S}KNE",), True),
        ("bts", "marker", ("{S} KNEE 1",), True),
        ("motive", "marker", ("{S}THIGH2",), True),
    ),
    "ankle": (
        ("joint-centres", "marker", ("{S}AJC",), False),
        ("pig-outputs", "marker", ("{S}TIO",), False),
        ("plug-in-gait", "pig_ankle", ("{S}TIB", "@{side}_knee", "{S}ANK"), False),
        ("midpoints", "midpoint", ("{S}ANK", "{S}MED"), False),
        ("lateral", "marker", ("{S}ANK",), True),
        ("motive", "marker", ("{S}SHIN2",), True),
    ),
    "shoulder": (
        ("joint-centres", "marker", ("{S}SJC",), False),
        ("pig-outputs", "marker", ("{S}CLO",), False),
        ("pig-outputs", "marker", ("{S}HUP",), False),
        ("plug-in-gait", "pig_shoulder", (*_THORAX, "{S}SHO"), False),
        ("midpoints", "rab_shoulder", ("{S}SAJ", "{O}SAJ", *_THORAX), True),
        ("lateral", "marker", ("{S}SHO",), True),
        ("lateral", "marker", ("{S}SAJ",), True),
        ("bts", "rab_trunk_shoulder", ("{S} SHOULD", "{O} SHOULD", "SACRUM", "C7"), True),
        ("motive", "rab_trunk_shoulder", ("{S}SHOULDER2", "{O}SHOULDER2", "HIP3+HIP4",
                                          "CHEST1"), True),
    ),
    "elbow": (
        ("joint-centres", "marker", ("{S}EJC",), False),
        ("pig-outputs", "marker", ("{S}HUO",), False),
        ("plug-in-gait", "pig_elbow", ("@{side}_shoulder", "{S}ELB", "{S}WRA", "{S}WRB"), False),
        ("midpoints", "midpoint", ("{S}ELB", "{S}ELM"), False),
        ("lateral", "marker", ("{S}ELB",), True),
        ("motive", "marker", ("{S}UARM2",), True),
    ),
    "wrist": (
        ("joint-centres", "marker", ("{S}WJC",), False),
        ("pig-outputs", "marker", ("{S}RAO",), False),
        ("plug-in-gait", "pig_wrist", ("@{side}_elbow", "{S}WRA", "{S}WRB"), False),
        ("midpoints", "midpoint", ("{S}RSP", "{S}USP"), False),
        ("lateral", "marker", ("{S}WRI",), True),
        ("lateral", "midpoint", ("{S}WRA", "{S}WRB"), True),
        ("motive", "midpoint", ("{S}HAND1", "{S}HAND2"), False),
    ),
}

# Midline nodes: the same rules whichever set gives the limbs ("midline").
_MIDLINE: dict[str, tuple[tuple[str, str, tuple[str, ...], bool], ...]] = {
    "back": (
        ("joint-centres", "marker", ("BACK",), False),
        ("midline", "pelvis_back", _PELVIS, False),
        ("bts", "pelvis_back", _BTS_PELVIS, False),
        ("motive", "pelvis_back", _MOTIVE_PELVIS, False),
    ),
    "neck": (
        ("joint-centres", "marker", ("NECK",), False),
        ("midline", "midpoint", ("@left_shoulder", "@right_shoulder"), False),
    ),
    "head": (
        ("joint-centres", "marker", ("HEAD",), False),
        ("midline", "mean", ("LFHD", "RFHD", "LBHD", "RBHD"), False),
        ("midline", "marker", ("HEDO",), False),
        ("motive", "mean", ("HEAD1", "HEAD2", "HEAD3"), True),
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



def _order(table: dict[str, tuple]) -> tuple[str, ...]:
    """The skeleton's nodes in an order where each rule's ``@node`` inputs come before it
    (a knee's chord after its hip, the neck after the shoulders); a circle keeps the rest."""
    needs = {node: {role[1:] for c in table.get(node, ()) for role in c[2] if role[:1] == "@"}
             for node in NODES}
    done: list[str] = []
    while len(done) < len(NODES):
        ready = [n for n in NODES if n not in done and needs[n] <= set(done)]
        done.append(ready[0] if ready else next(n for n in NODES if n not in done))
    return tuple(done)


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
        as_written = recording.base_labels or recording.labels
        for i, label in enumerate(recording.labels):
            prefix, _, base = label.rpartition(":")
            if types[i] != "marker" or (prefix and prefix != chosen):
                continue
            entry = (base.strip().upper(), label, descriptions[i], i)
            self.entries.append(entry)
            # A duplicate the reader made unique (RKNE_2) still answers to RKNE.
            written = as_written[i].rpartition(":")[2].strip().upper()
            # OptiTrack/Motive: "Skeleton_LThigh1" answers to LTHIGH1, whatever the prefix.
            segment = _MOTIVE_NAME.match(entry[0])
            for key in {entry[0], written, *(segment.groups() if segment else ())}:
                self.by_key.setdefault(key, []).append(entry)
        self._side_unsided_arm(warnings)

    def _side_unsided_arm(self, warnings: list[str]) -> None:
        """A one-arm ISB session's landmarks (EPICl, STYLr ... with no side) answer to the side
        of the iliac spine their acromion is nearer to."""
        unsided = [key for key in ARM if key in self.by_key]
        if not unsided:
            return
        points = {key: self.recording.points[:, self.by_key[key][0][3]]
                  for key in (*unsided, "ASISL", "ASISR") if key in self.by_key}
        side = unsided_arm(points)
        if side is None:
            warnings.append(f"{' '.join(self.by_key[k][0][1] for k in unsided)}: no side in"
                            " the labels and none from the markers (ACRO_tip, ASISl, ASISr):"
                            " not used")
            return
        for key in unsided:
            self.by_key.setdefault(f"{side}_{key}", []).extend(self.by_key[key])
        warnings.append(f"{' '.join(self.by_key[k][0][1] for k in unsided)}: no side in the"
                        f" labels: read as the {'left' if side == 'L' else 'right'} arm (the"
                        " acromion is nearer that side's iliac spine)")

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
                    return (midpoint(parts[0][0], parts[1][0]),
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


class Measurements:
    """PROCESSING subject measurements in metres; 0 counts as not measured (Nexus writes 0).

    What a rule may ask for (``rules.Measures``), with the fallbacks each one has,
    and the warnings said once each.
    """

    def __init__(self, recording: Recording, markers: _Markers, marker_diameter: float | None,
                 forced: bool, warnings: list[str]) -> None:
        self.recording, self.markers, self.warnings = recording, markers, warnings
        self.diameter, self.forced = marker_diameter, forced
        self._radius: float | None = None
        self._said: set[str] = set()

    def warn(self, text: str) -> None:
        if text not in self._said:
            self._said.add(text)
            self.warnings.append(text)

    def raw(self, name: str) -> float | None:
        """PROCESSING:name as the file gives it (mm, degrees); None where missing or 0."""
        value = self.recording.parameter("PROCESSING", name)
        try:
            number = float(np.asarray(value, dtype=float).ravel()[0])
        except (TypeError, ValueError, IndexError):
            return None
        return number if np.isfinite(number) and number != 0 else None

    def length(self, name: str) -> float | None:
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
            elif (diameter := self.length("MarkerDiameter")) is not None:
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

    def leg_length(self) -> float | None:
        """Mean of L/RLegLength; else (a named Plug-in Gait set) ASIS to medial malleolus."""
        given = [v for v in (self.length("LLegLength"), self.length("RLegLength")) if v]
        if given:
            return sum(given) / len(given)
        if not self.forced:
            return None
        lengths = []
        for s in "LR":
            asis = self.markers.find(f"{s}ASI")
            ankle = self.markers.find(f"{s}MED") or self.markers.find(f"{s}ANK")
            if asis and ankle:
                lengths.append(median_distance(asis[0], ankle[0]))
        lengths = [v for v in lengths if np.isfinite(v)]
        if not lengths:
            return None
        value = sum(lengths) / len(lengths)
        self.warn(f"no PROCESSING:LLegLength or RLegLength (missing or 0): leg length"
                  f" {value * 1000:.0f} mm from ASIS to ankle markers (median over frames)")
        return value


def _first_usable(node: str, candidates, markers: _Markers, measures: Measurements,
                  positions: np.ndarray, rules: dict, approximate: set,
                  mapping_name: str | None = None):
    """The first candidate the file allows: ``(set, positions, rule text, approximate)``."""
    side = node.split("_")[0]
    for name, rule_name, inputs, approx in candidates:
        rule = RULES[rule_name]
        points, texts = [], []
        for role in inputs:
            if role.startswith("@"):
                if role[1:] not in rules:
                    break
                points.append(positions[:, INDEX[role[1:]]])
                texts.append(_node_label(role[1:]))
                approx = approx or role[1:] in approximate
                continue
            hit = markers.find(role)
            if hit is None:
                if name == mapping_name:
                    measures.warn(f"{_node_label(node)}: the mapping's marker {role!r}"
                                  f" {markers.absent(role)}")
                break
            points.append(hit[0])
            texts.append(hit[1])
        else:
            reason = rule.lacking(side, measures)
            if reason:
                measures.warn(f"{_node_label(node)} not by the {rule.title}: {reason}")
                continue
            with np.errstate(invalid="ignore", divide="ignore"):
                value = rule.make(points, side, measures)
            named = MARKER_SETS.get(name)
            text = (named.marker_text.format(*texts) if rule_name == "marker" and named
                    else rule.describe(texts))
            return name, value, text, approx
    return None


def _node_label(name: str) -> str:
    return LABELS[INDEX[name]]


def joint_centres(recording: Recording, markers: str = "auto",
                  marker_diameter: float | None = None, *, hips: str | None = None,
                  functional_trial: Recording | None = None) -> JointCentres:
    """The 15 joint centres of ``recording`` by the best rule its markers allow, per node.

    ``markers`` is "auto", one of :data:`MARKER_SETS`, or the path of a TOML
    mapping file; ``marker_diameter`` (metres, like every length in the core)
    overrides the file's. ``hips`` "functional" measures the hips from the
    pelvis and thigh markers' motion (``functional_joints``), over
    ``functional_trial`` where given, else over the recording; "regression"
    (or None: the mapping file's choice, else regression) keeps the set's rules.
    OptiTrack/Motive's clusters take the functional hips and shoulders
    wherever their motion allows. See ``docs/marker-sets.md``.
    """
    if marker_diameter is not None and not 0 < marker_diameter < 0.1:
        raise ArmsAnimationError(f"marker diameter {marker_diameter * 1000:g} mm is not a"
                                 " marker's (between 0 and 100 mm)", option="marker_diameter")
    if markers.lower() in ("auto", *MARKER_SETS):  # a set's name in any case: LATERAL, BTS
        markers = markers.lower()
    warnings: list[str] = []
    found = _Markers(recording, warnings)
    table, mapping = CANDIDATES, mapping_file(markers, hips)
    if mapping is not None and mapping.nodes:
        keep = (MIDLINE,) if mapping.base is None else (mapping.base, MIDLINE)
        table = {node: mapping.nodes.get(node, tuple(c for c in CANDIDATES[node]
                                                     if c[0] in keep))
                 for node in NODES}
    named = markers if markers in MARKER_SETS else (
        mapping.base if mapping is not None and not mapping.nodes else None)
    set_name = mapping.name if mapping and mapping.nodes else None
    forced = markers != "auto" and (mapping is None or bool(mapping.nodes)
                                    or mapping.base is not None)
    measures = Measurements(recording, found, marker_diameter, forced=forced, warnings=warnings)
    frames = recording.points.shape[0]
    positions = np.full((frames, len(NODES), 3), np.nan)
    rules: dict[str, str] = {}
    approximate: set[str] = set()
    chosen_sets: list[str] = []
    if hips is None and mapping is not None:
        hips = mapping.hips
    for measured in _functional(found, named or markers, hips, functional_trial, warnings):
        positions[:, INDEX[measured.node]] = measured.centre
        rules[measured.node] = measured.rule + (" (approximate)" if measured.approximate else "")
        if measured.approximate:
            approximate.add(measured.node)
    for node in _order(table):
        if node in rules:  # measured by the functional method
            continue
        candidates = table[node]
        if named is not None:
            keep = (named,) if named == "joint-centres" else (named, MIDLINE)
            candidates = tuple(c for c in candidates if c[0] in keep)
        made = _first_usable(node, candidates, found, measures, positions, rules, approximate,
                             mapping_name=set_name)
        if made:
            name, value, text, approx = made
            positions[:, INDEX[node]] = value
            rules[node] = text + (" (approximate)" if approx else "")
            if approx:
                approximate.add(node)
            chosen_sets.append(name)
    if not rules:
        raise _no_set(recording.path, found, table, set_name or named)
    missing = [_node_label(n) for n in NODES if n not in rules]
    if missing:
        warnings.append(f"no rule of the marker set can make {' '.join(missing)} from this"
                        " file's markers: left missing (NaN)")
    limb_sets = {s for s in chosen_sets if s != MIDLINE}
    marker_set = set_name or (limb_sets.pop() if len(limb_sets) == 1 else "mixed")
    rules = {node: rules[node] for node in NODES if node in rules}    # skeleton order
    up = None if mapping is None else mapping.up
    vertical, said = decide(recording.y_screen, up, positions)
    warnings.extend(said)
    return JointCentres(positions=positions, rules=rules, approximate=frozenset(approximate),
                        marker_set=marker_set, forward=_forward(found), warnings=tuple(warnings),
                        up=up, vertical=vertical)


def _no_set(path: str, found: _Markers, table, only: str | None) -> ArmsAnimationError:
    """The one-line refusal of a file no set fits: the closest set and what it lacks."""
    from .closest_set import closest

    # on a tie (a file with no known label at all) the most common set is named
    names = [only] if only else sorted(MARKER_SETS, key=lambda n: n != "plug-in-gait")
    near = closest(table, names, lambda role: found.find(role) is not None)
    labels = found.labels()
    has = f"the file has {len(labels)} marker labels" if labels else "the file has no markers"
    if labels and (near is None or not near.found):  # none of any set's: show what it has
        has += f": {' '.join(labels[:4])}{' ...' if len(labels) > 4 else ''}"
    if near is None:
        return ArmsAnimationError(f"{path}: no usable marker set ({has}); every set is in"
                                  " docs/marker-sets.md", option="markers")
    known = MARKER_SETS.get(near.name)
    which = f"{near.name} ({known.label})" if known else near.name
    return ArmsAnimationError(
        f"{path}: no usable marker set ({has}); the closest is {which}, which lacks"
        f" {near.lacks()}; every set is in docs/marker-sets.md", option="markers")


def mapping_file(markers: str, hips: str | None = None) -> Mapping | None:
    """The mapping file ``markers`` names, read and checked; None for auto or a known set.

    Anything else is refused: a batch asks once, before its first file.
    """
    if markers == "auto" or markers in MARKER_SETS:
        return None
    if not str(markers).lower().endswith(".toml"):
        raise ArmsAnimationError(
            f"unknown marker set {markers!r}: give auto, {', '.join(MARKER_SETS)}"
            " or a mapping file ending in .toml", option="markers")
    return _checked(load_mapping(markers), markers, hips)


def _checked(mapping, path: str, hips: str | None):
    """A mapping file whose ``set`` is known and does not contradict its other choices."""
    if mapping.base is None:
        return mapping
    if mapping.base not in MARKER_SETS:
        raise ArmsAnimationError(f"{path}: set = {mapping.base!r} is not a known marker set"
                                 f" (one of {', '.join(MARKER_SETS)})", option="markers")
    if (hips or mapping.hips) == "functional" and mapping.base in _FINISHED:
        raise ArmsAnimationError(f"{path}: set = {mapping.base!r} contradicts hips ="
                                 " \"functional\": that set reads finished joint centres, no"
                                 " markers whose motion could measure a hip", option="markers")
    return mapping


def _functional(found: _Markers, markers: str, hips: str, trial: Recording | None,
                warnings: list[str]) -> list:
    """The joint centres the functional method measures: the hips where asked; a Motive
    set's hips and shoulders (its clusters are what it has) unless regression is asked."""
    if hips is not None and hips not in HIPS:
        raise ArmsAnimationError(f"hip centres {hips!r}: give one of {', '.join(HIPS)}",
                                 option="hips")
    motive = markers in ("auto", "motive") and found.find("HIP1") is not None
    joints = ("hip", "shoulder") if motive and hips != "regression" else ("hip",)
    if hips != "functional" and not (motive and hips is None):
        if trial is not None:
            raise ArmsAnimationError("a functional trial is given but the hip centres are not"
                                     " functional: ask for functional hips", option="hips")
        return []
    from .functional_joints import measure

    trial_find = None
    if trial is not None:
        trial_find = _Markers(trial, warnings).find
    measured, said = measure(found.find, joints, trial=trial_find)
    warnings += said
    if hips == "functional" and not any(m.node.endswith("_hip") for m in measured):
        warnings.append("no functional hip centre could be made (see the warnings above):"
                        " the hips are the marker set's regression")
    return measured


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
    return thorax_forward(front, back)
