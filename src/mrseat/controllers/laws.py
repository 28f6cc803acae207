"""Force laws: sensor readings -> demanded damper force [N].

Each law has ``reset(ctx)``, ``demand(s) -> F`` and ``commit(F_applied)``: the
chain calls ``commit`` with the force that the limiter let through, so laws
with internal state (the ADRC observer, the PID integrator) see the *limited*
control, as DOMAIN.md section 5 recommends.

Units of the paper's Table 3 gains (not given in the paper; inferred): the
controlled variable y is the absolute seat displacement zs in **m** and the
control u is the active force on the seat in **kN** (equivalently y in mm and u
in N). Then b = 1/ms = 100 (m/s^2)/kN for the 10 kg seat, so Table 3's
b0 = 125 is a plausible nominal value, and the PID gains Kp = 127.5 kN/m
(127.5 N/mm), Ki = 60.8 kN/(m s), Kd = 0.012 kN s/m give forces of the
damper's order for centimetre motions. The damper force demand is F = -1000 u.
"""
from __future__ import annotations

import math

from .. import presets
from ..errors import InputError
from .estimators import AbsoluteMotion


class _AbsLaw:
    """Common part of the laws that need the absolute seat motion."""

    def __init__(self, sensing: str = "measured", f_corner: float = 0.2):
        self.est = AbsoluteMotion(f_corner, sensing)

    def _reset_est(self, ctx):
        self.dt = ctx.dt
        self.est.reset(ctx.dt)

    def commit(self, f_applied: float) -> None:
        pass


def _codes():
    # inside: mrseat.kernel imports numba, which the reference path never needs
    from ..kernel import laws

    return laws


class SkyhookLaw(_AbsLaw):
    """Clipped continuous skyhook: F = c_sky * vs [N], c_sky in N s/m."""

    def __init__(self, c_sky: float = 2000.0, **kw):
        super().__init__(**kw)
        self.c_sky = c_sky

    def reset(self, ctx):
        """Clear the state for a run with control period ``ctx.dt`` [s] (the context's damper and seat)."""
        self._reset_est(ctx)

    def demand(self, s) -> float:
        """The force demand [N] for sensor sample ``s``: c_sky times the estimated absolute seat velocity."""
        _, vs = self.est.update(s)
        return self.c_sky * vs

    def compiled_law(self, form) -> None:
        """Write this law (after reset) into a compiled form (:mod:`mrseat.kernel.laws`)."""
        form.cp[_codes().CP_LAW] = _codes().L_SKYHOOK
        form.estimator(self.est)
        form.law(self.c_sky)

    def describe(self):
        """The law's parameters for the report (JSON-serialisable)."""
        return {"c_sky": self.c_sky, "sensing": self.est.sensing}


class GroundhookLaw(_AbsLaw):
    """Groundhook / hybrid: F = a c_sky vs - (1 - a) c_gnd v0 [N].

    ``a = 1`` is skyhook, ``a = 0`` pure groundhook (damps the base motion:
    the damper force on the base is +F, so F = -c_gnd v0 opposes it).
    v0 = vs - v_rel from the estimated vs and the measured v_rel.
    """

    def __init__(self, c_sky: float = 2000.0, c_gnd: float = 2000.0, a: float = 0.0, **kw):
        super().__init__(**kw)
        if not 0.0 <= a <= 1.0:
            raise InputError("hybrid weight a must be in [0, 1]")
        self.c_sky, self.c_gnd, self.a = c_sky, c_gnd, a

    def reset(self, ctx):
        """Clear the state for a run with control period ``ctx.dt`` [s] (the context's damper and seat)."""
        self._reset_est(ctx)

    def demand(self, s) -> float:
        """The force demand [N] for sensor sample ``s``: a c_sky vs - (1 - a) c_gnd v0."""
        _, vs = self.est.update(s)
        v0 = vs - s.v_rel
        return self.a * self.c_sky * vs - (1.0 - self.a) * self.c_gnd * v0

    def compiled_law(self, form) -> None:
        """Write this law (after reset) into a compiled form (:mod:`mrseat.kernel.laws`)."""
        form.cp[_codes().CP_LAW] = _codes().L_GROUNDHOOK
        form.estimator(self.est)
        form.law(self.c_sky, self.c_gnd, self.a)

    def describe(self):
        """The law's parameters for the report (JSON-serialisable)."""
        return {"c_sky": self.c_sky, "c_gnd": self.c_gnd, "a": self.a, "sensing": self.est.sensing}


