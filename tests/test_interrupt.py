"""A Ctrl-C while the command line is still importing: one line and exit 130, no traceback."""

import subprocess
import sys

import pytest

# Interrupt the import of the command line, as a Ctrl-C during numpy's import would.
HOOK = """
import sys
class Interrupt:
    def find_spec(self, name, path=None, target=None):
        if name == "arms_animation.cli":
            raise KeyboardInterrupt
sys.meta_path.insert(0, Interrupt())
"""

STARTS = {
    "python -m": "import runpy; runpy.run_module('arms_animation', run_name='__main__')",
    "console script": "from importlib.metadata import entry_points; "
                      "(script,) = entry_points(group='console_scripts', name='arms-animation'); "
                      "sys.exit(script.load()())",
}


@pytest.mark.parametrize("start", sorted(STARTS))
def test_an_interrupt_during_the_import_is_one_line_and_exit_130(start):
    result = subprocess.run([sys.executable, "-c", HOOK + STARTS[start], "--help"],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 130, result.stderr
    assert result.stderr == "error: interrupted\n" and result.stdout == ""
