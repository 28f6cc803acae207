"""The two HIL nodes: the plant (the seat and damper, talking like the real damper driver) and the ECU.

Both talk only through CAN frames (:mod:`mrseat.can.frames`), E2E-protected (:mod:`mrseat.can.e2e`):

- :class:`PlantNode` sends SENSOR each period, receives CURRENT as the damper
  driver does (:class:`mrseat.actuator.driver.DamperDriver`: the frame's form, the
  C E2E receiver and state machine, its own safe current), applies it after the
  frame transmission time (:class:`mrseat.actuator.delay.ActuationDelay`, the one the
  offline loop uses), and applies its own safe current when commands are
  invalid or missing for more than ``timeout_periods``; after the command,
  every ``monitor_every`` periods (100 Hz by default), it sends FORCE with that
  period's plausibility-only readings;
- :class:`EcuNode` puts the frames it hears, as they are (form included), into
  the C ECU (:class:`mrseat.fw.binding.Ecu`: ``mrs_ecu_rx``, ``mrs_ecu_period``,
  ``mrs_ecu_status``) and sends what it answers: CURRENT each period, STATUS at
  a lower rate. The offline frames path (``mrseat.controllers.c_chain``)
  drives the same ECU with the same frames.

Timing is the caller's: the lock-step runner (:mod:`.runner`) calls the nodes
in turn with simulated time; a node on its own blocks on the bus.
"""
from __future__ import annotations

import copy
import time

import can
from mrseat.actuator.delay import ActuationDelay
from mrseat.actuator.driver import SAFE_CURRENT, DamperDriver
from mrseat.can import e2e, frames
from mrseat.can.frames import frame_values
from mrseat.controllers import Command
from mrseat.controllers.c_chain import FirmwareController
from mrseat.metrics import RANGE_FAULTS
from mrseat.models.sensors import CLIP_BITS
from mrseat.simulate import Scenario


class FrameLog:
    """Counts every frame sent on the bus and writes it with python-can writers (any :class:`can.Logger`).

    In one process (lock-step) the frames carry simulated time (0 at the run's start) and the logs get ``t0``
    [s since the epoch, the run's wall-clock start] added, so a log's header and its absolute time stamps say
    when the run was. With ``wall`` (a node on its own, beside another process) a frame sent is stamped with the
    wall-clock time it was sent and a frame received keeps the bus's receive stamp, itself wall-clock: both
    processes' logs then share one time base. Each frame is marked Tx or Rx (``is_rx``) and carries the bus's
    ``channel`` name (what candump and ASC logs print)."""

    def __init__(self, writer=None, t0: float | None = None, wall: bool = False, channel: str | None = None):
        self.writers = [] if writer is None else (list(writer) if isinstance(writer, (list, tuple)) else [writer])
        self.sent: dict[int, int] = {}
        self.received = 0
        self.t0 = time.time() if t0 is None else float(t0)
        self.wall = bool(wall)
        self.channel = channel

    def __call__(self, msg: can.Message, rx: bool = False):
        if rx:
            self.received += 1
        else:
            self.sent[msg.arbitration_id] = self.sent.get(msg.arbitration_id, 0) + 1
        if self.writers:
            m = copy.copy(msg)
            if self.wall:
                m.timestamp = msg.timestamp if rx else time.time()
            else:
                m.timestamp = msg.timestamp + self.t0
            m.is_rx = rx
            if self.channel is not None:
                m.channel = self.channel
            for w in self.writers:
                w.on_message_received(m)

    @property
    def total(self) -> int:
        return sum(self.sent.values())


def send_logged(bus, m: can.Message, log) -> None:
    """Put ``m`` on ``bus`` and log what went on it: a :class:`mrseat.hil.faults.FaultyBus` logs the frames its
    faults made of it (its ``log``), any other bus ``m`` itself."""
    if getattr(bus, "logs_what_it_sends", False):
        bus.send(m)
    else:
        bus.send(m)
        log(m)


class _Frame(can.Message):
    """A frame a node sends: a :class:`can.Message` whose deep copy is a copy of its fields. python-can's virtual
    bus deep-copies every frame for every receiver, and ``Message.__deepcopy__`` walks the payload and the
    channel with :mod:`copy` (about 20 us a frame here, the largest single cost of a real-time period); the
    payload is copied here as a new ``bytearray`` and the channel, immutable, shared."""

    __slots__ = ()

    def __deepcopy__(self, memo):
        if not isinstance(self.channel, (str, int, type(None))):
            return super().__deepcopy__(memo)
        return can.Message(timestamp=self.timestamp, arbitration_id=self.arbitration_id,
                           is_extended_id=self.is_extended_id, is_remote_frame=self.is_remote_frame,
                           is_error_frame=self.is_error_frame, channel=self.channel, dlc=self.dlc,
                           data=bytearray(self.data), is_fd=self.is_fd, is_rx=self.is_rx,
                           bitrate_switch=self.bitrate_switch, error_state_indicator=self.error_state_indicator)


