"""Command-line interface: ``mrseat SUBCOMMAND ...``, one module per subcommand.

Errors in the user's input (bad options, unreadable files, out-of-range
values: :class:`mrseat.errors.MrseatError`, and the operating system's
:class:`OSError` for files) print one line ``mrseat CMD: error: ...`` and exit
with status 2; Ctrl-C prints one line saying what was kept and exits 130. Any
other exception is a bug and keeps its traceback.

Each subcommand's module imports what its command runs inside the functions that run it (each such
import says so): ``mrseat --help`` and an option error load no numerical code.
"""
from __future__ import annotations

import argparse
import sys

from .. import __version__, interrupts
from ..errors import Interrupted, MrseatError
from . import anfis, demo, design, firmware, hil, identify, seat_test, simulate, tune


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one clear line, exit 2
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        sys.exit(2)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="mrseat", description="MR seat damper: simulation, firmware, CAN HIL.")
    p.add_argument("--version", action="version", version=f"mrseat {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for mod in (simulate, tune, design, seat_test, demo, firmware, anfis, hil, identify):
        mod.add_parser(sub)
    return p


def main(argv=None) -> int:
    """Run ``mrseat`` on ``argv`` (the arguments, None for ``sys.argv[1:]``); returns the exit status. Ctrl-C is
    taken by :mod:`mrseat.interrupts` while it runs, and the handler before it is put back."""
    before = interrupts.install()
    try:
        return _main(argv)
    finally:
        interrupts.restore(before)


def _main(argv) -> int:
    """:func:`main` inside its SIGINT handler (``argv``: the arguments, None for ``sys.argv[1:]``)."""
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
    except KeyboardInterrupt:
        sys.stderr.write("mrseat: interrupted while starting; nothing was written\n")
        return interrupts.INTERRUPTED
    try:
        rc = int(args.func(args) or 0)
        interrupts.check()  # Ctrl-C that a callback dropped (mrseat.interrupts)
        return rc
    except Interrupted as exc:
        sys.stderr.write(f"mrseat {args.command}: {exc}\n")
        return interrupts.INTERRUPTED
    except (MrseatError, OSError) as exc:
        sys.stderr.write(f"mrseat {args.command}: error: {exc}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write(f"mrseat {args.command}: interrupted; nothing of this run was written\n")
        return interrupts.INTERRUPTED


def run() -> None:
    """The ``mrseat`` program: :func:`main` on the command line's arguments, its status the exit status
    (:func:`mrseat.interrupts.exit_with`: 130 after Ctrl-C, whatever the interpreter made of it)."""
    interrupts.exit_with(main())


if __name__ == "__main__":
    run()
