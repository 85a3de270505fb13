"""Command line: ``arms-animation COMMAND ...`` (also ``python -m arms_animation``).

Each command is a module here with ``add(commands)`` (its parser) and
``run(args)`` (which may return an exit status: 1 for a batch with failed
files). Bad input, or an output file that could not be written, ends with one
line ``error: ...`` on stderr and exit 2 (the file left as it was); a failed
write of standard output (a full disk) exit 1; Ctrl-C exit 130. Never a
traceback. A reader that stops reading (``info FILE | head -1``) is no error:
nothing on stderr and exit 141, the status bash gives ``cat`` there (128 +
SIGPIPE), so ``set -o pipefail`` scripts see what they see of every other tool.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from collections.abc import Sequence
from importlib import import_module

from ..core.errors import ArmsAnimationError
from ..core.version import version

EXIT_BAD_INPUT = 2
EXIT_WRITE_FAILED = 1
EXIT_INTERRUPTED = 130
EXIT_PIPE_CLOSED = 128 + getattr(signal, "SIGPIPE", 13)  # what a shell shows for ``cat``
# Each command's module (cli/NAME.py), in the order --help lists them.
COMMANDS = ("generate", "info", "demo", "fit", "compare", "render", "view", "export",
            "retarget")


class Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2, like every other bad input
        self.exit(EXIT_BAD_INPUT, f"error: {message} (see {self.prog} --help)\n")


class _Version(argparse.Action):
    """``--version``, reading the manifest only when asked (every command pays for it else)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, **kwargs) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS,
                         help="show the version and exit")

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        print(f"{parser.prog} {version()}")
        parser.exit(0)


def parser(only: str | None = None) -> argparse.ArgumentParser:
    """The whole command line; with ``only``, that command's options and the others' names.

    Each command's module is imported to build its options; ``info`` need not
    wait for the fit's (numpy's own start is all it should cost).
    """
    top = Parser(
        prog="arms-animation",
        description="The 15-joint hierarchical human model of Skublewska-Paszowska and Smolka "
        "(2014): arm animations with quaternions and SLERP, written as C3D files.",
    )
    top.add_argument("--version", action=_Version)
    commands = top.add_subparsers(dest="command", required=True, parser_class=Parser)
    for name in COMMANDS:
        if only in (None, name):
            import_module(f".{name}", __name__).add(commands)
        else:
            commands.add_parser(name)  # a name argparse knows; its options are never read
    return top


def chosen(argv: Sequence[str]) -> str | None:
    """The command ``argv`` names (its first word, as no top-level option takes a value);
    None for ``--help``, ``--version`` alone or a word that is no command."""
    first = next((word for word in argv if not word.startswith("-")), None)
    return first if first in COMMANDS else None


def hint(error: ArmsAnimationError) -> str:
    """The message, plus the flag that holds the option the core named."""
    message = str(error)
    if error.option:
        message += f" (option --{error.option.replace('_', '-')})"
    return message


def main(argv: Sequence[str] | None = None) -> int:
    try:
        words = sys.argv[1:] if argv is None else argv
        args = parser(chosen(words)).parse_args(words)
        status = args.run(args)  # None, or a batch's status (1: some files failed)
        sys.stdout.flush()
    except ArmsAnimationError as error:
        return _fail(f"error: {hint(error)}", EXIT_BAD_INPUT)
    except KeyboardInterrupt:
        return _fail("error: interrupted", EXIT_INTERRUPTED)
    except BrokenPipeError:  # the reader has what it wanted: end quietly, as cat does
        return _fail("", EXIT_PIPE_CLOSED)
    except OSError as error:  # stdout on a full disk, or a write the core did not own
        where = f"{error.filename}: " if error.filename else ""
        return _fail(f"error: {where}could not write ({error.strerror or error})",
                     EXIT_WRITE_FAILED)
    return status or 0


def _fail(line: str, code: int) -> int:
    """One line on stderr (none for ``""``); stdout is detached so its closing cannot raise
    again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    if not line:
        return code
    try:
        print(line.splitlines()[0], file=sys.stderr)
    except OSError:
        pass
    return code