def _msg(name: str, data: bytes, t: float) -> can.Message:
    return _Frame(arbitration_id=frames.message(name).frame_id, data=data, is_extended_id=False, timestamp=t, dlc=8)


class PlantNode:
    """The plant behind the damper driver.

    Parameters
    ----------
    bus : can.BusABC
    plant : mrseat.models.plant.Plant
    sc : Scenario  (control rate, delay)
    tx_delay : float  frame transmission time the command waits [s]
    log : FrameLog
    sensors : mrseat.models.sensors.SensorChain or None  what the frames carry of the plant's state
        (None: the plant's exact values); the same chain, seed and order as the offline loop's
    """

    def __init__(self, bus, plant, sc: Scenario, tx_delay: float, log: FrameLog,
                 safe_current: float = SAFE_CURRENT, timeout_periods: int = 2, log_received: bool = False,
                 monitor_every: int | None = None, sensors=None):
        self.bus, self.plant, self.log = bus, plant, log
        self.read = sensors.read if sensors is not None and not sensors.ideal else (lambda out: out)
        self.log_received = log_received  # a node on its own logs what it hears too
        self.dt = 1.0 / sc.fs
        self.delay = ActuationDelay.of(tx_delay, sc.fs)
        self.driver = DamperDriver(safe_current, timeout_periods)
        self.ctr = {"SENSOR": 0, "FORCE": 0}
        self.s = plant.state_output()
        self.m = self.read(self.s)  # the sensors' readings of self.s, what the frames carry
        self.monitor_every = frames.monitor_every(sc.fs) if monitor_every is None else max(1, int(monitor_every))
        self.k = 0
        self.heard = 0
        self.commanded = False
        #: the seat's weight adjustment, set for the operator [kg] (the FORCE frame's W_setting)
        self.weight = round(sc.seat_params().person_mass)
        #: signals the frames clipped ("FRAME.Signal": count) and readings the sensors clipped (signal: count)
        self.clipped: dict[str, int] = {}
        self.sensor_clipped: dict[str, int] = {}
        #: (faults, state) of the ECU as its last STATUS frame said (10 Hz): what a plant on its own knows of it
        self.ecu_status = (0, 0)
        self._status_id = frames.message("STATUS").frame_id

    @property
    def outcomes(self) -> dict:
        return self.driver.outcomes

    @property
    def missing(self) -> int:
        return self.driver.missing

    @property
    def applied_safe(self) -> bool:
        return self.driver.applied_safe

    def _send(self, name: str):
        data, self.ctr[name] = frames.encode(name, frame_values(self.m, self.weight), self.ctr[name], self.clipped)
        m = _msg(name, data, self.plant.t)
        send_logged(self.bus, m, self.log)

    def send(self):
        """This period's SENSOR frame."""
        self._send("SENSOR")

    def receive(self, timeout: float) -> float:
        """The current to apply from this period's CURRENT frames (or the fall-back): every frame heard
        goes to the driver (:class:`mrseat.actuator.driver.DamperDriver`); a well-formed CURRENT ends the
        wait, after it only what is already queued is taken."""
        wait = timeout
        self.heard = 0  # frames heard this period (a plant on its own notices a silent bus)
        self.commanded = False  # a well-formed CURRENT came within the wait (the real-time loop's deadline)
        while True:
            m = self.bus.recv(wait)
            if m is None:
                break
            self.heard += 1
            if self.log_received:
                self.log(m, rx=True)
            if m.is_error_frame:
                continue
            if m.arbitration_id == self._status_id and not m.is_extended_id and len(m.data) == 8:
                st = frames.decode("STATUS", bytes(m.data))
                self.ecu_status = (int(st["Faults"]), int(st["State"]))
            if self.driver.take(m.arbitration_id, bytes(m.data), m.is_extended_id, m.is_remote_frame):
                wait = 0.0
                self.commanded = True
        return self.driver.period()

    def step(self, current: float):
        """The period's FORCE frame when due (after the command: it never delays it), then advance one
        period, the command acting after the transmission delay."""
        if self.k % self.monitor_every == 0:
            self._send("FORCE")
        self.k += 1
        self.s, _ = self.delay.advance(Command(current), self.plant.step, self.dt)
        self.m = self.read(self.s)
        if self.m.clipped:
            for sig, bit in CLIP_BITS.items():
                if self.m.clipped & bit:
                    self.sensor_clipped[sig] = self.sensor_clipped.get(sig, 0) + 1
        return self.s


