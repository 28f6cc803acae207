"""The actuation delay between a command and the plant: whole control periods, then a part of one.

A command issued at t_k acts from t_k + delay. With delay = n/fs + r (0 <= r < 1/fs) the plant holds
the command issued n periods earlier; when r > 0 the command before that still acts over the first r
seconds of the period, without a sensor sample at the switch. Both loops use this one class: the
offline loop (:mod:`mrseat.simulate`, the scenario's ``delay``: the HIL's frame transmission time) and
the HIL's plant node (:mod:`mrseat.hil.nodes`), which is what keeps them equal bit for bit.
"""
from __future__ import annotations

import math
from collections import deque

from ..errors import InputError
from .command import Command


class ActuationDelay:
    """Commands in flight. ``advance(cmd, pstep, dt)`` issues ``cmd`` and steps the plant one period
    (``pstep(current, dt, force, sample, direct)``, :meth:`mrseat.models.plant.Plant.step`) with what acts;
    returns the plant's output and the command that acted at the end of the period."""

    def __init__(self, periods: int = 0, fraction: float = 0.0, idle: Command | None = None):
        if periods < 0 or not 0.0 <= fraction:
            raise InputError(f"an actuation delay needs periods >= 0 and a fraction >= 0, got {periods}, {fraction}")
        idle = Command(0.0) if idle is None else idle
        self.periods, self.fraction = int(periods), float(fraction)
        self.pending = deque(idle for _ in range(self.periods))
        self.prev = idle

    @classmethod
    def of(cls, delay: float, fs: float) -> "ActuationDelay":
        """The delay of ``delay`` seconds at the control rate ``fs`` [Hz]."""
        n = int(math.floor(delay * fs + 1e-9))
        r = delay - n / fs
        return cls(n, 0.0 if r < 1e-12 else r)

    @property
    def none(self) -> bool:
        """No delay at all: the command acts over its own period."""
        return self.periods == 0 and self.fraction == 0.0

    def advance(self, cmd: Command, pstep, dt: float):
        """Step the plant over one period of ``dt`` [s] with ``cmd`` delayed: the previous command over the delay's
        fraction of a period, then this one (``pstep`` is the plant's step); returns (the plant's sample, the
        command that acted).
        """
        if self.periods:
            self.pending.append(cmd)
            cmd = self.pending.popleft()
        if self.fraction > 0.0:
            prev = self.prev
            pstep(prev.current, self.fraction, prev.force, False, prev.direct)
            s = pstep(cmd.current, dt - self.fraction, cmd.force, True, cmd.direct)
        else:
            s = pstep(cmd.current, dt, cmd.force, True, cmd.direct)
        self.prev = cmd
        return s, cmd
