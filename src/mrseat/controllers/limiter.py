"""Semi-active force limiter (DOMAIN.md section 4, paper Sect. 4.3).

A semi-active damper can only dissipate: its force must oppose the relative
velocity, and it can only lie inside the envelope F(I = 0) .. F(I = I_max) at
the present motion. :meth:`SemiActiveLimiter.limit` first makes the demand
dissipative (a demand with F v_rel < 0 becomes 0), then clips it to the
envelope computed from the Bouc-Wen model at the measured deflection and
velocity and the observed hysteresis state.
"""
from __future__ import annotations

from ..models.bouc_wen import BoucWenParams
from ..models.plant import force_envelope


class SemiActiveLimiter:
    """Dissipativity and envelope clipping of a demanded damper force."""

    def __init__(self, damper: BoucWenParams):
        self.p = damper

    def envelope(self, x_rel: float, v_rel: float, z_mm: float) -> tuple[float, float]:
        """(F_lo, F_hi) [N] achievable now, x_rel [m], v_rel [m/s], z [mm]."""
        return force_envelope(self.p, 1000.0 * x_rel, 1000.0 * v_rel, z_mm)

    def limit(self, f_demand: float, x_rel: float, v_rel: float, z_mm: float) -> float:
        """The achievable, dissipative damper force [N] nearest to ``f_demand``."""
        f = f_demand if f_demand * v_rel > 0.0 else 0.0
        lo, hi = self.envelope(x_rel, v_rel, z_mm)
        return hi if f > hi else lo if f < lo else f
