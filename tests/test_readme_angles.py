"""The README's angle table is what the code computes."""

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_the_readmes_angle_table_is_the_scripts_output():
    printed = subprocess.run([sys.executable, str(REPO / "scripts" / "angle_table.py")],
                             capture_output=True, text=True, timeout=120, check=True).stdout
    assert printed.count("\n") == 9  # header, rule, 3 bending frames, 4 lifting frames
    assert printed.strip() in (REPO / "README.md").read_text(encoding="utf-8")


def test_the_table_holds_the_papers_end_poses():
    printed = subprocess.run([sys.executable, str(REPO / "scripts" / "angle_table.py")],
                             capture_output=True, text=True, timeout=120, check=True).stdout
    assert "| bending | 1 | 0.0 | 135.0 | (90.0, 0.0, 0.0) | (90.0, 0.0, 0.0) |" in printed
    assert "| lifting | 1 | 0.0 | 0.0 | (0.0, 0.0, 0.0) | (0.0, 0.0, 0.0) |" in printed
