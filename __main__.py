"""``python -m arms_animation`` and the ``arms-animation`` command.

The command line is imported inside the ``try``: a Ctrl-C while numpy and the
commands load is one line and exit 130, like one during the work.
"""

import sys

EXIT_INTERRUPTED = 130


def run() -> int:
    """The console script's entry point: ``cli.main``, once it is imported."""
    try:
        from .cli import main
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    return main()


if __name__ == "__main__":
    sys.exit(run())
