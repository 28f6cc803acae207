"""The two HIL nodes: the plant (the seat and damper, talking like the real damper driver) and the ECU.

Both talk only through CAN frames (:mod:`.frames`), E2E-protected (:mod:`.e2e`):

- :class:`PlantNode` sends SENSOR and FORCE each period, receives CURRENT,
  applies it after the frame transmission time, and applies its own safe
  current when commands are invalid or missing for more than
  ``timeout_periods``;
- :class:`EcuNode` receives SENSOR and FORCE, runs the C firmware controller
  (through cffi) on what it decoded -- an invalid or missing frame makes the
  sample stale, so the firmware's supervisor takes it to fail-safe -- and
  sends CURRENT each period and STATUS at a lower rate.

Timing is the caller's: the lock-step runner (:mod:`.runner`) calls the nodes
in turn with simulated time; a node on its own blocks on the bus.
"""
from __future__ import annotations

import math
from collections import deque

import can

from ..controllers.firmware import FirmwareController, frame_values
from ..simulate import Scenario
from . import e2e, frames

SAFE_CURRENT = 0.3  # A: what the damper driver applies without a valid command


class FrameLog:
    """Counts every frame sent on the bus and writes it with a python-can writer (BLF, ASC, candump log)."""

    def __init__(self, writer=None):
        self.writer = writer
        self.sent: dict[int, int] = {}

    def __call__(self, msg: can.Message):
        self.sent[msg.arbitration_id] = self.sent.get(msg.arbitration_id, 0) + 1
        if self.writer is not None:
            self.writer.on_message_received(msg)

    @property
    def total(self) -> int:
        return sum(self.sent.values())


def _msg(name: str, data: bytes, t: float) -> can.Message:
    return can.Message(arbitration_id=frames.message(name).frame_id, data=data, is_extended_id=False,
                       timestamp=t, dlc=8)


class PlantNode:
    """The plant behind the damper driver.

    Parameters
    ----------
    bus : can.BusABC
    plant : mrseat.plant.Plant
    sc : Scenario  (control rate, delay)
    tx_delay : float  frame transmission time the command waits [s]
    log : FrameLog
    """

    def __init__(self, bus, plant, sc: Scenario, tx_delay: float, log: FrameLog,
                 safe_current: float = SAFE_CURRENT, timeout_periods: int = 2):
        self.bus, self.plant, self.log = bus, plant, log
        self.dt = 1.0 / sc.fs
        self.nd = int(math.floor(tx_delay * sc.fs + 1e-9))
        self.frac = tx_delay - self.nd / sc.fs
        if self.frac < 1e-12:
            self.frac = 0.0
        self.pending = deque([0.0] * self.nd)
        self.prev = 0.0
        self.rx = e2e.Receiver(frames.message("CURRENT").frame_id)
        self.ctr = {"SENSOR": 0, "FORCE": 0}
        self.safe_current = safe_current
        self.timeout = timeout_periods
        self.last_valid = 0.0
        self.missing = 0
        self.outcomes: dict[str, int] = {}
        self.applied_safe = False
        self.s = plant.state_output()

    def send(self):
        vals = frame_values(self.s)
        t = self.plant.t
        for name in ("SENSOR", "FORCE"):
            data, self.ctr[name] = frames.encode(name, vals, self.ctr[name])
            m = _msg(name, data, t)
            self.bus.send(m)
            self.log(m)

    def receive(self, timeout: float) -> float:
        """The current to apply from this period's CURRENT frames (or the fall-back).

        Every CURRENT frame received is E2E-checked; the last usable one counts.
        """
        cid = frames.message("CURRENT").frame_id
        got_any = False
        usable = None
        wait = timeout
        while True:
            m = self.bus.recv(wait)
            if m is None:
                break
            if m.arbitration_id != cid:
                continue  # a STATUS frame: keep waiting for this period's command
            wait = 0.0  # after the command, take only what is already queued
            got_any = True
            st = self.rx.check(bytes(m.data))
            self.outcomes[st.name] = self.outcomes.get(st.name, 0) + 1
            if st.usable:
                usable = bytes(m.data)
        if not got_any:
            st = self.rx.check(None)
            self.outcomes[st.name] = self.outcomes.get(st.name, 0) + 1
        if usable is not None:
            raw = frames.unpack("CURRENT", usable)
            self.last_valid = frames.to_phys("CURRENT", raw)["I_cmd"] if raw["Mode"] != 0 else 0.0
            self.missing = 0
        else:
            self.missing += 1
        self.applied_safe = self.missing > self.timeout
        return self.safe_current if self.applied_safe else self.last_valid

    def step(self, current: float):
        """Advance one period, the command acting after the transmission delay."""
        self.pending.append(current)
        cmd = self.pending.popleft()
        if self.frac > 0.0:
            self.plant.step(self.prev, self.frac, sample=False)
            self.s = self.plant.step(cmd, self.dt - self.frac)
        else:
            self.s = self.plant.step(cmd, self.dt)
        self.prev = cmd
        return self.s