class PIDLaw(_AbsLaw):
    """PID on y = zs (r = 0), u [kN] the active force, F = -1000 u.

    Derivative on the measurement through a first-order filter (corner
    ``f_d`` [Hz]); anti-windup by back-calculation with tracking time ``t_t``
    [s] against the force the limiter actually let through.
    """

    def __init__(self, kp: float = 127.5, ki: float = 60.8, kd: float = 0.012,
                 f_d: float = 50.0, t_t: float = 0.1, u_max: float = 5.0, **kw):
        super().__init__(**kw)
        self.kp, self.ki, self.kd = kp, ki, kd
        self.f_d, self.t_t, self.u_max = f_d, t_t, u_max

    def reset(self, ctx):
        """Clear the state for a run with control period ``ctx.dt`` [s] (the context's damper and seat)."""
        self._reset_est(ctx)
        self._i = 0.0
        self._y = None
        self._d = 0.0
        self._e = 0.0
        self._u = 0.0
        self._ad = math.exp(-2 * math.pi * self.f_d * ctx.dt)

    def demand(self, s) -> float:
        """The force demand [N] for sensor sample ``s``: PID on the estimated absolute seat position [m]."""
        y, _ = self.est.update(s)
        if self._y is None:
            self._y = y
        dy = (y - self._y) / self.dt
        self._y = y
        self._d = self._ad * self._d + (1.0 - self._ad) * dy
        e = -y
        u = self.kp * e + self._i - self.kd * self._d
        u = max(-self.u_max, min(self.u_max, u))
        self._e, self._u = e, u
        return -1000.0 * u

    def commit(self, f_applied: float) -> None:
        """After the limiter: the force the damper is asked for, ``f_applied`` [N]; updates the law's state."""
        u_lim = -f_applied / 1000.0
        self._i += self.dt * (self.ki * self._e + (u_lim - self._u) / self.t_t)

    def compiled_law(self, form) -> None:
        """Write this law (after reset) into a compiled form (:mod:`mrseat.kernel.laws`)."""
        form.cp[_codes().CP_LAW] = _codes().L_PID
        form.estimator(self.est)
        form.law(self.kp, self.ki, self.kd, self.dt, self._ad, self.t_t, self.u_max)

    def describe(self):
        """The law's parameters for the report (JSON-serialisable)."""
        return {"kp": self.kp, "ki": self.ki, "kd": self.kd, "f_d": self.f_d, "t_t": self.t_t,
                "sensing": self.est.sensing}


