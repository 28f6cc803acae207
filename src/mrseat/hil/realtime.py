"""The HIL in real time: wall-clock periods paced to absolute deadlines, each period timed stage by stage.

Each period the plant node sends SENSOR at its scheduled time, the ECU answers with CURRENT, and the plant
waits for it until the period ends (a missed deadline otherwise: the damper driver applies its fall-back),
then steps. Two loops:

- ``one-thread`` (the default): one thread runs both nodes in turn, the ECU node taking SENSOR off the bus
  as soon as it is there. Nothing is handed between threads, so no period waits for the interpreter lock or
  for a thread to wake up; the bus, the frames, the E2E and the C ECU are the same objects as in
  ``two-threads``. This is the loop for the in-process bus and for an ECU that answers within the period.
- ``two-threads``: the ECU node blocks on the bus in a thread of its own, as a node beside the plant would.
  Each SENSOR frame then costs a thread wake-up and two hand-overs of the interpreter lock (measured in the
  stage timing as ``handover`` and ``receive``).

An ECU in a process of its own, on a real bus, is ``mrseat hil ecu`` beside ``mrseat hil plant``.

Pacing: each period's start is an absolute target on CLOCK_MONOTONIC (``time.perf_counter_ns``), never a
relative sleep, so a late period cannot make the next late and the schedule stays on its grid (a late period
is not made up); the grid is anchored after period 0, which warms caches and compiled code up (about 16 ms
here, not counted as late for the periods after it). The tuned loop spins to the target (a vCPU left idle between periods wakes up late: measured
0.4 % missed at 1 kHz against 0.1 % spinning, issue 18); with ``spin_s`` finite it sleeps with
``clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)`` until ``spin_s`` before the target, with the thread's
timer slack at 1 ns (Linux's default slack, 50 us, is added to every wake-up otherwise).

Stage timing (``stats["stages_us"]``, hil.json), per period from CLOCK_MONOTONIC time stamps [us]:

- ``pace``: wake-up after the target (the send jitter: the OS's and the machine's);
- ``send``: SENSOR made (codec, E2E) and put on the bus (python-can's send);
- ``handover`` (two threads): until the ECU thread took SENSOR off the bus (thread wake-up, the lock);
- ``ecu``: the ECU node: frames off the bus, the C ECU's receive and period (cffi), CURRENT made and sent;
- ``receive``: until the plant had CURRENT and its driver had checked it;
- ``step``: FORCE when due, the plant's step (compiled), the sensors.

``work`` is send to the end of step: the loop's own time a period. A *late* period missed its deadline or
took longer than the goal's p99 latency; each is put down to the stage that ran longest beyond its own
median, and counted as *off the CPU* when that stage ran more than :data:`OFF_CPU_FACTOR` times its median
and at least :data:`OFF_CPU_US` longer: no stage's work varies that much (no allocation, GC off, no I/O), so
the thread was not running -- preempted, interrupted, or its vCPU descheduled by the hypervisor. That is
the machine's share; the rest is the loop's. The bench (``tools/bench/bench_realtime.py``) measures the
machine without the loop beside it (rt-tests' ``oslat`` and ``cyclictest``).
"""
from __future__ import annotations

import ctypes
import ctypes.util
import gc
import os
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np
from mrseat.controllers import Command
from mrseat.errors import InputError
from mrseat.hil.bus import log_channel, open_pair, tx_delay
from mrseat.hil.nodes import EcuNode, FrameLog, PlantNode
from mrseat.hil.periods import period_run
from mrseat.hil.runner import HILResult, feed_row, saturation, setup_run
from mrseat.simulate import Scenario, history
from threadpoolctl import threadpool_limits

