"""What a fitted C3D keeps of its recording, beside our points (docs/model.md, the C3D layout).

Kept, unchanged: the markers (in mm, the file's unit), every analog channel,
the FORCE_PLATFORM group, and the groups no writer of ours makes (SUBJECTS,
PROCESSING with the subject's measurements, EVENT_CONTEXT, a vendor's own; a
PROCESSING entry a calibration of ours wrote stands); the events travel with
the animation (its EVENT group), so the recording's EVENT group is not copied
again; POINT, TRIAL and MANUFACTURER (who wrote the file) are the written
file's own. Left out unless
``outputs``: the recording's own model outputs, which a fit of ours does not
redo and which would stand beside our angles as if they agreed: the points
POINT's type lists name (ANGLES, FORCES, MOMENTS, POWERS, SCALARS, REACTIONS),
Plug-in Gait's segment points (a stem's origin and its anterior, lateral and
proximal points, ``PELO PELA PELL PELP``), its centre of mass, and Nexus'
ANALYSIS group (the trial's gait parameters).

A label of ours (the 15 joint centres, the angles written) wins over the
recording's point of the same name, whatever its case: ours are what the file
is for, and C3D readers find points by label, so two of one name would make the
choice theirs. The recording's own repeats, and labels no C3D reader takes
(over 32 characters, not printable ASCII), are left out too; one warning says
which.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass

from ..c3d.carried import MAX_CHANNELS, MAX_TEXT, OWN_GROUPS, Carried
from ..c3d.reader import METRES, describe, unique_labels
from ..errors import ArmsAnimationError

MAX_KEPT_LABEL = 32  # Vicon's own labels run to 32; the writer's 16 is for ours
SEGMENT_POINTS = "OALP"  # Plug-in Gait's origin, anterior, lateral, proximal of a segment
CENTRE_OF_MASS = ("CENTREOFMASS", "CENTREOFMASSFLOOR")
EVENT_RECORDS = ("DESCRIPTIONS", "SUBJECTS", "ICON_IDS", "GENERIC_FLAGS")  # one value an event
OUTPUT_GROUPS = ("ANALYSIS",)  # Nexus' gait parameters of the recording: an output too
_OUTPUT_KINDS = ("angle", "force", "moment", "power", "scalar", "reaction")
_UNIT_NAMES = {"force": "FORCE_UNITS", "moment": "MOMENT_UNITS", "power": "POWER_UNITS",
               "scalar": "SCALAR_UNITS", "reaction": "REACTION_UNITS"}


@dataclass(frozen=True)
class KeepOptions:
    """What of the recording a fitted C3D keeps: ``recording`` its markers, analog channels
    and force platforms (False: our points alone); ``outputs`` also its model outputs."""

    recording: bool = True
    outputs: bool = False

    def __post_init__(self) -> None:
        for name in ("recording", "outputs"):
            if not isinstance(getattr(self, name), bool):
                raise ArmsAnimationError(f"{name} {getattr(self, name)!r} must be true or false",
                                         option=name)
        if self.outputs and not self.recording:
            raise ArmsAnimationError("the recording's model outputs are asked for, but none of "
                                     "the recording is to be kept", option="keep_outputs")


def kept_recording(source: str | os.PathLike, ours: Sequence[str], options: KeepOptions,
                   events: Sequence[tuple[str, str, float]] = ()
                   ) -> tuple[Carried | None, tuple[str, ...]]:
    """What of ``source`` goes beside our points (labels ``ours``), and the warnings on the way;
    None where nothing is kept. ``events``: those written, whose descriptions, icons and
    subjects the source's EVENT group gives where they are its own."""
    if not options.recording:
        return None, ()
    s, fields, _, said = describe(source)
    warnings: list[str] = []
    labels = unique_labels(list(fields["labels"]), [])
    types = list(fields["types"])
    reactions = _names(s, "REACTIONS")
    types = ["reaction" if lab.upper() in reactions else t for lab, t in zip(labels, types,
                                                                              strict=True)]
    segments = _segment_points(labels)
    mine = {lab.strip().upper() for lab in ours}
    taken = set(mine)
    replaced, unusable, repeated = [], [], []
    columns, kinds, factors = [], [], []
    kept_labels, descriptions = [], []
    point_scale = 1.0 if s.is_float else abs(s.scale)
    for k, (label, kind) in enumerate(zip(labels, types, strict=True)):
        output = kind != "marker" or k in segments or _bare(label) in CENTRE_OF_MASS
        if output and not options.outputs:
            continue
        key = label.strip().upper()
        if key in taken:
            (replaced if key in mine else repeated).append(label)
            continue
        if not (0 < len(label) <= MAX_KEPT_LABEL and label.isascii() and label.isprintable()):
            unusable.append(label)
            continue
        taken.add(key)
        unit = fields["units"][k]
        if kind == "marker":
            factor = METRES[fields["point_units"]] * 1000.0
        elif kind == "angle" and unit.strip().lower().startswith("rad"):
            factor = 180.0 / math.pi
        else:
            factor = 1.0
        columns.append(k)
        kinds.append(kind)
        factors.append(factor * point_scale)
        kept_labels.append(label)
        descriptions.append(_printable(fields["descriptions"][k])[:MAX_TEXT])
    if replaced:
        warnings.append(f"{s.path}: its {_listed(replaced)} replaced by the fitted "
                        f"point{'s' if len(replaced) > 1 else ''} of the same name")
    if repeated:
        warnings.append(f"{s.path}: {_listed(repeated)} left out of the fitted file (a label "
                        "used twice, whatever its case: the first stands)")
    if unusable:
        warnings.append(f"{s.path}: {_listed(unusable)} left out of the fitted file (a label "
                        f"must be printable ASCII of 1 to {MAX_KEPT_LABEL} characters)")
    analog = 0 < s.analog_channels <= MAX_CHANNELS
    if s.analog_channels > MAX_CHANNELS:
        warnings.append(f"{s.path}: its {s.analog_channels} analog channels are not kept "
                        f"(the fitted file holds at most {MAX_CHANNELS})")
    per_event = _event_parameters(s, events)
    others = tuple(group for group in s.parameters if group.upper() not in OWN_GROUPS
                   and (options.outputs or group.upper() not in OUTPUT_GROUPS))
    if not columns and not analog and not per_event and not others:
        return None, tuple(warnings)
    units = tuple((kind, _unit(s, kind, fields["units"], types))
                  for kind in _OUTPUT_KINDS[1:] if kind in kinds)
    carried = Carried(s, tuple(columns), tuple(kept_labels), tuple(descriptions), tuple(kinds),
                      tuple(factors), units, tuple(_printable(a)[:MAX_TEXT] for a in
                                                   fields["analog_labels"]),
                      tuple(_printable(a)[:MAX_TEXT] for a in fields["analog_units"]), analog,
                      abs(s.scale) * METRES[fields["point_units"]] * 1000.0, per_event,
                      others)
    return carried, tuple(warnings)


