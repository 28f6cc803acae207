"""The run's live feed: the last samples of a HIL run in shared memory, written by the run, read by the view.

The run's loop writes one row every ``every`` periods (100 rows a second by default) into a ring of
:data:`ROWS` rows in a :class:`multiprocessing.shared_memory.SharedMemory` block, then bumps the count of rows
written; the view (:mod:`mrseat.hil.view`, a process of its own) reads the rows written since it last looked.
Nothing is sent, locked or allocated on the run's side: a row is a dozen float stores, so the feed costs the
real-time loop well under a microsecond a period, and the view's work (a web server, a browser's requests)
runs in another process, outside the loop's interpreter lock.

The block: a header of :data:`HEADER` float64 (rows written, the run's rate [Hz], periods per row, done flag,
the goal's missed share, the goal's p99 latency [us]), then ``ROWS`` rows of :data:`FIELDS` float64. A reader
takes the rows below the count it read first; a row is written before the count that includes it.
"""
from __future__ import annotations

import importlib.util
import math
import os
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from multiprocessing import resource_tracker, shared_memory

import numpy as np
from mrseat.can.e2e import E2EStatus
from mrseat.errors import InputError

#: one row of the feed: what the view shows (SI units; flags and counts as floats)
FIELDS = (
    "t",            # simulated time of the period [s]
    "a_seat",       # seat (operator) acceleration [m/s^2]
    "a_floor",      # floor acceleration [m/s^2]
    "x_rel",        # suspension travel [m]
    "i_cmd",        # current the ECU commanded [A]
    "i_applied",    # current the damper driver applied [A]
    "ecu_state",    # MRS_STATE_* of the ECU's period (0 init, 1 run, 2 fail-safe)
    "ecu_faults",   # MRS_FAULT_* flags of the ECU's period
    "plant_safe",   # the driver applied its own safe current (1) or a command (0)
    "missed",       # deadlines missed so far (real time; 0 in lock-step)
    "latency_us",   # this period's command latency [us] (real time; NaN in lock-step or when missed)
    "e2e_bad",      # CURRENT frames the driver did not use so far (any E2E outcome but OK)
    "e2e_last",     # the driver's last E2E outcome (mrseat.can.e2e.E2EStatus)
    "periods",      # periods run so far
)
#: header slots
HEADER = 8
_COUNT, _FS, _EVERY, _DONE, _GOAL_MISSED, _GOAL_P99 = range(6)
#: rows in the ring (at 100 rows a second: the last 40 s)
ROWS = 4000
COL = {name: j for j, name in enumerate(FIELDS)}


