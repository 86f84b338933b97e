"""The suite's command line as the wheel's ``gantry-suite`` console command: the same program as
the Rust binary (``gantry-suite --help``), so that a Python-only user runs ``init``, ``check``,
``sweep``, ``review`` and ``diff`` without cargo. Python itself starts its worker processes
(``python -m gantry_ctrl.cli __worker``)."""
from __future__ import annotations

import sys

from . import _native


def main() -> None:
    """Runs the command line with ``sys.argv`` and exits with its code."""
    try:
        code = _native.cli_main(sys.argv)
    except KeyboardInterrupt:  # a second Ctrl-C while Python held the signal
        code = 130
    sys.exit(code)


if __name__ == "__main__":
    main()
