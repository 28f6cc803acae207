"""Ctrl-C that no callback can swallow: the command line's SIGINT handler remembers the signal.

Python raises :class:`KeyboardInterrupt` wherever the main thread happens to run Python code when SIGINT
arrives. Inside a callback from C (numba's cache loader is called back through ctypes while it loads the
compiled loop) the exception is printed as "Exception ignored ..." and dropped, and the command would run on to
the end as if nothing had been pressed. :func:`install` puts a handler in place that records the signal before
it raises, and keeps the dropped exception's traceback off stderr (:data:`sys.unraisablehook`: Ctrl-C is one
line); :func:`check` raises again where nothing can drop it. :meth:`mrseat.outputs.Staged.commit` checks
before it moves a file, so an interrupted run never commits, and :func:`mrseat.cli.main` checks when a command
returns. Code that catches Ctrl-C on purpose and writes a partial run says so with :func:`handled`.
"""
from __future__ import annotations

import atexit
import os
import signal
import sys
import threading

_pressed = False
_ever = False  # SIGINT came at all while this process ran (what exit_with asks; never forgotten)


def _on_sigint(signum, frame):
    """The handler: remember, then raise as Python's own handler does (``signum``, ``frame`` as given)."""
    global _pressed, _ever
    _pressed = _ever = True
    raise KeyboardInterrupt


def record(signum, frame):
    """A SIGINT handler that only remembers (``signum``, ``frame`` as given): for code that must not be stopped
    half-way (:func:`mrseat.workers.dask_client` while the cluster starts) and raises afterwards."""
    global _pressed, _ever
    _pressed = _ever = True


def _quiet_unraisable(hook):
    """``sys.unraisablehook`` that says nothing of a dropped KeyboardInterrupt and passes the rest to ``hook``."""

    def unraisable(info):
        if not isinstance(info.exc_value, KeyboardInterrupt):
            hook(info)

    return unraisable


def install():
    """Use :func:`_on_sigint` for SIGINT, keep a dropped Ctrl-C's traceback off stderr, and forget any earlier
    Ctrl-C. Returns what it replaced, for :func:`restore` (in the main thread only: elsewhere, and where SIGINT
    is ignored, nothing changes and it returns None)."""
    global _pressed
    _pressed = False
    if threading.current_thread() is not threading.main_thread():
        return None
    before = signal.getsignal(signal.SIGINT)
    if before is signal.SIG_IGN:
        return None
    signal.signal(signal.SIGINT, _on_sigint)
    hook = sys.unraisablehook
    sys.unraisablehook = _quiet_unraisable(hook)
    return before, hook


def restore(before) -> None:
    """Put back the SIGINT handler and unraisable hook :func:`install` replaced (``before``, its return value;
    None: only forget), and forget any Ctrl-C (the command that installed them has reported it)."""
    global _pressed
    _pressed = False
    if before is not None:
        signal.signal(signal.SIGINT, before[0])
        sys.unraisablehook = before[1]


def pressed() -> bool:
    """Whether Ctrl-C arrived since :func:`install` (or the last :func:`handled`)."""
    return _pressed


def handled() -> None:
    """Forget an earlier Ctrl-C: called where a command catches it on purpose and writes what it has (a partial
    study, a HIL run's periods so far), so that its commit goes through."""
    global _pressed
    _pressed = False


def check() -> None:
    """Raise :class:`KeyboardInterrupt` if Ctrl-C arrived, even if the one raised then was dropped."""
    if _pressed:
        raise KeyboardInterrupt


#: the exit status of a command that Ctrl-C stopped (128 + SIGINT, what a shell reports for it)
INTERRUPTED = 130


def exit_with(status: int) -> None:
    """End the program with exit ``status`` (the command line's entry points). After Ctrl-C (the status
    :data:`INTERRUPTED`, or any status once SIGINT came) the command has reported it and cleaned up; it leaves
    with its status after the exit handlers (``atexit``) ran, as ``sys.exit`` would, without the rest of the
    interpreter's finalisation: CPython ends a ``python -m`` program by SIGINT instead of with its status when a
    KeyboardInterrupt ever left code it ran from a string (``exec`` of a string, as dataclasses and namedtuple do
    while modules import), even one caught later, so a Ctrl-C during an import exited 130 or died of SIGINT by
    chance (seen: ``mrseat design`` stopped 1.65 s in). Without Ctrl-C, ``sys.exit(status)``."""
    if status != INTERRUPTED and not _ever:
        sys.exit(status)
    try:
        atexit._run_exitfuncs()
        sys.stdout.flush()
        sys.stderr.flush()
    finally:
        os._exit(status)
