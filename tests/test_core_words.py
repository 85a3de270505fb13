"""The core speaks of options in its own words: no string under core/ names a command-line flag."""

import re
from pathlib import Path

CORE = Path(__file__).resolve().parents[1] / "core"


def test_no_command_line_flag_under_core():
    flag = re.compile(r"(?<![\w-])--[a-z][a-z-]+")
    found = [f"{path.name}:{n}: {line.strip()}"
             for path in sorted(CORE.rglob("*.py"))
             for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1)
             if flag.search(line)]
    assert found == []