#: the real-time goals (issue 18/31): the share of deadlines a run may miss by rate [Hz], and its p99 latency [us]
REALTIME_GOAL_MISSED = {1000.0: 0.001, 2000.0: 0.005}
REALTIME_GOAL_P99_US = 500.0
#: the loops :func:`run_realtime` runs (the module docstring)
LOOPS = ("one-thread", "two-threads")
#: a late period's longest stage counts as off the CPU beyond this many times its median ...
OFF_CPU_FACTOR = 10.0
#: ... and at least this much longer [us]
OFF_CPU_US = 100.0
#: GIL switch interval during a tuned run [s] (CPython's default is 5e-3)
REALTIME_SWITCH_INTERVAL = 1e-4
#: The pacing loop sleeps until this long before a period's start, then spins [s]: the tuned loop spins
#: the whole period (measured: a vCPU left idle between periods wakes up late, 0.4 % missed at 1 kHz
#: with a 0.3 ms spin against 0.1 % spinning throughout; it costs one core), the untuned one 0.3 ms.
SPIN_S = {True: float("inf"), False: 3e-4}
#: ... and under SCHED_FIFO [s]: a real-time thread that never sleeps is throttled by the kernel
#: (sched_rt_runtime_us: 50 ms of every second; measured: send jitter p99 40 ms), and it wakes up on time
PRIORITY_SPIN_S = 5e-5


def realtime_goal(fs: float) -> dict:
    """The goal a real-time run at ``fs`` [Hz] is held to: the missed share of the nearest rate at or above it
    (0.1 % up to 1 kHz, 0.5 % above), p99 latency <= 500 us."""
    rate = min((r for r in REALTIME_GOAL_MISSED if r >= fs), default=max(REALTIME_GOAL_MISSED))
    return {"missed_share": REALTIME_GOAL_MISSED[rate], "latency_p99_us": REALTIME_GOAL_P99_US}


def cpu_steal() -> tuple[int, int]:
    """(steal, total) jiffies of all CPUs from /proc/stat (Linux; zeros elsewhere): the share of CPU time the
    hypervisor took from this virtual machine is their difference over a run."""
    try:
        f = [int(x) for x in Path("/proc/stat").read_text().splitlines()[0].split()[1:]]
    except (OSError, ValueError, IndexError):
        return 0, 0
    return (f[7] if len(f) > 7 else 0), sum(f[:8])


def realtime_verdict(stats: dict, fs: float) -> dict:
    """Whether a real-time run met its goal (:func:`realtime_goal`): ``{"goal", "met", "why"}``; a run that did
    not is not valid for comfort figures (its fall-backs and late commands are in them)."""
    goal = realtime_goal(fs)
    why = []
    if stats["missed_share"] > goal["missed_share"]:
        why.append(f"missed {100 * stats['missed_share']:.3f} % of its deadlines (goal <= "
                   f"{100 * goal['missed_share']:g} %)")
    p99 = stats["latency_us"]["p99"]
    if not (p99 <= goal["latency_p99_us"]):
        why.append(f"p99 command latency {p99:.0f} us (goal <= {goal['latency_p99_us']:g} us)")
    return {"goal": goal, "met": not why, "why": "; ".join(why)}


class _Clock:
    """Absolute sleeps on CLOCK_MONOTONIC (the clock of ``time.perf_counter_ns`` on Linux):
    ``clock_nanosleep(TIMER_ABSTIME)`` through libc where there is one, with the thread's timer slack set to
    1 ns; elsewhere a relative ``time.sleep`` to the same target."""

    CLOCK_MONOTONIC, TIMER_ABSTIME, PR_SET_TIMERSLACK = 1, 1, 29

    class _Timespec(ctypes.Structure):
        _fields_ = [("tv_sec", ctypes.c_long), ("tv_nsec", ctypes.c_long)]

    def __init__(self):
        self.libc = None
        if sys.platform.startswith("linux") and time.get_clock_info("perf_counter").implementation \
                == "clock_gettime(CLOCK_MONOTONIC)":
            try:
                self.libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
                self.libc.clock_nanosleep.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.POINTER(self._Timespec),
                                                      ctypes.c_void_p]
            except (OSError, AttributeError):
                self.libc = None
        self.ts = self._Timespec()
        self.how = "clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)" if self.libc else "time.sleep to the target"

    def fine_slack(self) -> None:
        """This thread's timer slack to 1 ns (Linux; nothing elsewhere)."""
        if self.libc is not None:
            self.libc.prctl(self.PR_SET_TIMERSLACK, 1, 0, 0, 0)

    def sleep_until(self, t_ns: int) -> None:
        """Sleep until CLOCK_MONOTONIC reads ``t_ns`` [ns] (returns at once when it has passed)."""
        if self.libc is None:
            rem = t_ns - time.perf_counter_ns()
            if rem > 0:
                time.sleep(rem * 1e-9)
            return
        self.ts.tv_sec, self.ts.tv_nsec = divmod(t_ns, 1_000_000_000)
        while self.libc.clock_nanosleep(self.CLOCK_MONOTONIC, self.TIMER_ABSTIME, ctypes.byref(self.ts), None) == 4:
            pass  # EINTR (a signal, Ctrl-C): the target is absolute, so sleep on to it


