"""The HIL runner: plant and ECU nodes over a python-can bus, lock-step in simulated time.

Lock-step: each period the plant sends SENSOR, the ECU answers with CURRENT,
and the plant applies it after the two frames' transmission time at the
bitrate (worst-case stuffing: 2 x 135 bits = 270 us at 1 Mbit/s), then sends
FORCE when it is due (every ``frames.monitor_every`` periods, 100 Hz by
default: it never delays the command) and steps.
The closed loop is deterministic, and equals ``mrseat simulate`` run with the
same seed, ``frames=True`` (the frames' resolution) and that delay -- bit for
bit (tested).

Buses and frame logs: :mod:`mrseat.hil.bus` (``auto`` takes SocketCAN ``vcan0`` when it is up, else
python-can's in-process ``virtual`` bus, both nodes in one process, each with its own bus instance on a
private channel); the periods and what ends them (Ctrl-C, errors): :mod:`mrseat.hil.periods`; the real-time
mode: :mod:`mrseat.hil.realtime`.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from mrseat import interrupts
from mrseat.can import e2e, frames
from mrseat.controllers import Command
from mrseat.controllers.c_chain import FW_NAMES, FirmwareController
from mrseat.errors import BusError, InputError
from mrseat.fw import pil
from mrseat.hil import busload
from mrseat.hil.bus import check_log_paths, log_channel, open_bus, open_node, open_pair, resolve_bus, tx_delay
from mrseat.hil.faults import FaultyBus
from mrseat.hil.nodes import EcuNode, FrameLog, PlantNode
from mrseat.hil.periods import period_run
from mrseat.jit import COMPILED
from mrseat.kernel.plant import CompiledPlant
from mrseat.models.plant import Plant
from mrseat.simulate import Scenario, history


def _check_controller(controller: str):
    if controller not in FW_NAMES:
        raise InputError(f"the HIL ECU runs a firmware controller ({', '.join(FW_NAMES)}), got {controller!r}")


def run_ecu(sc: Scenario, controller: str, interface: str, channel: str, bitrate: float = 1e6,
            status_rate: float = 10.0, idle_timeout: float = 3.0, first_timeout: float = 30.0,
            bus_kwargs: dict | None = None, feed=None) -> dict:
    """The ECU node on its own (a process of its own): answers every SENSOR frame until the bus
    is silent for ``idle_timeout`` seconds (``first_timeout`` before the first frame). Ctrl-C ends it
    with the counts so far (``interrupted`` set). ``feed``: a row every ``feed.every`` periods for the live
    view (:func:`ecu_feed_row`)."""
    _check_controller(controller)
    ctx = sc.replace(frames=True).context()  # the ECU runs over frames: the frames' limits are its supervisor's
    ctrl = FirmwareController(controller)
    ctrl.reset(ctx)
    log = FrameLog()
    bus = open_bus(interface, channel, bitrate, bus_kwargs=bus_kwargs)
    en = EcuNode(bus, ctrl, sc, log, status_every=int(round(sc.fs / status_rate)))
    en.keep_sensor = feed is not None
    # start the ECU first: the plant's first frames are lost if nobody listens yet
    print(f"mrseat hil ecu: listening on {interface} {channel}", flush=True)
    periods, interrupted = 0, False
    t0 = time.perf_counter()
    try:
        while True:
            cmd = en.poll(first_timeout if periods == 0 else idle_timeout, respond_if_silent=False)
            if cmd is None:
                break
            periods += 1
            if feed is not None and (periods - 1) % feed.every == 0:
                feed.put(ecu_feed_row(en, periods))
    except KeyboardInterrupt:
        interrupted = True
        interrupts.handled()  # the counts so far are returned, marked interrupted
    finally:
        bus.shutdown()
    return {"periods": periods, "frames_sent": log.total, "e2e_ecu": en.outcomes,
            "wall_s": time.perf_counter() - t0, "interrupted": interrupted}


#: Periods in a row with nothing heard after which a plant on its own gives up (the ECU is gone).
SILENT_PERIODS = 5


def run_plant(sc: Scenario, interface: str, channel: str, bitrate: float = 1e6, logs=None,
              reply_timeout: float = 2.0, seed: int | None = None, bus_kwargs: dict | None = None,
              progress=None, feed=None) -> "HILResult":
    """The plant node on its own (a process of its own), lock-step with an ECU on the same bus.
    ``feed`` (:class:`mrseat.hil.feed.Feed`): a row every ``feed.every`` periods for the live view
    (:func:`plant_feed_row`).

    Raises :class:`BusError` when nothing answers the first period within ``reply_timeout`` [s], or
    :data:`SILENT_PERIODS` periods in a row later (the ECU is not there, or has stopped). Ctrl-C ends the
    run with the periods so far (``stats["interrupted"]``)."""
    sc.validate()
    seed = sc.seed if seed is None else seed
    ctx = sc.context()
    plant = (CompiledPlant if COMPILED else Plant)(sc.excitation(seed), ctx.seat, ctx.damper)
    paths = check_log_paths(logs)
    bus, writers = open_node(interface, channel, bitrate, bus_kwargs, paths)
    silent, done = 0, 0
    with period_run(bus.shutdown, *(w.stop for w in writers)) as run:
        log = FrameLog(writers, wall=True, channel=log_channel(interface, channel))
        pn = PlantNode(bus, plant, sc, tx_delay(bitrate), log, log_received=True, sensors=sc.sensor_chain(seed))
        n = sc.periods(plant.t_end)
        outs = [None] * n
        plant_safe, driver_e2e = np.zeros(n, np.int64), np.zeros(n, np.int64)
        t0 = time.perf_counter()
        for k in run.periods(n, progress, max(1, int(sc.fs // 10))):
            pn.send()
            i = pn.receive(reply_timeout if silent == 0 else 0.05 * reply_timeout)
            silent = silent + 1 if pn.heard == 0 else 0
            if silent and k == 0:
                raise BusError(f"no ECU answered on {interface} {channel} within {reply_timeout:g} s: start "
                               "'mrseat hil ecu' on the same bus first")
            if silent >= SILENT_PERIODS:
                raise BusError(f"the ECU stopped answering on {interface} {channel} at t = {plant.t:.3f} s "
                               f"({SILENT_PERIODS} periods without a frame)")
            plant_safe[k], driver_e2e[k] = pn.applied_safe, pn.driver.last_status
            outs[k] = pn.step(i)
            done = k + 1
            if feed is not None and k % feed.every == 0:
                feed.put(plant_feed_row(pn, outs[k], i, periods=done))
        _drain(bus, log, run)
    hist = history(outs[:done], [Command(float("nan"))] * done, done)
    hist["plant_safe"], hist["driver_e2e"] = plant_safe[:done], driver_e2e[:done]
    stats = {"bus": {"interface": interface, "channel": channel, "bitrate": bitrate},
             "frames_logged": log.total,
             "frames_logged_by_id": {_frame_name(k): v for k, v in sorted(log.sent.items())},
             "e2e_plant": pn.outcomes, "wall_s": time.perf_counter() - t0,
             "tx_delay_s": tx_delay(bitrate), "timing": "lock-step (simulated time), separate processes",
             "periods": done, "interrupted": run.interrupted, **saturation(pn)}
    return HILResult(hist, stats)


def _drain(bus, log, run) -> None:
    """Take the frames still on their way into the ``log`` (the ECU's last STATUS and CURRENT, after the plant's
    last period): until ``bus`` is quiet for 0.2 s or Ctrl-C (``run``'s)."""
    while not run.ctrl_c.is_set():
        m = bus.recv(0.2)
        if m is None:
            break
        log(m)


def saturation(pn: PlantNode, en: EcuNode | None = None) -> dict:
    """What reached its end of scale on the way: the SENSOR/FORCE fields the frames clipped and the readings
    the sensors clipped, per signal, and (with the ECU) the periods whose sample raised a range fault."""
    d = {"clipped": {"frames": dict(sorted(pn.clipped.items())), "sensors": dict(sorted(pn.sensor_clipped.items()))}}
    if en is not None:
        d["range_fault_periods"] = en.range_fault_periods
    return d


def feed_row(pn: PlantNode, en: EcuNode, s, current: float, missed: int = 0, latency_us: float = float("nan"),
             periods: int = 0) -> tuple:
    """One row of the live feed (:data:`mrseat.hil.feed.FIELDS`) after a period: the plant's sample ``s``, the
    ``current`` applied [A], the deadlines ``missed`` so far, this period's ``latency_us`` [us]."""
    bad = sum(n for name, n in pn.driver.outcomes.items() if not e2e.E2EStatus[name].usable)
    faults, state = en.status
    return (s.t, s.a_seat, s.a_floor, s.x_rel, en.i_cmd, current, state, faults, float(pn.applied_safe), missed,
            latency_us, bad, pn.driver.last_status, periods)


def plant_feed_row(pn: PlantNode, s, current: float, periods: int = 0) -> tuple:
    """A row of the live feed from the plant on its own (``hil plant --view``): its sample ``s``, the
    ``current`` applied [A]; the ECU's state and faults as its last STATUS frame said, the commanded current
    as the last usable CURRENT frame said."""
    bad = sum(n for name, n in pn.driver.outcomes.items() if not e2e.E2EStatus[name].usable)
    faults, state = pn.ecu_status
    return (s.t, s.a_seat, s.a_floor, s.x_rel, pn.driver.last_valid, current, state, faults, float(pn.applied_safe),
            0, float("nan"), bad, pn.driver.last_status, periods)


def ecu_feed_row(en: EcuNode, periods: int = 0) -> tuple:
    """A row of the live feed from the ECU on its own (``hil ecu --view``): the last SENSOR frame's readings,
    the current commanded, the ECU's state and faults; what only the plant knows (the applied current, the
    driver's state and E2E outcomes) is NaN."""
    v, nan = en.last_sensor, float("nan")
    faults, state = en.status
    return (en.last_t, v.get("A_seat", nan), v.get("A_floor", nan), v.get("X_rel", nan), en.i_cmd, nan, state, faults,
            nan, 0, nan, nan, nan, periods)


def _frame_name(frame_id: int) -> str:
    try:
        return frames.database().get_message_by_frame_id(frame_id).name
    except KeyError:
        return hex(frame_id)


@dataclass
class HILResult:
    history: dict
    stats: dict = field(default_factory=dict)

    @property
    def interrupted(self) -> bool:
        return bool(self.stats.get("interrupted"))


def setup_run(sc, controller, bus, interface, channel, bitrate, status_rate, logs, seed):
    """What both in-process modes (lock-step here, real time in :mod:`mrseat.hil.realtime`) need, everything checked before anything is opened: the schedule, the bus
    names, the log paths; then plant, sensors, controller."""
    sc.validate()
    _check_controller(controller)
    if not (math.isfinite(status_rate) and 0 < status_rate <= sc.fs):
        raise InputError(f"the STATUS rate must be in (0, {sc.fs:g}] Hz, got {status_rate:g}")
    load = busload.check(busload.hil_schedule(sc.fs, status_rate), bitrate)  # refuses what does not fit
    iface, chan = resolve_bus(bus, interface, channel)
    paths = check_log_paths(logs)
    seed = sc.seed if seed is None else seed
    ctx = sc.replace(frames=True).context()  # the ECU runs over frames: the frames' limits are its supervisor's
    plant = (CompiledPlant if COMPILED else Plant)(sc.excitation(seed), ctx.seat, ctx.damper)
    sensors = sc.sensor_chain(seed)
    ctrl = FirmwareController(controller)
    ctrl.reset(ctx)
    return load, iface, chan, plant, sensors, ctrl, paths


def _emulated_ecu(ecu: str, image, ctrl, fs: float, status_rate: float):
    """The ECU a lock-step run talks to: None for the host build's C ECU (``ecu`` "host"), else the STM32G474
    image ``image`` (an ELF; the preset build's by default) on its emulated part, its configuration checked
    against the chain ``ctrl`` at ``fs`` [Hz] with STATUS at ``status_rate`` [Hz]."""
    if ecu not in pil.ECUS:
        raise InputError(f"unknown ECU {ecu!r}; use one of {', '.join(pil.ECUS)}")
    if ecu != "stm32g4-emu":
        return None
    pil.check_configuration(ctrl.ecu(status_every=int(round(fs / status_rate))))
    return pil.EmulatedEcu(image or pil.DEFAULT_IMAGE, period_us=1e6 / fs)


def _faulty_senders(b_plant, b_ecu, faults, fault_seed: int, log):
    """The buses the plant and the ECU send on: each its own, or a :class:`FaultyBus` around it that injects
    ``faults`` into the frames that node sends (SENSOR and FORCE the plant's, CURRENT and STATUS the ECU's),
    seeded by ``fault_seed``; ``log`` records what went on the bus after the faults."""
    fp = [f for f in faults or () if set(f.frames) & {"SENSOR", "FORCE"}]
    fe = [f for f in faults or () if set(f.frames) & {"CURRENT", "STATUS"}]
    return (FaultyBus(b_plant, fp, fault_seed, log) if fp else b_plant,
            FaultyBus(b_ecu, fe, fault_seed + 1, log) if fe else b_ecu)


def run_lockstep(sc: Scenario, controller: str = "fw-adrc", bus: str = "auto", interface: str | None = None,
                 channel: str | None = None, bitrate: float = 1e6, status_rate: float = 10.0,
                 logs=None, seed: int | None = None, faults: list | None = None, fault_seed: int = 0,
                 bus_kwargs: dict | None = None, progress=None, feed=None, ecu: str = "host",
                 image: str | None = None) -> HILResult:
    """Run plant and ECU in lock-step over one bus; returns the history and the bus statistics.

    ``ecu``: "host", the C ECU of the host build (cffi), or "stm32g4-emu", the STM32G474 image ``image`` (an
    ELF; the preset build's by default) on its emulated part (:mod:`mrseat.fw.pil`: processor in the loop).

    ``logs``: frame log paths (the format from each extension). ``faults``
    (:class:`mrseat.hil.faults.Fault`) act on the frames their sender puts on the bus: SENSOR and FORCE
    at the plant, CURRENT and STATUS at the ECU. ``progress(k)`` is called every 0.1 s of simulated time
    with the periods done since. Ctrl-C ends the run with the periods so far (``stats["interrupted"]``).
    ``feed`` (:class:`mrseat.hil.feed.Feed`): a row every ``feed.every`` periods for the live view.
    """
    load, iface, chan, plant, sensors, ctrl, paths = setup_run(sc, controller, bus, interface, channel, bitrate,
                                                            status_rate, logs, seed)
    emulated = _emulated_ecu(ecu, image, ctrl, sc.fs, status_rate)
    b_plant, b_ecu, writers = open_pair(iface, chan, bitrate, bus_kwargs, paths)
    done = 0
    with period_run(b_plant.shutdown, b_ecu.shutdown, *(w.stop for w in writers)) as run:
        log = FrameLog(writers, channel=log_channel(iface, chan))
        delay = tx_delay(bitrate)
        tx_plant, tx_ecu = _faulty_senders(b_plant, b_ecu, faults, fault_seed, log)
        pn = PlantNode(tx_plant, plant, sc, delay, log, sensors=sensors)
        en = EcuNode(tx_ecu, ctrl, sc, log, status_every=int(round(sc.fs / status_rate)), reply_delay=delay,
                     ecu=emulated)
        n = sc.periods(plant.t_end)
        outs, cmds = [None] * n, [None] * n
        ecu_state, ecu_faults, plant_safe, driver_e2e = (np.zeros(n, np.int64) for _ in range(4))
        wait = 0.0 if iface == "virtual" else 0.5
        t0 = time.perf_counter()
        for k in run.periods(n, progress, max(1, int(sc.fs // 10))):
            t = plant.t
            pn.send()
            cmd = en.poll(wait, t)
            ecu_faults[k], ecu_state[k] = en.status
            i = pn.receive(wait)
            plant_safe[k], driver_e2e[k] = pn.applied_safe, pn.driver.last_status
            outs[k] = pn.step(i)
            cmds[k] = cmd
            done = k + 1
            if feed is not None and k % feed.every == 0:
                feed.put(feed_row(pn, en, outs[k], i, periods=done))
    wall = time.perf_counter() - t0
    hist = _lockstep_history(outs, cmds, done, ecu_state, ecu_faults, plant_safe, driver_e2e)
    return HILResult(hist, _lockstep_stats(iface, chan, bitrate, load, log, pn, en, wall, done, sc.fs,
                                           run.interrupted, faults))


def _lockstep_history(outs, cmds, n: int, ecu_state, ecu_faults, plant_safe, driver_e2e) -> dict:
    """The history of a lock-step run's first ``n`` periods: the plant's samples ``outs`` and the ECU's commands
    ``cmds``, with the ECU's state and faults, the plant's fail-safe flag and the driver's E2E outcome a period."""
    hist = history(outs[:n], cmds[:n], n)
    hist["ecu_state"], hist["ecu_faults"], hist["plant_safe"] = ecu_state[:n], ecu_faults[:n], plant_safe[:n]
    hist["driver_e2e"] = driver_e2e[:n]  # the damper driver's E2E outcome of the period's CURRENT
    hist["ecu_current"] = np.array([c.current for c in cmds[:n]])
    return hist


def _lockstep_stats(iface: str, chan: str, bitrate: float, load: float, log, pn, en, wall: float, n: int, fs: float,
                    interrupted: bool, faults) -> dict:
    """A lock-step run's statistics: the bus ``iface`` ``chan`` at ``bitrate`` [bit/s], its scheduled ``load`` and
    the one measured from the frame ``log`` over ``n`` periods at ``fs`` [Hz], the nodes' (``pn``, ``en``) E2E
    outcomes and saturation, the ``wall`` time [s], whether Ctrl-C ended the run (``interrupted``) and the
    ``faults`` injected."""
    dur = max(n, 1) / fs
    measured = sum(c * busload.frame_bits(8) for c in log.sent.values()) / dur / bitrate
    delay = tx_delay(bitrate)
    return {
        "bus": {"interface": iface, "channel": chan, "bitrate": bitrate},
        "frames_sent": {_frame_name(k): v for k, v in sorted(log.sent.items())},
        "frames_total": log.total,
        "bus_load_scheduled": load,
        "bus_load_measured": measured,
        "tx_delay_s": delay,
        "e2e_ecu": en.outcomes,
        "e2e_plant": pn.outcomes,
        "wall_s": wall,
        "timing": "lock-step (simulated time)",
        "periods": n,
        "interrupted": interrupted,
        "faults": [{"kind": f.kind, "frames": list(f.frames), "t_from": f.t_from, "t_to": f.t_to, "p": f.p,
                    "injected": f.injected} for f in (faults or [])],
        **saturation(pn, en),
    }
