"""The periods of a HIL run and what ends them: Ctrl-C taken at a period's boundary (:func:`period_interrupt`),
the period indices (:func:`run_periods`), and the run's guard (:func:`period_run`), which closes its buses and
logs however the run ends.
"""
from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

from mrseat import interrupts

@contextmanager
def period_interrupt():
    """Ctrl-C taken at a period's boundary, so that what a partial run writes is whole.

    Yields a :class:`threading.Event`: the first SIGINT sets it, and the run's loop checks it once a
    period and stops there, so every frame counted is also in the frame logs (a KeyboardInterrupt raised
    between the count and the write lost one). A second SIGINT raises KeyboardInterrupt at once, for a
    loop stuck waiting. Outside the main thread nothing is installed (Python delivers signals to the main
    thread only) and the event is never set."""
    ev = threading.Event()
    if threading.current_thread() is not threading.main_thread():
        yield ev
        return

    def handler(signum, frame):
        if ev.is_set():
            raise KeyboardInterrupt
        ev.set()

    before = signal.signal(signal.SIGINT, handler)
    try:
        yield ev
    finally:
        signal.signal(signal.SIGINT, before)


def run_periods(n: int, ctrl_c: threading.Event, progress=None, chunk: int = 1):
    """The period indices 0..n-1 of a run, ending early at the first period after Ctrl-C
    (:func:`period_interrupt`); ``progress(chunk)`` after every ``chunk`` periods run."""
    for k in range(n):
        if ctrl_c.is_set():
            return
        yield k
        if progress is not None and (k + 1) % chunk == 0:
            progress(chunk)


class PeriodRun:
    """A run's state as its guard (:func:`period_run`) keeps it.

    Attributes
    ----------
    ctrl_c : threading.Event
        set by the first Ctrl-C once the periods have started (:func:`period_interrupt`)
    interrupted : bool
        after the guard: the run ended early, by Ctrl-C, with the periods so far
    started : bool
        the first period has begun (a Ctrl-C before it ends the run with nothing to write)
    """

    def __init__(self):
        self.ctrl_c = threading.Event()
        self.interrupted = False
        self.started = False

    def periods(self, n: int, progress=None, chunk: int = 1):
        """The period indices 0..n-1 (:func:`run_periods`), ``progress(chunk)`` every ``chunk`` periods."""
        for k in run_periods(n, self.ctrl_c, progress, chunk):
            self.started = True
            yield k


@contextmanager
def period_run(*closers):
    """Guard one run from the moment its buses are open: yields a :class:`PeriodRun`.

    Ctrl-C once the periods have started stops the run at a period's end (a second one at once); the run is
    then marked ``interrupted`` and what it did is kept. Ctrl-C before the first period, or any error, ends it
    with nothing to write (the exception goes on). However it ends, ``closers`` (a bus's ``shutdown``, a
    writer's ``stop``) are called, in order, each once.

    Parameters
    ----------
    closers : callable
        what to call when the run ends, whatever ends it
    """
    run = PeriodRun()
    try:
        with period_interrupt() as ev:
            run.ctrl_c = ev
            try:
                yield run
            except KeyboardInterrupt:
                if not run.started:
                    raise
                run.interrupted = True
                interrupts.handled()  # the periods so far are written, marked interrupted
            run.interrupted = run.interrupted or (run.started and ev.is_set())  # stopped at a period's end
        if ev.is_set() and not run.started:
            raise KeyboardInterrupt  # Ctrl-C while the run was being set up: nothing ran
    finally:
        for close in closers:
            close()