class Feed:
    """A feed in shared memory: :meth:`create` it in the run, :meth:`attach` to it in the view by its ``name``."""

    def __init__(self, shm: shared_memory.SharedMemory, owner: bool):
        self.shm, self.owner = shm, owner
        self.head = np.ndarray((HEADER,), np.float64, shm.buf, 0)
        self.rows = np.ndarray((ROWS, len(FIELDS)), np.float64, shm.buf, HEADER * 8)
        self.read_upto = 0

    @property
    def name(self) -> str:
        return self.shm.name

    @classmethod
    def create(cls, fs: float, every: int, goal: dict | None = None) -> "Feed":
        """A new feed for a run at ``fs`` [Hz] writing a row every ``every`` periods; ``goal`` the real-time goal
        (mrseat.hil.realtime.realtime_goal) the view holds the run to, None in lock-step."""
        shm = shared_memory.SharedMemory(create=True, size=(HEADER + ROWS * len(FIELDS)) * 8)
        f = cls(shm, owner=True)
        f.head[:] = 0.0
        f.head[_FS], f.head[_EVERY] = float(fs), float(every)
        f.head[_GOAL_MISSED] = goal["missed_share"] if goal else np.nan
        f.head[_GOAL_P99] = goal["latency_p99_us"] if goal else np.nan
        return f

    @classmethod
    def attach(cls, name: str) -> "Feed":
        """The feed ``name`` made by a run (another process). The block stays the run's: Python's resource
        tracker would remove it when the attaching process ends, so it is told to forget it."""
        shm = shared_memory.SharedMemory(name=name, create=False)
        try:
            resource_tracker.unregister(shm._name, "shared_memory")  # noqa: SLF001 (CPython < 3.13 has no track=False)
        except (AttributeError, KeyError, ValueError):
            pass
        return cls(shm, owner=False)

    fs = property(lambda self: float(self.head[_FS]), doc="The run's control rate [Hz].")
    every = property(lambda self: int(self.head[_EVERY]), doc="Periods a row.")
    count = property(lambda self: int(self.head[_COUNT]), doc="Rows written so far.")
    done = property(lambda self: bool(self.head[_DONE]), doc="The run has ended.")

    @property
    def goal(self) -> dict | None:
        """The real-time goal the view holds the run to (missed share, p99 latency [us]); None: none."""
        if np.isnan(self.head[_GOAL_MISSED]):
            return None
        return {"missed_share": float(self.head[_GOAL_MISSED]), "latency_p99_us": float(self.head[_GOAL_P99])}

    def put(self, values) -> None:
        """One row (``values`` in :data:`FIELDS` order), then the count that includes it."""
        n = int(self.head[_COUNT])
        self.rows[n % ROWS] = values
        self.head[_COUNT] = n + 1

    def finish(self) -> None:
        """The run has ended (the view says so)."""
        self.head[_DONE] = 1.0

    def last(self) -> np.ndarray | None:
        """The last row written (a copy), None before the first."""
        n = self.count
        return self.rows[(n - 1) % ROWS].copy() if n else None

    def new_rows(self) -> np.ndarray:
        """The rows written since the last call (at most the ring's last :data:`ROWS`), oldest first."""
        n = self.count
        lo = max(self.read_upto, n - ROWS)
        idx = np.arange(lo, n) % ROWS
        self.read_upto = n
        return self.rows[idx].copy()

    def close(self) -> None:
        """Let the block go (and, in the run that made it, remove it)."""
        del self.head, self.rows
        self.shm.close()
        if self.owner:
            self.shm.unlink()


#: what a status line says of a real-time run over its goal
NOT_VALID = "NOT VALID for comfort figures"


def run_state(feed: Feed, last: np.ndarray) -> dict:
    """The run's state from its last feed row: ``periods``, ``t`` [s], ``missed`` and its ``share`` of the
    periods, ``valid`` (None in lock-step, else whether the share is within the goal), ``latency_us``,
    the driver's last E2E outcome's name and the CURRENT frames it did not use, the ECU's state and faults."""
    p, missed = int(last[COL["periods"]]), int(last[COL["missed"]])
    goal = feed.goal
    share = missed / max(p, 1)
    return {"periods": p, "t": float(last[COL["t"]]), "missed": missed, "share": share,
            "goal": goal["missed_share"] if goal else None,
            "valid": None if goal is None else share <= goal["missed_share"],
            "latency_us": float(last[COL["latency_us"]]), "e2e": E2EStatus.name_of(last[COL["e2e_last"]]),
            "e2e_bad": int(last[COL["e2e_bad"]]), "ecu_state": int(last[COL["ecu_state"]]),
            "ecu_faults": int(last[COL["ecu_faults"]])}


def status_parts(feed: Feed, last: np.ndarray, html: bool = False) -> list[str]:
    """The run's status (:func:`run_state`) in parts: running or ended, the periods, the simulated time, in
    real time the missed share against the goal (:data:`NOT_VALID` over it) and the latency, the driver's last
    E2E outcome and the CURRENT frames it did not use, the ECU's state and faults. ``html``: the live view's
    markup (the state in bold, the periods in ``<span id='periods'>``, NOT VALID in red)."""
    s = run_state(feed, last)
    ended = "run ended" if feed.done else "running"
    parts = [f"<b>{ended}</b>" if html else ended,
             f"periods <span id='periods'>{s['periods']}</span>" if html else f"periods {s['periods']}",
             f"t = {s['t']:.2f} s"]
    if s["valid"] is not None:
        bad = f"<b style='color:#d62728'>{NOT_VALID}</b>" if html else NOT_VALID
        parts.append(f"missed {s['missed']} ({100 * s['share']:.3f} %, goal ≤ {100 * s['goal']:g} %)"
                     + ("" if s["valid"] else f" {bad}"))
        lat = s["latency_us"]
        parts.append(f"latency {lat:.0f} µs" if math.isfinite(lat) else "latency: missed")
    parts.append(f"driver E2E {s['e2e']}, {s['e2e_bad']} not used")
    parts.append(f"ECU state {s['ecu_state']}, faults 0x{s['ecu_faults']:x}")
    return parts