@contextmanager
def tuned_process(enable: bool):
    """What a wall-clock loop in CPython needs, undone afterwards: the cyclic garbage collector off (its
    pauses run to milliseconds; the loop allocates nothing cyclic, so reference counting frees it all),
    what exists frozen out of its reach, BLAS at one thread, and a short GIL switch interval so the ECU
    thread gets the interpreter as soon as its frame is there (CPython's default waits up to 5 ms)."""
    if not enable:
        yield {}
        return

    old_si, was = sys.getswitchinterval(), gc.isenabled()
    gc.collect()
    gc.freeze()
    gc.disable()
    sys.setswitchinterval(REALTIME_SWITCH_INTERVAL)
    try:
        limits = threadpool_limits(1)
    except ImportError:  # optional: the loop itself calls no BLAS
        limits = None
    try:
        yield {"gc": "frozen and disabled", "switch_interval_s": REALTIME_SWITCH_INTERVAL}
    finally:
        sys.setswitchinterval(old_si)
        gc.unfreeze()
        if was:
            gc.enable()
        if limits is not None:
            limits.unregister()


def _try_priority() -> tuple[str, object]:
    """SCHED_FIFO for the calling thread where the OS allows it (root or CAP_SYS_NICE); returns what was
    set and what to restore (:func:`_restore_priority`)."""
    try:
        before = (os.sched_getscheduler(0), os.sched_getparam(0))
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(10))
        return "SCHED_FIFO 10", before
    except (AttributeError, OSError):
        return "normal (SCHED_FIFO not permitted)", None


def _restore_priority(before) -> None:
    if before is not None:
        try:
            os.sched_setscheduler(0, before[0], before[1])
        except OSError:
            pass


#: the time stamps a period records (columns of the loop's array), CLOCK_MONOTONIC [ns]
_DUE, _WOKE, _SENT, _HEARD, _REPLIED, _RECEIVED, _STEPPED = range(7)


def _quantiles(x: np.ndarray) -> dict:
    if not len(x):
        return {"p50": float("nan"), "p99": float("nan"), "max": float("nan")}
    return {"p50": float(np.percentile(x, 50)), "p99": float(np.percentile(x, 99)), "max": float(np.max(x))}


