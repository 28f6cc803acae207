"""Inverse models: desired damper force -> coil current (paper Sect. 3, Fig. 11).

An inverse is pluggable: ``command(f_desired, sensors, z_hat) -> Command``.

- :class:`AnalyticInverse` solves the Bouc-Wen force for the current (a
  quadratic in I, :func:`~mrseat.plant.current_for_force`) with the
  hysteresis state from the observer; what a controller without ANFIS can do.
- :class:`PerfectInverse` makes the damper produce exactly the (already
  clipped) desired force; the loop applies it as a force. It bounds what any
  inverse can achieve.
"""
from __future__ import annotations

from ..bouc_wen import BoucWenParams
from ..plant import current_for_force
from .base import Command


class AnalyticInverse:
    name = "analytic"

    def __init__(self, damper: BoucWenParams):
        self.p = damper

    def command(self, f_desired: float, s, z_hat: float) -> Command:
        i = current_for_force(self.p, f_desired, 1000.0 * s.x_rel, 1000.0 * s.v_rel, z_hat)
        return Command(i)


class PerfectInverse:
    name = "perfect"

    def __init__(self, damper: BoucWenParams):
        self.p = damper

    def command(self, f_desired: float, s, z_hat: float) -> Command:
        # the current the damper would need, from the true state (an oracle)
        i = current_for_force(self.p, f_desired, 1000.0 * s.x_rel, 1000.0 * s.v_rel, s.hyst_z)
        return Command(i, force=f_desired)


INVERSES = {"analytic": AnalyticInverse, "perfect": PerfectInverse}