class TerminalStatus:
    """The run's status on a terminal once a second: the progress bar's postfix from the feed's last row.
    ``__call__(k)`` is the loops' ``progress`` callback (every 0.1 s of simulated time, between periods)."""

    def __init__(self, bar, feed: Feed | None, every_s: float = 1.0):
        self.bar, self.feed, self.every_s = bar, feed, every_s
        self.next = time.monotonic() + every_s

    def __call__(self, k: int) -> None:
        self.bar.update(k)
        if self.feed is not None and time.monotonic() >= self.next:
            self.next += self.every_s
            last = self.feed.last()
            if last is not None:
                self.bar.set_postfix_str(terminal_status(self.feed, last), refresh=False)


def terminal_status(feed: Feed, last: np.ndarray) -> str:
    """The short form of :func:`status_parts` that fits beside a progress bar on an 80-column terminal."""
    s = run_state(feed, last)
    parts = [f"t {s['t']:.1f} s"]
    if s["valid"] is not None:
        parts.append(f"missed {100 * s['share']:.3f} % (goal {100 * s['goal']:g} %)"
                     + ("" if s["valid"] else f" {NOT_VALID}"))
    parts += [f"E2E {s['e2e']} ({s['e2e_bad']} unused)", f"ECU {s['ecu_state']}/0x{s['ecu_faults']:x}"]
    return ", ".join(parts)


@contextmanager
def run_feed(fs: float, goal: dict | None = None, rows_per_s: float = 10.0):
    """A feed with no view (the terminal's status line): created for the run, removed after it."""
    feed = Feed.create(fs, max(1, int(round(fs / rows_per_s))), goal)
    try:
        yield feed
    finally:
        feed.close()


#: seconds the view process has to say it serves before the run gives up on it
VIEW_START_S = 60.0


@contextmanager
def live_view(fs: float, port: int, goal: dict | None = None, hold_s: float = 0.0, rows_per_s: float = 100.0,
              cpus: set[int] | None = None):
    """The run's side of ``--view``: a feed, the view process serving it on 127.0.0.1:``port``
    (``python -m mrseat.hil.view``), its address printed; yields the feed. After the run the view says "run
    ended" and stays up ``hold_s`` seconds, then it is stopped and the feed removed. A view that cannot start
    (the port taken, Bokeh missing) is one :class:`InputError` before the run starts. ``cpus``: the CPUs the
    view process may run on (Linux affinity; the real-time loop's ``--cpu`` left out)."""
    if importlib.util.find_spec("bokeh") is None:
        raise InputError("the live view needs Bokeh: pip install -e '.[view]'")
    feed = Feed.create(fs, max(1, int(round(fs / rows_per_s))), goal)
    proc = None
    err = tempfile.TemporaryFile(mode="w+")  # the server's log: a pipe nobody reads could fill and stop it
    try:
        proc = subprocess.Popen([sys.executable, "-m", "mrseat.hil.view", feed.name, "--port", str(int(port))],
                                stdout=subprocess.PIPE, stderr=err, text=True)
        if cpus and hasattr(os, "sched_setaffinity"):
            os.sched_setaffinity(proc.pid, cpus)
        line = proc.stdout.readline()  # the view prints its address once it serves, or ends with one line
        if not line.startswith("live view:"):
            proc.wait(timeout=VIEW_START_S)
            err.seek(0)
            why = (err.read().strip().splitlines() or ["no message"])[-1]
            raise InputError(f"the live view did not start: {why}")
        print(line.strip(), flush=True)
        yield feed
        feed.finish()
        if hold_s > 0:
            print(f"live view: run ended; serving it {hold_s:g} s more (Ctrl-C ends it)", flush=True)
            try:
                time.sleep(hold_s)
            except KeyboardInterrupt:
                pass
    finally:
        if proc is not None and proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                proc.kill()
        feed.close()
        err.close()
