"""Estimates of what a real seat does not measure (DOMAIN.md section 4).

A seat measures the suspension deflection x_rel (linkage potentiometer), its
derivative v_rel, the seat acceleration a_seat (accelerometer under the
cushion) and the cab-floor acceleration a_floor. Absolute seat velocity and
displacement -- needed by skyhook and by the paper's ADRC with y = zs -- are
estimated here from a_floor and v_rel by band-limited integration; the
Bouc-Wen hysteresis state by running the hysteresis equation on the measured
deflection (it does not depend on the current).

``sensing="ideal"`` uses the simulation's true absolute motion instead (what
the paper's Simulink model feeds its controllers); it exists for comparison
and is never available on a real seat.
"""
from __future__ import annotations

import math

from ..errors import InputError
from ..models.bouc_wen import BoucWenParams, hysteresis_n1, hysteresis_step

SENSING_MODES = ("measured", "ideal")


class AbsoluteMotion:
    """Absolute seat velocity and displacement from the floor accelerometer.

    vs = v_rel + v0: the base velocity v0 comes from a leaky integration of
    the cab-floor accelerometer, 1/(s + wb), and the measured relative velocity
    is added; zs is a second leaky integration of that velocity::

        v0_hat' = a_floor - wb v0_hat,  vs_hat = v_rel + v0_hat,
        zs_hat' = vs_hat - wb zs_hat

    (wb = 2 pi f_corner, exact discretisation for a held input). The floor
    accelerometer does not see the damper's own force, so the estimate cannot
    feed the damper's force back into itself; integrating the seat
    accelerometer instead does exactly that and, with this friction-like
    damper, locks the loop into chatter (measured: operator a rms 2.28 instead
    of 1.28 m/s^2 for clipped skyhook on the paper's road).

    Below ``f_corner`` [Hz] the estimate is high-passed away: this keeps the
    sub-1 Hz road (which the seat must follow) out of the controlled variable.
    At the 1.8 Hz seat mode and f_corner = 0.2 Hz the phase error is 6 degrees.

    Parameters
    ----------
    f_corner : float
        corner frequency [Hz]
    sensing : {"measured", "ideal"}
    """

    def __init__(self, f_corner: float = 0.2, sensing: str = "measured"):
        if sensing not in SENSING_MODES:
            raise InputError(f"sensing must be one of {SENSING_MODES}, got {sensing!r}")
        if not f_corner > 0:
            raise InputError("f_corner must be positive")
        self.f_corner = f_corner
        self.sensing = sensing
        self.vs = 0.0
        self.zs = 0.0
        self.v0 = 0.0

    def reset(self, dt: float):
        """Clear the estimates for a run with period ``dt`` [s]."""
        wb = 2 * math.pi * self.f_corner
        self._e = math.exp(-wb * dt)
        self._g = (1.0 - self._e) / wb
        self.vs = 0.0
        self.zs = 0.0
        self.v0 = 0.0

    def update(self, s) -> tuple[float, float]:
        """Returns (zs_hat [m], vs_hat [m/s]) after the sample ``s``."""
        if self.sensing == "ideal":
            self.zs, self.vs = s.zs, s.vs
            return self.zs, self.vs
        self.v0 = self._e * self.v0 + self._g * s.a_floor
        self.zs = self._e * self.zs + self._g * self.vs
        self.vs = s.v_rel + self.v0
        return self.zs, self.vs


class HysteresisObserver:
    """Bouc-Wen hysteresis state z [mm] from the measured deflection.

    z depends on the path of x only (Eq. 1 with A xdot), so running the
    hysteresis equation on the measured x_rel tracks the damper's own z
    exactly up to sensor error and the assumption that x is monotonic between
    samples.
    """

    def __init__(self, damper: BoucWenParams):
        self.p = damper
        self.z = 0.0
        self._x = None

    def reset(self):
        """z to 0; the next sample only sets the previous deflection."""
        self.z = 0.0
        self._x = None

    def update(self, x_rel_m: float) -> float:
        """Advance over the change of the deflection to ``x_rel_m`` [m]; returns z [mm]."""
        x_mm = 1000.0 * x_rel_m
        if self._x is not None:
            p = self.p
            if p.n == 1.0:
                self.z = hysteresis_n1(p.A, p.beta, p.gamma, self.z, x_mm - self._x)
            else:
                self.z = hysteresis_step(p, self.z, x_mm - self._x)
        self._x = x_mm
        return self.z
