"""The damper's current driver as a CAN receiver of CURRENT: the frame's form, E2E, its own safe current.

What the driver does with the frames it hears in one control period (:meth:`DamperDriver.take` for each,
then :meth:`DamperDriver.period`): a frame on CURRENT's identifier of the wrong form (remote, extended
identifier, a length other than 8) is refused and counted, never decoded; one of the right form goes
through the C E2E Profile 1 receiver and state machine (:class:`mrseat.fw.binding.E2EReceiver`, the
image's defaults); the last usable one of the period sets the current (its ``Mode`` 0: 0 A). With no
usable command for more than ``timeout_periods`` periods the driver applies its own ``safe_current``.

Both the HIL's plant node (:mod:`mrseat.hil.nodes`) and the offline frames path
(:meth:`mrseat.controllers.c_chain.FirmwareController.step_frames`) use it, which keeps the two equal
bit for bit. :class:`FramesTwin` is that frames path in one C call a period (``firmware/port/host/twin.c``),
for the compiled closed loop: it drives this driver's own C receiver and the ECU it is given, so both are
left as a reference run leaves them (the outcome counts, kept in C there, are :attr:`FramesTwin.outcomes`).
"""
from __future__ import annotations

import numpy as np

from ..can import e2e, frames
from ..fw.binding import E2EReceiver, Ecu, ffi, lib
from ..fw.coefficients import E2E_DEFAULTS

SAFE_CURRENT = 0.3  # A: what the damper driver applies without a valid command


class DamperDriver:
    """The driver's reception of CURRENT (module docstring); ``outcomes`` counts each outcome by name."""

    def __init__(self, safe_current: float = SAFE_CURRENT, timeout_periods: int = 2, e2e_cfg: dict | None = None):
        self.cid = frames.message("CURRENT").frame_id
        self.rx = E2EReceiver(self.cid, e2e_cfg or E2E_DEFAULTS)
        self.safe_current = float(safe_current)
        self.timeout = int(timeout_periods)
        self.last_valid = 0.0
        self.missing = 0
        self.applied_safe = False
        self.outcomes: dict[str, int] = {}
        #: the last outcome counted (mrseat.can.e2e.E2EStatus; what the HIL's live view shows)
        self.last_status = int(e2e.E2EStatus.NO_NEW_DATA)
        self._got = False
        self._usable = None

    def _count(self, st) -> None:
        self.last_status = int(st)
        name = e2e.E2EStatus(int(st)).name
        self.outcomes[name] = self.outcomes.get(name, 0) + 1

    def take(self, frame_id: int, data: bytes, extended: bool = False, remote: bool = False) -> bool:
        """One frame heard; returns whether it was a well-formed frame on CURRENT's identifier (a command
        that ends the driver's wait for this period)."""
        if remote:
            bad = e2e.E2EStatus.REMOTE
        elif extended:
            bad = e2e.E2EStatus.EXTENDED
        elif frame_id != self.cid:
            return False  # another frame on the bus (the ECU's STATUS): not for the driver
        elif len(data) != 8:
            bad = e2e.E2EStatus.WRONG_DLC
        else:
            bad = None
        if bad is not None:
            self._count(bad)
            if (frame_id & 0x7FF) == self.cid:
                self.rx.check(None, form_error=True)
            return False
        self._got = True
        st, ok = self.rx.check(bytes(data))
        self._count(st)
        if ok:
            self._usable = bytes(data)
        return True

    def period(self) -> float:
        """The current to apply this period [A]: the last usable command, or after the timeout the safe one."""
        if not self._got:
            st, _ = self.rx.check(None)
            self._count(st)
        if self._usable is not None:
            raw = frames.unpack("CURRENT", self._usable)
            self.last_valid = frames.to_phys("CURRENT", raw)["I_cmd"] if raw["Mode"] != 0 else 0.0
            self.missing = 0
        else:
            self.missing += 1
        self._got, self._usable = False, None
        self.applied_safe = self.missing > self.timeout
        return self.safe_current if self.applied_safe else self.last_valid


class FramesTwin:
    """The offline frames path of :class:`DamperDriver` ``driver`` and the C ECU ``ecu``
    (:class:`mrseat.fw.binding.Ecu`), with a FORCE frame every ``mon_every`` periods carrying the weight
    setting ``weight`` [kg]: ``mrs_twin_t`` (``twin.h``), stepped by the compiled loop through
    ``mrs_twin_step``. The frames' fields are the DBC's (:mod:`mrseat.can.frames`)."""

    _FIELDS = (("SENSOR", "X_rel"), ("SENSOR", "V_rel"), ("SENSOR", "A_seat"), ("SENSOR", "A_floor"),
               ("FORCE", "Force"), ("FORCE", "I_meas"), ("FORCE", "W_setting"), ("CURRENT", "I_cmd"))

    def __init__(self, driver: DamperDriver, ecu: Ecu, mon_every: int, weight: float):
        t = ffi.new("mrs_twin_t *")
        t.ecu = ecu.c_ecu
        t.drv_rx, t.drv_rx_cfg, t.drv_sm, t.drv_sm_cfg = driver.rx.c_parts
        for j, (msg, name) in enumerate(self._FIELDS):
            sig = frames.message(msg).get_signal_by_name(name)
            s = t.sig[j]
            s.offset, s.scale = float(sig.offset), float(sig.scale)
            s.lo, s.hi = frames.raw_range(sig)
        t.safe_current = driver.safe_current
        t.last_valid = driver.last_valid
        t.timeout = driver.timeout
        t.missing = driver.missing
        t.mon_every = max(1, int(mon_every))
        self._t, self._keep = t, (driver, ecu)
        self.weight = float(weight)

    def memory(self):
        """``mrs_twin_t`` as a writable byte array (no copy), valid while this object lives."""
        return np.frombuffer(ffi.buffer(self._t), np.uint8)

    @staticmethod
    def step_address() -> int:
        """The address of ``mrs_twin_step``."""
        return int(ffi.cast("uintptr_t", ffi.addressof(lib, "mrs_twin_step")))

    @property
    def periods(self) -> int:
        """Periods stepped so far."""
        return int(self._t.k)

    def driver_state(self) -> tuple[float, int, bool]:
        """The driver's (last usable command [A], periods since it, whether it applies its safe current)."""
        return float(self._t.last_valid), int(self._t.missing), bool(self._t.applied_safe)

    @property
    def clipped(self) -> dict[str, int]:
        """SENSOR's saturated fields so far, by ``"SENSOR.Signal"`` (as the reference path counts them)."""
        return {f"{m}.{n}": int(self._t.clipped[j]) for j, (m, n) in enumerate(self._FIELDS[:4])
                if self._t.clipped[j]}

    @property
    def outcomes(self) -> dict[str, int]:
        """The driver's E2E outcomes so far, by name (as :attr:`DamperDriver.outcomes`)."""
        return {e2e.E2EStatus(j).name: int(self._t.outcomes[j]) for j in range(8) if self._t.outcomes[j]}
