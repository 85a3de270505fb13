"""The known marker set a file comes closest to, and what it lacks: the one-line refusal.

When no rule of any set can make a joint centre, listing every set's labels
buries the answer; the useful line names the set whose markers the file has
most of and the few it is missing (the full list is the command line's to print).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass

SHOWN = 4  # missing labels named in the line; the rest counted


@dataclass(frozen=True)
class Closest:
    name: str  # the set's name, as the fit's ``markers`` option takes it
    found: tuple[str, ...]  # its marker roles the file has
    missing: tuple[str, ...]  # its marker roles the file lacks

    def lacks(self) -> str:
        shown = " ".join(self.missing[:SHOWN])
        more = len(self.missing) - SHOWN
        return shown + (f" and {more} more" if more > 0 else "")


def roles_of(table: Mapping[str, Iterable[tuple]], name: str) -> tuple[str, ...]:
    """The marker roles set ``name``'s candidates use, in table order, each once (the joint
    centres a rule takes from other rules, ``@node``, are not markers)."""
    roles: list[str] = []
    for candidates in table.values():
        for candidate in candidates:
            if candidate[0] != name:
                continue
            for role in candidate[2]:
                for part in role.split("+"):
                    if not part.startswith("@") and part not in roles:
                        roles.append(part)
    return tuple(roles)


def closest(table: Mapping[str, Iterable[tuple]], names: Iterable[str],
            has: Callable[[str], bool]) -> Closest | None:
    """Of the sets ``names``, the one with the largest share of its roles present (``has``);
    None when there is no set with a marker role."""
    best: Closest | None = None
    best_share = -1.0
    for name in names:
        roles = roles_of(table, name)
        if not roles:
            continue
        found = tuple(r for r in roles if has(r))
        share = len(found) / len(roles)
        if share > best_share:
            best_share = share
            best = Closest(name, found, tuple(r for r in roles if r not in found))
    return best