def stage_timing(ts: np.ndarray, answered: np.ndarray, late: np.ndarray, two_threads: bool) -> dict:
    """The stage breakdown of a run (the module docstring) from its time stamps ``ts`` [ns] (n x 7, the
    ``_DUE`` .. ``_STEPPED`` columns), which periods had their command in time (``answered``) and which
    were late (``late``, the missed ones included): per stage p50/p99/max [us] over the answered periods, the
    loop's work a period, and what the late periods had in common (a missed period's wait for CURRENT is
    its ``receive``, or its ``handover`` when the ECU thread took SENSOR too late), and when they came: the late
    periods in each second of the run (``late.per_second``, from the first period's deadline)."""
    us = (ts.astype(np.float64)) * 1e-3
    st = {"pace": us[:, _WOKE] - us[:, _DUE], "send": us[:, _SENT] - us[:, _WOKE]}
    if two_threads:
        st["handover"] = us[:, _HEARD] - us[:, _SENT]
        st["ecu"] = us[:, _REPLIED] - us[:, _HEARD]
    else:
        st["ecu"] = us[:, _REPLIED] - us[:, _SENT]
    st["receive"] = us[:, _RECEIVED] - us[:, _REPLIED]
    st["step"] = us[:, _STEPPED] - us[:, _RECEIVED]
    out = {name: _quantiles(d[answered]) for name, d in st.items()}
    work = us[:, _STEPPED] - us[:, _WOKE]
    out["work"] = _quantiles(work[answered])
    med = {name: (out[name]["p50"] if np.isfinite(out[name]["p50"]) else 0.0) for name in st}
    names = [n for n in st if n != "step"]  # a period's latency ends when it has the command
    by, off = dict.fromkeys(names, 0), 0
    for k in np.flatnonzero(late):
        excess = {n: st[n][k] - med[n] for n in names}
        worst = max(excess, key=excess.get)
        by[worst] += 1
        if st[worst][k] > OFF_CPU_FACTOR * max(med[worst], 1.0) and excess[worst] >= OFF_CPU_US:
            off += 1
    second = ((ts[:, _DUE] - ts[0, _DUE]) // 1_000_000_000).astype(np.int64) if len(ts) else np.zeros(0, np.int64)
    per_second = np.bincount(second[late], minlength=int(second[-1]) + 1 if len(ts) else 0)
    return {"stages_us": out,
            "late": {"periods": int(np.count_nonzero(late)), "missed": int(np.count_nonzero(~answered)), "by_stage": by,
                     "off_cpu": off, "per_second": [int(c) for c in per_second],
                     "rule": f"late: missed, or latency above the goal's p99; put down to the stage longest beyond "
                             f"its median; off the CPU when that stage ran > {OFF_CPU_FACTOR:g} x its median and "
                             f">= {OFF_CPU_US:g} us longer"}}


def _check_loop(loop: str, priority: bool) -> None:
    if loop not in LOOPS:
        raise InputError(f"the real-time loop is one of {', '.join(LOOPS)}, got {loop!r}")
    if priority and (os.cpu_count() or 1) < 2:
        raise InputError("--priority needs at least two cores: on one, the SCHED_FIFO plant thread's pacing starves "
                         "the ECU thread (measured in the one-core QEMU guest: every deadline missed)")


def check_cpu(cpu: int | None) -> set[int]:
    """The CPUs left to everything but the loop when it runs on ``cpu`` (None: no pinning, every CPU this process
    may use); an :class:`InputError` when this OS cannot pin or ``cpu`` is not one this process may use."""
    allowed = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else set(range(os.cpu_count() or 1))
    if cpu is None:
        return set(allowed)
    if not hasattr(os, "sched_setaffinity"):
        raise InputError("--cpu needs an OS that pins threads to CPUs (Linux)")
    if cpu not in allowed:
        raise InputError(f"--cpu {cpu}: not a CPU this process may use ({', '.join(map(str, sorted(allowed)))})")
    return set(allowed) - {cpu}


def run_realtime(sc: Scenario, controller: str = "fw-adrc", bus: str = "auto", interface: str | None = None,
                 channel: str | None = None, bitrate: float = 1e6, status_rate: float = 10.0,
                 logs=None, seed: int | None = None, bus_kwargs: dict | None = None, progress=None,
                 tuned: bool = True, priority: bool = False, spin_s: float | None = None,
                 loop: str = "one-thread", feed=None, cpu: int | None = None) -> HILResult:
    """Real-time mode (the module docstring): wall-clock periods, the ECU answering within each.

    Reported in ``stats``: the command latency (send -> reply) p50 / p99 / max [us], missed deadlines, the
    send-time jitter, the stage timing, the CPU time the hypervisor took (steal) and the load, and the
    verdict against the goal (:func:`realtime_verdict`). Not deterministic: the numbers depend on the machine.

    ``tuned`` (default) runs the loop as :func:`tuned_process` sets the interpreter up, the frame logs
    written after the run (a BLF writer compresses in the loop's thread otherwise); ``priority`` asks the OS
    for SCHED_FIFO for the loop's threads. ``spin_s`` [s]: how long before each period the pacing stops
    sleeping and spins (default :data:`SPIN_S`); ``loop``: one of :data:`LOOPS`; ``feed``
    (:class:`mrseat.hil.feed.Feed`): a row every ``feed.every`` periods for the live view, after the period's
    work (a dozen stores into shared memory: the view runs in a process of its own); ``cpu``: the CPU the loop's
    threads run on (Linux affinity, restored after the run), so that a browser or the view on the other CPUs
    does not take the loop's (measured in docs/hil.md).
    """
    _check_loop(loop, priority)
    check_cpu(cpu)
    load, iface, chan, plant, sensors, ctrl, paths = setup_run(sc, controller, bus, interface, channel, bitrate,
                                                            status_rate, logs, seed)
    b_plant, b_ecu, writers = open_pair(iface, chan, bitrate, bus_kwargs, paths)
    lock = threading.Lock()
    log_inner = FrameLog(writers, channel=log_channel(iface, chan))
    deferred: list = []
    stop = threading.Event()
    held = {"thread": None, "priority": None, "affinity": None}  # what the run took, given back at its end

    def log(msg):
        if tuned:
            deferred.append(msg)  # list.append is atomic under the GIL
        else:
            with lock:
                log_inner(msg)

    def give_back():
        stop.set()
        if held["thread"] is not None:
            held["thread"].join(timeout=2)
        _restore_priority(held["priority"])
        if held["affinity"] is not None:
            os.sched_setaffinity(0, held["affinity"])

    def write_logs():  # after the run: the frames the tuned loop deferred, then the files closed
        for m in deferred:
            log_inner(m)
        for w in writers:
            w.stop()

    done, missed = 0, 0
    with period_run(give_back, b_plant.shutdown, b_ecu.shutdown, write_logs) as run:
        pn = PlantNode(b_plant, plant, sc, tx_delay(bitrate), log, sensors=sensors)
        en = EcuNode(b_ecu, ctrl, sc, log, status_every=int(round(sc.fs / status_rate)))
        two = loop == "two-threads"
        n = sc.periods(plant.t_end)
        ts = np.zeros((n, 7), np.int64)
        ecu_ts = np.zeros((n, 2), np.int64)  # the ECU thread's (heard, replied), in the order it answered
        prio = {}

        def ecu_loop():
            if priority:
                prio["ecu"], _ = _try_priority()  # the thread ends with the run: nothing to restore
            j = 0
            while not stop.is_set():
                if en.poll(0.05, respond_if_silent=False) is not None and j < n:
                    ecu_ts[j] = en.heard_ns, en.replied_ns
                    j += 1

        T_ns = int(round(1e9 / sc.fs))
        outs = [None] * n
        answered = np.zeros(n, bool)
        # what the HIL's figure shows of each period (hil/plots.py): a few scalar stores after the period's work
        ecu_state, ecu_faults, plant_safe, driver_e2e = (np.zeros(n, np.int64) for _ in range(4))
        ecu_current = np.zeros(n)
        steal0 = cpu_steal()
        clock = _Clock()
        with tuned_process(tuned) as setup:
            if cpu is not None:  # before the ECU thread starts: it inherits the mask
                held["affinity"] = os.sched_getaffinity(0)
                os.sched_setaffinity(0, {cpu})
            if two:
                held["thread"] = threading.Thread(target=ecu_loop, name="mrseat-ecu", daemon=True)
                held["thread"].start()
            if priority:
                prio["plant"], held["priority"] = _try_priority()
            clock.fine_slack()
            now, yield_ = time.perf_counter_ns, time.sleep
            spin = (PRIORITY_SPIN_S if priority else SPIN_S[tuned]) if spin_s is None else spin_s
            spin_ns = int(spin * 1e9) if np.isfinite(spin) else None
            t0 = now() + 20_000_000
            # long: the period's time stamps are taken in one frame, with no call between them that is not
            # the period's own work (a helper per stage would add its call to every stage it times)
            for k in run.periods(n, progress, max(1, int(sc.fs // 10))):
                due = t0 + k * T_ns
                row = ts[k]
                if spin_ns is not None and due - now() > spin_ns:
                    clock.sleep_until(due - spin_ns)
                if two:
                    while now() < due:  # sleep(0) gives the GIL (and the core) away each turn: a bare spin
                        yield_(0)       # would keep the ECU thread waiting on a SCHED_FIFO thread
                else:
                    while now() < due:
                        pass
                woke = now()
                pn.send()
                sent = now()
                end_s = (due + T_ns - now()) * 1e-9
                if not two and en.poll(max(0.0, end_s), respond_if_silent=False) is not None:
                    row[_HEARD], row[_REPLIED] = sent, en.replied_ns
                i = pn.receive(max(0.0, (due + T_ns - now()) * 1e-9))
                received = now()
                # CURRENT within the period (whatever its E2E outcome: the driver's business); one taken off
                # the queue after the period's end (the thread was off the CPU) is late, a missed deadline
                ok = answered[k] = pn.commanded and received <= due + T_ns
                missed += not ok  # so far (the feed's; the stats count them again from answered)
                outs[k] = pn.step(i)
                row[_DUE], row[_WOKE], row[_SENT], row[_RECEIVED], row[_STEPPED] = due, woke, sent, received, now()
                ecu_faults[k], ecu_state[k] = en.status
                plant_safe[k], driver_e2e[k], ecu_current[k] = pn.applied_safe, pn.driver.last_status, en.i_cmd
                done = k + 1
                if feed is not None and k % feed.every == 0:
                    feed.put(feed_row(pn, en, outs[k], i, missed, (received - woke) * 1e-3 if ok else float("nan"),
                                      done))
                if k == 0:  # the first period warms caches and compiled code up (about 16 ms here): the grid
                    t0 = now()  # starts after it, period 1 one period from now

    n = done
    ts, answered = ts[:n], answered[:n]
    if two:  # each period gets the ECU's first answer to a SENSOR heard after it was sent, before the next
        heard = ecu_ts[ecu_ts[:, 0] > 0]
        j = np.searchsorted(heard[:, 0], ts[:, _SENT])
        nxt = np.append(ts[1:, _SENT], np.iinfo(np.int64).max)
        has = j < len(heard)
        has[has] &= heard[j[has], 0] < nxt[has]
        ts[has, _HEARD:_REPLIED + 1] = heard[j[has]]
    silent = ts[:, _REPLIED] == 0  # no answer from the ECU at all: its stages end when SENSOR was sent
    answered &= ~silent
    ts[silent, _HEARD:_REPLIED + 1] = ts[silent, _SENT:_SENT + 1]
    lat = (ts[:, _RECEIVED] - ts[:, _WOKE]) * 1e-3
    hist = history(outs[:n], [Command(float("nan"))] * n, n)
    hist["latency_us"] = np.where(answered, lat, np.nan)  # per period; NaN where the deadline was missed
    hist["ecu_state"], hist["ecu_faults"], hist["plant_safe"] = ecu_state[:n], ecu_faults[:n], plant_safe[:n]
    hist["driver_e2e"], hist["ecu_current"] = driver_e2e[:n], ecu_current[:n]
    timing = _timing_stats(ts, answered, lat, two, sc.fs)
    stats = {
        "bus": {"interface": iface, "channel": chan, "bitrate": bitrate},
        "timing": "real time (wall clock)",
        "loop": loop,
        "pacing": ("spin to the target" if spin_ns is None else f"{clock.how}, then spin {spin * 1e6:.0f} us"),
        "period_us": T_ns * 1e-3,
        "periods": timing.pop("periods"),
        "interrupted": run.interrupted,
        **timing,
        "frames_total": log_inner.total,
        "bus_load_scheduled": load,
        "e2e_ecu": en.outcomes,
        "e2e_plant": pn.outcomes,
        "process": {**setup, "priority": prio or "normal", "tuned": tuned, "cpu": "any" if cpu is None else cpu},
        **saturation(pn, en),
    }
    steal1 = cpu_steal()
    stats["steal_share"] = (steal1[0] - steal0[0]) / max(steal1[1] - steal0[1], 1)
    stats["load_average"] = list(os.getloadavg())
    stats["verdict"] = realtime_verdict(stats, sc.fs)
    return HILResult(hist, stats)


def _timing_stats(ts: np.ndarray, answered: np.ndarray, lat: np.ndarray, two_threads: bool, fs: float) -> dict:
    """The run's timing figures from its per-period stamps ``ts`` [ns] (:func:`run_realtime`): the periods, the
    command latency of the answered periods ``lat`` [us], the missed deadlines, the send-time jitter and the
    stage timing (:func:`stage_timing`); ``fs`` [Hz] is the control rate."""
    n = len(ts)
    jitter = (ts[:, _WOKE] - ts[:, _DUE]) * 1e-3
    goal = realtime_goal(fs)
    return {
        "periods": n,
        "latency_us": _quantiles(lat[answered]),
        "missed_deadlines": int(n - np.count_nonzero(answered)),
        "missed_share": float(n - np.count_nonzero(answered)) / max(n, 1),
        "jitter_us": {"rms": float(np.sqrt(np.mean(jitter**2))) if n else float("nan"),
                      "p99": float(np.percentile(np.abs(jitter), 99)) if n else float("nan"),
                      "max": float(np.max(np.abs(jitter))) if n else float("nan")},
        **stage_timing(ts, answered, ~answered | (lat > goal["latency_p99_us"]), two_threads),
    }
