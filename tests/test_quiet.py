"""Blender's EGL noise is dropped from stderr around a render; every other line passes."""

import subprocess
import sys

WRITER = """
import os, sys
from arms_animation.addon.quiet import without_gpu_noise
os.write(2, b"before\\n")
with without_gpu_noise():
    os.write(2, b"EGL Error (0x3009): EGL_BAD_MATCH: Arguments are inconsistent (...)\\n")
    os.write(2, b"a real er")  # C code writes lines in pieces
    os.write(2, b"ror\\nEGL Error (0x3009): EGL_BAD_MATCH: again\\n")
    print("from Python", file=sys.stderr)
    print("stdout untouched")
os.write(2, b"after\\n")
"""


def test_only_the_egl_lines_are_dropped_in_order():
    proc = subprocess.run([sys.executable, "-c", WRITER], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0
    assert proc.stderr.splitlines() == ["before", "a real error", "from Python", "after"]
    assert proc.stdout == "stdout untouched\n"
