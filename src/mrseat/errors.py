"""The errors mrseat raises on purpose, one hierarchy the command line turns into one line each.

- :class:`MrseatError`: the base; ``mrseat`` prints ``mrseat CMD: error: MESSAGE`` and exits 2 on it;
  any other exception is a bug and keeps its traceback.
- :class:`InputError` (also a :class:`ValueError`): an option, file or value the user gave is wrong;
  each module's own (``StudyError``, ``ScenarioError``, ``ModelFileError``, ...) derives from it.
- :class:`UsageError` (also a :class:`TypeError`): the library called with the wrong kind of argument.
- :class:`OutputError` (also an :class:`OSError`): an output cannot be written.
- :class:`BusError`: a CAN bus cannot be opened or is silent.
- :class:`Interrupted`: Ctrl-C; the message says what was kept; exit 130.
"""
from __future__ import annotations


class MrseatError(Exception):
    """Base of the errors mrseat raises on purpose."""


class InputError(MrseatError, ValueError):
    """A user's option, file or value is wrong (one clear line, exit 2)."""


class UsageError(MrseatError, TypeError):
    """The library called with the wrong kind of argument (e.g. a controller stepped on a number)."""


class OutputError(MrseatError, OSError):
    """An output folder or file cannot be written."""


class BusError(MrseatError):
    """A CAN bus cannot be opened, or nobody answers on it."""


class Interrupted(MrseatError):
    """The user pressed Ctrl-C; the message says what was kept (exit 130)."""
