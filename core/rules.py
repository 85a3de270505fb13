"""The registry of joint-centre rules: one record per rule a marker set or mapping file names.

A rule's record holds what the rest of the code once kept in separate tables:
how many inputs it takes, which subject measurements it needs (a missing one
sends the joint to its next candidate), the words the report uses for it and
the function that makes the points. The functions themselves, each citing its
published source, are in ``joint_centres``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from . import joint_centres as jc
from .vectors import mean_point, median_distance, midpoint

LEG_LENGTH = "LegLength"  # a need met by the mean of L/RLegLength (or, named, the markers)


class Measures(Protocol):
    """The subject measurements a rule may ask for (``marker_sets.Measurements``)."""

    def length(self, name: str) -> float | None: ...
    def raw(self, name: str) -> float | None: ...
    def missing(self, name: str) -> str: ...
    def radius(self) -> float: ...
    def leg_length(self) -> float | None: ...
    def warn(self, text: str) -> None: ...


Make = Callable[[Sequence[np.ndarray], str, Measures], np.ndarray]


@dataclass(frozen=True)
class Rule:
    """One joint-centre rule: ``make(points, side, measures)`` gives the centre per frame.

    ``inputs``: how many points it takes (None: two or more); ``needs``:
    PROCESSING measurements, ``{S}`` the side's L or R, or :data:`LEG_LENGTH`;
    ``text``: the report's words, ``{0}``... the inputs' names, ``{all}`` all of them;
    ``roles``: what the inputs are, in order (the mapping file's guide lists them).
    """

    name: str
    inputs: int | None
    text: str
    make: Make
    needs: tuple[str, ...] = ()
    roles: str = ""

    @property
    def title(self) -> str:
        """The rule's name in words, without its inputs (for warnings)."""
        return self.text.split(" (")[0]

    def describe(self, names: Sequence[str]) -> str:
        return self.text.format(*names, all=", ".join(names))

    def lacking(self, side: str, measures: Measures) -> str | None:
        """Why this rule cannot be used on this file (a missing measurement), or None."""
        s = side[0].upper()
        for need in self.needs:
            if need == LEG_LENGTH:
                if measures.leg_length() is None:
                    return "no PROCESSING:LLegLength or RLegLength (missing or 0)"
            elif measures.length(need.format(S=s)) is None:
                return measures.missing(need.format(S=s))
        return None


def _s(side: str) -> str:
    return side[0].upper()


def _harrington(p, side, m):
    width = median_distance(p[0], p[1])
    depth = median_distance(midpoint(p[0], p[1]), p[2])
    return jc.harrington_hip(*p, side, pelvis_width=width, pelvis_depth=depth)


def _davis(p, side, m):
    s = _s(side)
    leg = m.leg_length()
    inter_asis = m.length("InterAsisDistance")
    if inter_asis is None:
        inter_asis = median_distance(p[0], p[1])
        m.warn(f"{m.missing('InterAsisDistance')}: {inter_asis * 1000:.1f} mm"
               " measured between the ASIS markers (median over frames)")
    trochanter = m.length(f"{s}AsisTrocanterDistance")
    if trochanter is None:
        trochanter = jc.davis_asis_trochanter(leg)
        m.warn(f"{m.missing(f'{s}AsisTrocanterDistance')}: "
               f"{trochanter * 1000:.2f} mm from the leg length (0.1288 LL - 48.56 mm)")
    return jc.davis_hip(*p, side, leg_length=leg, asis_trochanter=trochanter,
                        inter_asis=inter_asis, marker_radius=m.radius())


def _knee(p, side, m):
    return jc.pig_knee(*p, knee_width=m.length(f"{_s(side)}KneeWidth"), marker_radius=m.radius())


def _ankle(p, side, m):
    s, radius = _s(side), m.radius()
    torsion = m.raw(f"{s}TibialTorsion")
    if torsion:
        m.warn(f"PROCESSING:{s}TibialTorsion is {torsion:g}: not applied (the"
               f" ankle centre is Plug-in Gait's chord without it)")
    return jc.pig_ankle(*p, ankle_width=m.length(f"{s}AnkleWidth"), marker_radius=radius)


def _shoulder(p, side, m):
    origin, x, _, _ = jc.pig_thorax(*p[:4], m.radius())
    return jc.pig_shoulder(origin, x, p[4], side,
                           shoulder_offset=m.length(f"{_s(side)}ShoulderOffset"),
                           marker_radius=m.radius())


def _elbow(p, side, m):
    return jc.pig_elbow(*p, side, elbow_width=m.length(f"{_s(side)}ElbowWidth"),
                        marker_radius=m.radius())


def _wrist(p, side, m):
    return jc.pig_wrist(*p, side, wrist_width=m.length(f"{_s(side)}WristWidth"),
                        marker_radius=m.radius())


def _rab(p, side, m):
    _, _, _, down = jc.pig_thorax(*p[2:6], 0.0)
    return jc.rab_shoulder(p[0], p[1], -down)


_ALL = (
    Rule("marker", 1, "marker {0}", lambda p, side, m: p[0],
         roles="the joint centre itself"),
    Rule("midpoint", 2, "midpoint of {0} and {1}", lambda p, side, m: midpoint(p[0], p[1]),
         roles="two markers (medial and lateral)"),
    Rule("mean", None, "mean of {all}", lambda p, side, m: mean_point(*p),
         roles="two or more markers, all present in a frame"),
    Rule("pelvis_back", 3, "half-way from mid-ASIS to the sacrum ({all})",
         lambda p, side, m: jc.pelvis_back(*p),
         roles="left ASIS, right ASIS, sacrum (or a PSIS mid-point marker)"),
    Rule("harrington_hip", 3, "Harrington 2007 hip regression ({all})", _harrington,
         roles="left ASIS, right ASIS, sacrum"),
    Rule("davis_hip", 3, "Davis 1991 hip regression ({all})", _davis, (LEG_LENGTH,),
         roles="left ASIS, right ASIS, sacrum"),
    Rule("pig_knee", 3, "Plug-in Gait chord ({all})", _knee, ("{S}KneeWidth",),
         roles="thigh wand, `@left_hip`, lateral knee"),
    Rule("pig_ankle", 3, "Plug-in Gait chord ({all})", _ankle, ("{S}AnkleWidth",),
         roles="tibia wand, `@left_knee`, lateral ankle"),
    Rule("pig_shoulder", 5, "Plug-in Gait shoulder ({all})", _shoulder, ("{S}ShoulderOffset",),
         roles="CLAV, STRN, C7, T10, shoulder marker"),
    Rule("pig_elbow", 4, "Plug-in Gait elbow chord ({all})", _elbow, ("{S}ElbowWidth",),
         roles="`@left_shoulder`, lateral elbow, WRA, WRB"),
    Rule("pig_wrist", 3, "Plug-in Gait wrist ({all})", _wrist, ("{S}WristWidth",),
         roles="`@left_elbow`, WRA, WRB"),
    Rule("rab_shoulder", 6, "Rab 2002: 17 % of the acromion distance below {0} ({all})", _rab,
         roles="this acromion, the other acromion, CLAV, STRN, C7, T10"),
)

RULES: dict[str, Rule] = {rule.name: rule for rule in _ALL}