class EcuNode:
    """The ECU: the C firmware controller behind the CAN frames."""

    def __init__(self, bus, controller: FirmwareController, sc: Scenario, log: FrameLog, status_every: int = 200):
        self.bus, self.ctrl, self.log = bus, controller, log
        self.status_every = max(1, int(status_every))
        self.rx = {n: e2e.Receiver(frames.message(n).frame_id) for n in ("SENSOR", "FORCE")}
        self.last = {"SENSOR": None, "FORCE": None}
        self.age = 0
        self.k = 0
        self.ctr = {"CURRENT": 0, "STATUS": 0}
        self.outcomes: dict[str, dict[str, int]] = {"SENSOR": {}, "FORCE": {}}
        self.last_status = {"SENSOR": e2e.E2EStatus.NO_NEW_DATA, "FORCE": e2e.E2EStatus.NO_NEW_DATA}
        self.ids = {frames.message(n).frame_id: n for n in ("SENSOR", "FORCE")}
        self.last_t = 0.0

    def poll(self, timeout: float, t: float | None = None, respond_if_silent: bool = True):
        """Take this period's SENSOR and FORCE frames (or time out), run the controller, send CURRENT.

        ``t`` is the simulated time stamped on the frames sent (None: the SENSOR frame's own
        timestamp). With ``respond_if_silent=False`` nothing is done and None returned when no frame
        arrived at all (an ECU process waiting for a plant)."""
        seen = {"SENSOR": False, "FORCE": False}
        usable = {"SENSOR": False, "FORCE": False}
        wait = timeout
        while True:
            m = self.bus.recv(wait)
            if m is None:
                break
            name = self.ids.get(m.arbitration_id)
            if name is None:
                continue
            seen[name] = True
            self.last_t = m.timestamp
            st = self.rx[name].check(bytes(m.data))
            self.last_status[name] = st
            self.outcomes[name][st.name] = self.outcomes[name].get(st.name, 0) + 1
            if st.usable:
                self.last[name] = frames.decode(name, bytes(m.data))
                usable[name] = True
            # once both frames of this period are in, take only what is already queued
            wait = 0.0 if (seen["SENSOR"] and seen["FORCE"]) else timeout
        if not respond_if_silent and not (seen["SENSOR"] or seen["FORCE"]):
            return None
        if t is None:
            t = self.last_t
        for name in ("SENSOR", "FORCE"):
            if not seen[name]:
                st = self.rx[name].check(None)
                self.last_status[name] = st
                self.outcomes[name][st.name] = self.outcomes[name].get(st.name, 0) + 1
        fresh = usable["SENSOR"] and usable["FORCE"]
        self.age = 0 if fresh else min(self.age + 1, 0xFFFF)
        if self.last["SENSOR"] is None or self.last["FORCE"] is None:
            sensor = {"X_rel": 0.0, "V_rel": 0.0, "A_seat": 0.0}
            force = {"Force": 0.0, "A_floor": 0.0}
            age = 0xFFFF
        else:
            sensor, force, age = self.last["SENSOR"], self.last["FORCE"], self.age
        cmd = self.ctrl.step_frames(sensor, force, sample_age=age)
        faults, state = self.ctrl.last_status
        mode = 1 if state == 1 else 2
        data, self.ctr["CURRENT"] = frames.encode("CURRENT", {"I_cmd": cmd.current, "Mode": mode},
                                                  self.ctr["CURRENT"])
        m = _msg("CURRENT", data, t)
        self.bus.send(m)
        self.log(m)
        if self.k % self.status_every == 0:
            lost = self.rx["SENSOR"].lost + self.rx["FORCE"].lost
            data, self.ctr["STATUS"] = frames.encode("STATUS", {
                "State": state, "Faults": faults, "E2E_Sensor": int(self.last_status["SENSOR"]),
                "E2E_Force": int(self.last_status["FORCE"]), "Lost_frames": min(lost, 0xFFFF)}, self.ctr["STATUS"])
            ms = _msg("STATUS", data, t)
            self.bus.send(ms)
            self.log(ms)
        self.k += 1
        return cmd
