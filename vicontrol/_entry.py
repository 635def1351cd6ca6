"""The ``vicontrol`` command's entry point: the command line is imported inside the Ctrl-C
handling, so an interrupt while Python loads numpy, Pinocchio or matplotlib is an
``interrupted`` exit 130 (as in :func:`vicontrol.cli.main`), not a traceback."""

from __future__ import annotations

import sys


def main() -> int:
    try:
        from vicontrol.cli import main as cli_main
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    return cli_main()