class ADRCLaw(_AbsLaw):
    """Linear ADRC (paper Sect. 4.2) as a ZOH-discrete current observer.

    Plant model y'' = f + b0 u with y = zs [m], u the active force [kN]. Time-
    scaled states xi1 = y, xi2 = T y', xi3 = T^2 f (T the control period) make
    the observer gains dimensionless (DOMAIN.md section 5), beta = e^(-w0 T)::

        l1 = 1 - beta^3, l2 = 1.5 (1 - beta)^2 (1 + beta), l3 = (1 - beta)^3

    After a sample (short part): xi += l (y - xi1); U = kp' (r - xi1) - kd' xi2
    - xi3 with kp' = (wc T)^2, kd' = 2 zeta wc T; u = U / (b0 T^2), clamped to
    +-u_max. Before the next sample (``commit``, with the *limited* u):
    xi1 += xi2 + xi3/2 + U/2, xi2 += xi3 + U. Bumpless start: xi = (y, 0, 0) at
    the first sample (no control applied before it).

    The comfort target (``c_ref`` given, issue 16): instead of regulating the
    seat's position, the law drives the seat toward a skyhook reference model,
    y'' = -(c_ref / m) y' with the total disturbance cancelled by the share
    ``gamma``: U = -kd' xi2 - gamma xi3 with kd' = c_ref b0 T / 1000, i.e. the
    force F = c_ref y' (from the observer's velocity) plus gamma times the
    disturbance's cancellation, no position term (kp' = 0).

    Parameters
    ----------
    b0 : float
        nominal input gain [(m/s^2)/kN]
    w0 : float
        observer bandwidth [rad/s]
    wc : float
        controller bandwidth [rad/s] (position regulation; unused with c_ref)
    zeta : float
        closed-loop damping ratio
    u_max : float
        control magnitude limit [kN]
    c_ref : float or None
        the skyhook reference's damping [N s/m] (None: the paper's position regulation)
    gamma : float
        share of the estimated disturbance cancelled with c_ref [-]
    """

    def __init__(self, b0: float = 125.0, w0: float = 8.5, wc: float = 42.5, zeta: float = 1.0,
                 u_max: float = 5.0, c_ref: float | None = None, gamma: float = 1.0, **kw):
        super().__init__(**kw)
        if b0 == 0 or w0 <= 0 or wc <= 0:
            raise InputError("ADRC needs b0 != 0, w0 > 0 and wc > 0")
        if c_ref is not None and not (c_ref >= 0 and math.isfinite(c_ref)):
            raise InputError(f"ADRC c_ref must be >= 0, got {c_ref!r}")
        self.b0, self.w0, self.wc, self.zeta, self.u_max = b0, w0, wc, zeta, u_max
        self.c_ref, self.gamma = c_ref, float(gamma)

    def reset(self, ctx):
        """Clear the state for a run with control period ``ctx.dt`` [s] (the context's damper and seat)."""
        self._reset_est(ctx)
        T = ctx.dt
        beta = math.exp(-self.w0 * T)
        self.l1 = 1.0 - beta**3
        self.l2 = 1.5 * (1.0 - beta) ** 2 * (1.0 + beta)
        self.l3 = (1.0 - beta) ** 3
        if self.c_ref is None:
            self.kp_s = (self.wc * T) ** 2
            self.kd_s = 2.0 * self.zeta * self.wc * T
            self.g3 = 1.0
        else:  # the skyhook reference: F = c_ref y', no position term
            self.kp_s = 0.0
            self.kd_s = self.c_ref * self.b0 * T / 1000.0
            self.g3 = self.gamma
        self.bT2 = self.b0 * T * T
        self.xi = None
        self.u = 0.0

    def demand(self, s) -> float:
        """The force demand [N] for sensor sample ``s``: the extended state observer's correction, then the PD law
        on its states (or the skyhook reference model's target).
        """
        y, _ = self.est.update(s)
        if self.xi is None:
            self.xi = [y, 0.0, 0.0]
        x1, x2, x3 = self.xi
        e = y - x1
        x1 += self.l1 * e
        x2 += self.l2 * e
        x3 += self.l3 * e
        self.xi = [x1, x2, x3]
        U = self.kp_s * (0.0 - x1) - self.kd_s * x2 - self.g3 * x3
        u = U / self.bT2
        self.u = max(-self.u_max, min(self.u_max, u))
        return -1000.0 * self.u

    def commit(self, f_applied: float) -> None:
        """After the limiter: the observer's prediction with the force the damper is asked for, ``f_applied`` [N]."""
        U = self.bT2 * (-f_applied / 1000.0)
        x1, x2, x3 = self.xi
        self.xi = [x1 + x2 + 0.5 * x3 + 0.5 * U, x2 + x3 + U, x3]

    def compiled_law(self, form) -> None:
        """Write this law (after reset) into a compiled form (:mod:`mrseat.kernel.laws`)."""
        form.cp[_codes().CP_LAW] = _codes().L_ADRC
        form.estimator(self.est)
        form.law(self.l1, self.l2, self.l3, self.kp_s, self.kd_s, self.g3, self.bT2, self.u_max)

    @property
    def disturbance(self) -> float:
        """Estimated total disturbance f [m/s^2]."""
        return self.xi[2] / (self.dt * self.dt) if self.xi else 0.0

    def describe(self):
        """The law's parameters for the report (JSON-serialisable)."""
        d = {"b0": self.b0, "w0": self.w0, "wc": self.wc, "zeta": self.zeta, "u_max": self.u_max,
             "sensing": self.est.sensing}
        if self.c_ref is not None:
            d.update({"c_ref": self.c_ref, "gamma": self.gamma, "target": "skyhook reference"})
        return d


#: Table 3 of the paper and this project's tuned ADRC preset
#: the ADRC and PID gains, from the data files (mrseat/data/gains_*.json: Table 3, and the tuned ADRC)
ADRC_PRESETS = {"table3": presets.gains("adrc-table3"), "tuned": presets.gains("adrc-tuned")}
PID_PRESETS = {"table3": presets.gains("pid-table3")}
