"""A Vicon subject file (``.vsk``): the measurements Nexus keeps for a subject.

The file is XML; each measurement is a ``StaticParameter`` element with a
``NAME`` and a ``VALUE`` (``<StaticParameter NAME="LeftLegLength" VALUE="940"/>``).
Names are PROCESSING's with ``Left``/``Right`` for its ``L``/``R``
(``LeftLegLength`` is ``LLegLength``). A parameter that carries only an
``EXPRESSION`` (Nexus computes it when it processes a trial) holds no value
here and counts as absent. Units as Nexus stores them: mm and radians.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from ..errors import ArmsAnimationError


@dataclass(frozen=True)
class SubjectFile:
    """The numeric parameters of one ``.vsk`` file, under PROCESSING's names."""

    path: str
    values: dict[str, float]


def processing_name(name: str) -> str:
    """PROCESSING's name for a subject-file name: ``LeftLegLength`` -> ``LLegLength``."""
    name = name.strip()
    for prefix, short in (("Left", "L"), ("Right", "R")):
        if name.startswith(prefix) and len(name) > len(prefix) and name[len(prefix)].isupper():
            return short + name[len(prefix):]
    return name


def read_subject_file(path: str | os.PathLike) -> SubjectFile:
    """The ``StaticParameter`` values of ``path``; ArmsAnimationError (one line) if it has none."""
    shown = str(path)
    try:
        root = ET.parse(Path(path)).getroot()
    except FileNotFoundError:
        raise ArmsAnimationError(f"{shown}: no such subject file", option="subject") from None
    except OSError as exc:
        raise ArmsAnimationError(f"{shown}: cannot be read ({exc.strerror or exc})",
                                 option="subject") from None
    except ET.ParseError as exc:
        raise ArmsAnimationError(f"{shown}: not a Vicon subject file (not XML: {exc})",
                                 option="subject") from None
    values: dict[str, float] = {}
    named = 0
    for element in root.iter():
        if element.tag.rsplit("}", 1)[-1] != "StaticParameter":
            continue
        name = element.get("NAME")
        if not name:
            continue
        named += 1
        value = element.get("VALUE")
        if value is None or not value.strip():
            continue  # an EXPRESSION only: Nexus computes it per trial
        try:
            values[processing_name(name)] = float(value)
        except ValueError:
            raise ArmsAnimationError(f"{shown}: StaticParameter {name!r} has VALUE {value!r},"
                                     " not a number", option="subject") from None
    if not named:
        raise ArmsAnimationError(f"{shown}: not a Vicon subject file (no StaticParameter with"
                                 " a NAME)", option="subject")
    return SubjectFile(shown, values)


def mapping_subject(path: str | os.PathLike) -> dict[str, float]:
    """A marker-mapping file's ``[subject]`` table: PROCESSING's names -> mm or radians.

    ``{}`` where the file has no such table. The file's other tables are the
    marker set's (read by ``marker_sets.load_mapping``, which also reports a
    file that is not TOML).
    """
    import tomllib

    shown = str(path)
    try:
        data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ArmsAnimationError(f"{shown}: cannot read the mapping file's [subject] table"
                                 f" ({exc})", option="markers") from None
    table = data.get("subject", {})
    if not isinstance(table, dict):
        raise ArmsAnimationError(f"{shown}: subject must be a table of measurements"
                                 " (LLegLength = 940 ...)", option="markers")
    out = {}
    for name, value in table.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ArmsAnimationError(f"{shown}: subject.{name} = {value!r} is not a number",
                                     option="markers")
        out[processing_name(name)] = float(value)
    return out