def _event_parameters(s, events: Sequence[tuple[str, str, float]]):
    """EVENT's records of one value an event, for ``events`` if they are the source's first
    (same contexts and labels, in order): (name, type, value)."""
    if not events:
        return ()
    contexts, labels = (s.get("EVENT", name) for name in ("CONTEXTS", "LABELS"))
    if contexts is None or labels is None or contexts.type != -1 or labels.type != -1:
        return ()
    n = len(events)
    given = [(c.strip(), x.strip())
             for c, x in zip(contexts.strings(), labels.strings(), strict=False)]
    if given[:n] != [(c, lab) for c, lab, _ in events]:
        return ()
    out = []
    for name in EVENT_RECORDS:
        p = s.get("EVENT", name)
        if p is None:
            continue
        if p.type == -1 and len(p.strings()) >= n:
            out.append((name, -1, [_printable(v)[:MAX_TEXT] for v in p.strings()[:n]]))
        elif p.type in (1, 2) and len(p.numbers()) >= n:
            out.append((name, 2, p.numbers()[:n]))
    return tuple(out)


def _segment_points(labels: Sequence[str]) -> set[int]:
    """Indices of Plug-in Gait's segment points: every stem (its subject prefix kept) that
    has all four of origin, anterior, lateral and proximal (``LFEO LFEA LFEL LFEP``)."""
    stems: dict[str, dict[str, int]] = {}
    for k, label in enumerate(labels):
        prefix, _, name = label.rpartition(":")
        if len(name) == 4 and name[-1] in SEGMENT_POINTS and name[:3].isalpha() \
                and name.isupper():
            stems.setdefault(f"{prefix}:{name[:3]}", {})[name[-1]] = k
    return {k for found in stems.values() if len(found) == 4 for k in found.values()}


def _bare(label: str) -> str:
    return label.rpartition(":")[2].strip().upper()


def _names(s, name: str) -> set[str]:
    p = s.get("POINT", name)
    return {v.strip().upper() for v in p.strings()} if p is not None and p.type == -1 else set()


def _unit(s, kind: str, units: Sequence[str], types: Sequence[str]) -> str:
    p = s.get("POINT", _UNIT_NAMES[kind])
    if p is not None and p.type == -1 and p.strings():
        return _printable(p.strings()[0].strip())[:MAX_TEXT]
    return next((u for u, t in zip(units, types, strict=True) if t == kind), "")


def _printable(text: str) -> str:
    return "".join(ch if 0x20 <= ord(ch) < 0x7F else "?" for ch in str(text))


def _listed(labels: list[str]) -> str:
    shown = ", ".join(_printable(lab) for lab in labels[:6])
    return shown + (f" and {len(labels) - 6} more" if len(labels) > 6 else "")
