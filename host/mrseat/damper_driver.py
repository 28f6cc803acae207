"""The damper's current driver as a CAN receiver of CURRENT: the frame's form, E2E, its own safe current.

What the driver does with the frames it hears in one control period (:meth:`DamperDriver.take` for each,
then :meth:`DamperDriver.period`): a frame on CURRENT's identifier of the wrong form (remote, extended
identifier, a length other than 8) is refused and counted, never decoded; one of the right form goes
through the C E2E Profile 1 receiver and state machine (:class:`mrseat.firmware.E2EReceiver`, the
image's defaults); the last usable one of the period sets the current (its ``Mode`` 0: 0 A). With no
usable command for more than ``timeout_periods`` periods the driver applies its own ``safe_current``.

Both the HIL's plant node (:mod:`mrseat.hil.nodes`) and the offline frames path
(:meth:`mrseat.controllers.firmware.FirmwareController.step_frames`) use it, which keeps the two equal
bit for bit.
"""
from __future__ import annotations

from . import e2e, frames
from .coefdesign import E2E_DEFAULTS
from .firmware import E2EReceiver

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
        self._got = False
        self._usable = None

    def _count(self, st) -> None:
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
