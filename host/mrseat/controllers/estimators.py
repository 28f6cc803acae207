"""Estimates of what a real seat does not measure (DOMAIN.md section 4).

A seat measures the suspension deflection x_rel (linkage potentiometer), its
derivative v_rel, and the seat acceleration a_seat (accelerometer under the
cushion). Absolute seat velocity and displacement -- needed by skyhook and by
the paper's ADRC with y = zs -- are estimated here by band-limited integration
of a_seat; the Bouc-Wen hysteresis state by running the hysteresis equation
on the measured deflection (it does not depend on the current).

``sensing="ideal"`` uses the simulation's true absolute motion instead (what
the paper's Simulink model feeds its controllers); it exists for comparison
and is never available on a real seat.
"""
from __future__ import annotations

import math

from ..bouc_wen import BoucWenParams, hysteresis_step

SENSING_MODES = ("measured", "ideal")


class AbsoluteMotion:
    """Absolute seat velocity and displacement from the seat accelerometer.

    Two cascaded leaky integrators, each 1/(s + wb) with wb = 2 pi f_corner,
    discretised exactly for a sample-held input::

        vs_hat' = a_seat - wb vs_hat,  zs_hat' = vs_hat - wb zs_hat

    Below ``f_corner`` [Hz] the estimate is high-passed away: this keeps the
    sub-1 Hz road (which the seat must follow) out of the controlled variable.
    At the 1.9 Hz seat mode and f_corner = 0.2 Hz the phase error is 6 degrees.

    Parameters
    ----------
    f_corner : float  corner frequency [Hz]
    sensing : {"measured", "ideal"}
    """

    def __init__(self, f_corner: float = 0.2, sensing: str = "measured"):
        if sensing not in SENSING_MODES:
            raise ValueError(f"sensing must be one of {SENSING_MODES}, got {sensing!r}")
        if not f_corner > 0:
            raise ValueError("f_corner must be positive")
        self.f_corner = f_corner
        self.sensing = sensing
        self.vs = 0.0
        self.zs = 0.0

    def reset(self, dt: float):
        wb = 2 * math.pi * self.f_corner
        self._e = math.exp(-wb * dt)
        self._g = (1.0 - self._e) / wb
        self.vs = 0.0
        self.zs = 0.0

    def update(self, s) -> tuple[float, float]:
        """Returns (zs_hat [m], vs_hat [m/s]) after the sample ``s``."""
        if self.sensing == "ideal":
            self.zs, self.vs = s.zs, s.vs
            return self.zs, self.vs
        self.zs = self._e * self.zs + self._g * self.vs
        self.vs = self._e * self.vs + self._g * s.a_seat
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
        self.z = 0.0
        self._x = None

    def update(self, x_rel_m: float) -> float:
        x_mm = 1000.0 * x_rel_m
        if self._x is not None:
            self.z = hysteresis_step(self.p, self.z, x_mm - self._x)
        self._x = x_mm
        return self.z
