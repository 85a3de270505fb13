"""What a refused command must leave as it was: one picture of a folder for every test."""

from __future__ import annotations

from pathlib import Path


def snapshot(folder: Path) -> dict:
    """Every file (its bytes) and every folder (None) under ``folder``, by relative path."""
    return {p.relative_to(folder): (p.read_bytes() if p.is_file() else None)
            for p in sorted(Path(folder).rglob("*"))}


# The sample recordings the tests read, kept in the repository (tests/data/README.md).
SAMPLES = Path(__file__).resolve().parent / "data"