class EcuNode:
    """The ECU on the bus: each frame heard goes to the C ECU as it is, its answers go out."""

    def __init__(self, bus, controller: FirmwareController, sc: Scenario, log: FrameLog, status_every: int = 200,
                 reply_delay: float = 0.0, ecu=None):
        self.bus, self.ctrl, self.log = bus, controller, log
        #: added to the time stamp of the frames the ECU answers with [s]: in lock-step the transmission time of
        #: SENSOR and CURRENT, so a log shows the command arrive when the plant applies it
        self.reply_delay = float(reply_delay)
        #: the C ECU through cffi, or ``ecu`` given: another with its interface (the emulated STM32G474 image,
        #: :class:`mrseat.fw.pil.EmulatedEcu`, whose receive outcomes are its own: reported in STATUS, not here)
        self.ecu = ecu if ecu is not None else controller.ecu(status_every=status_every)
        self.k = 0
        self.outcomes: dict[str, dict[str, int]] = {"SENSOR": {}, "FORCE": {}, "other": {}}
        self.ids = {frames.message(n).frame_id: n for n in ("SENSOR", "FORCE")}
        self.last_t = 0.0
        #: (faults, state) of the ECU's last period (mrs_output_t): what the runner records per period
        self.status = (0, 0)
        #: periods whose sample raised an input range fault (MRS_FAULT_X/V/A_RANGE: a reading at its end of scale)
        self.range_fault_periods = 0
        #: CLOCK_MONOTONIC [ns] when the last SENSOR frame was taken off the bus, and when its CURRENT went out
        #: (the real-time loop's stage timing: mrseat.hil.realtime)
        self.heard_ns = 0
        self.replied_ns = 0
        #: the current the last CURRENT frame sent commands [A] (its field, as the driver decodes it)
        self.i_cmd = 0.0
        #: keep the last SENSOR frame's values (``last_sensor``, physical units) for a live view of the ECU alone
        self.keep_sensor = False
        self.last_sensor: dict = {}

    def _count(self, name, st):
        key = e2e.E2EStatus(int(st)).name
        self.outcomes[name][key] = self.outcomes[name].get(key, 0) + 1

    def poll(self, timeout: float, t: float | None = None, respond_if_silent: bool = True):
        """Take this period's SENSOR frame (or time out), and any frame before it, run the ECU's period,
        send CURRENT (and STATUS when due).

        ``t`` is the simulated time stamped on the frames sent (None: the SENSOR frame's own timestamp).
        With ``respond_if_silent=False`` nothing more is done and None returned when no SENSOR frame
        arrived (an ECU process waiting for a plant)."""
        got_sensor = False
        wait = timeout
        while True:
            m = self.bus.recv(wait)
            if m is None:
                break
            if m.is_error_frame:
                continue
            st = self.ecu.rx(m.arbitration_id, bytes(m.data), m.is_extended_id, m.is_remote_frame)
            name = self.ids.get(m.arbitration_id) if not m.is_extended_id else None
            if st is not None:
                self._count(name or "other", st)
            if name == "SENSOR":
                if self.keep_sensor and len(m.data) == 8:
                    self.last_sensor = frames.decode("SENSOR", bytes(m.data))
                self.heard_ns = time.perf_counter_ns()
                self.last_t = m.timestamp
                got_sensor = True
                wait = 0.0  # once this period's SENSOR is in, take only what is already queued
        if not respond_if_silent and not got_sensor:
            return None
        if t is None:
            t = self.last_t
        if not got_sensor:
            self._count("SENSOR", e2e.E2EStatus.NO_NEW_DATA)
        data, status_due = self.ecu.period()
        o = self.ecu.out
        self.status = (o.faults, o.state)
        if o.faults & RANGE_FAULTS:
            self.range_fault_periods += 1
        if data is None:  # the emulated image sent no CURRENT (a reset, a hang): the driver keeps its last
            self.k += 1
            return Command(self.i_cmd, demand=o.f_demand / 2.0**16, desired=o.f_desired / 2.0**16, faults=o.faults)
        m = _msg("CURRENT", data, t + self.reply_delay)
        send_logged(self.bus, m, self.log)
        self.replied_ns = time.perf_counter_ns()
        if status_due:
            ms = _msg("STATUS", self.ecu.status(), t + self.reply_delay)
            send_logged(self.bus, ms, self.log)
        self.k += 1
        self.i_cmd = frames.decode("CURRENT", data)["I_cmd"]
        return Command(self.i_cmd, demand=o.f_demand / 2.0**16, desired=o.f_desired / 2.0**16, faults=o.faults)
