"""Laws designed for comfort on what a seat measures (issue 16): the LQG law, skyhook and hybrid with the
driver lag in the loop, and the parts every one of them uses.

Measured here (docs/laws.md): on the realistic floors the analytic chain lost most of the gap to the
exact inverse through two things a real seat has and the paper's model had not: the 10 ms current driver
and a quantised, noisy deflection sensor. Two cheap parts remove them:

- :class:`DriverLagInverse`: the current driver is a first-order lag of time constant tau; the law's
  current is put through its exact inverse over one period, ``i_cmd = (i_des - e i_model) / (1 - e)``
  with ``e = exp(-T / tau)``, clamped to [0, I_max], while ``i_model`` follows the lag with the current
  actually commanded (a driver model in the controller). Clamped, this drives the coil as fast as the
  driver allows toward what the law wants.
- a **play operator** on the deflection before the hysteresis observer: ``x_p = clamp(x_p, x - p,
  x + p)``. The Bouc-Wen state flips within 0.4 mm of reversal, so every noisy or quantised sample
  that reverses the deflection moved the observed state; a play of a few sensor steps removes those
  false reversals and keeps the real ones (0.06 mm: 2.5 steps of the 12-bit 100 mm sensor).

The comfort law, :class:`ComfortLaw`, is one linear feedback on measured and estimated signals::

    F = -(g_x x_rel + g_v v_rel + g_q q + g_b b + g_v0 v0 + g_a0 a_floor)

- b = ms a_seat + ks x_rel + F_model: the force the operator's body puts on the seat, from the seat
  accelerometer, the deflection and the damper's own model force at the present motion and the modelled
  fluid current (no load cell is needed);
- q: the operator's compression z1 - zs, from b through the body's own dynamics, b = k1 q + c1 q'
  (exactly discretised, time constant c1 / k1 = 5 ms for Table 4);
- v0: the floor velocity from the floor accelerometer (the band-limited integral of
  :class:`~mrseat.controllers.estimators.AbsoluteMotion`).

With these the full state of the 2-DOF seat model is reconstructed from what a seat measures, and:

- ``lqg``: the gains are the LQR of the clipped-optimal bound (:mod:`.optimal`) on that state, with the
  cost on the operator's acceleration (unweighted: measured, it clips better than the Wk-weighted design
  on every scenario tried, and needs no filter states in the firmware), travel and force;
- ``skyhook-lc``: g_v = g_v0 = c_sky (F = c_sky vs), the others 0;
- ``hybrid-lc``: F = a c_sky vs - (1 - a) c_gnd v0.

Each runs in :class:`~mrseat.controllers.chain.SemiActiveChain` with the lag inverse and the play
operator (``lag_comp``, ``play``); the C firmware's ``MRS_LAW_COMFORT`` (firmware/include/mrs/comfort.h)
is the same law in fixed point.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .estimators import AbsoluteMotion
from .optimal import lqr_gain

#: the deflection play of the comfort chains [m]: 2.5 steps of a 12-bit sensor over a 100 mm stroke
DEFAULT_PLAY = 0.06e-3


class DriverLagInverse:
    """The exact one-period inverse of a first-order current driver, with its model of the fluid current.

    Parameters
    ----------
    tau : float
        driver time constant [s]; 0 makes it a pass-through
    dt : float
        control period [s]
    i_max : float
        largest current [A]
    """

    def __init__(self, tau: float, dt: float, i_max: float):
        self.tau = float(tau)
        self.e = math.exp(-dt / self.tau) if self.tau > 0 else 0.0
        self.g = 1.0 / (1.0 - self.e)
        self.i_max = float(i_max)
        self.i_model = 0.0

    def command(self, i_desired: float) -> float:
        """The current to command now [A] so that the fluid current reaches ``i_desired`` as fast as it can."""
        if self.tau <= 0:
            self.i_model = i_desired
            return i_desired
        i = (i_desired - self.e * self.i_model) * self.g
        i = 0.0 if i < 0.0 else self.i_max if i > self.i_max else i
        self.i_model = self.e * self.i_model + (1.0 - self.e) * i
        return i


class Play:
    """The play (backlash) operator of width ``p`` [m] on the deflection: small reversals are ignored."""

    def __init__(self, p: float):
        self.p = float(p)
        self.x = None

    def __call__(self, x: float) -> float:
        if self.p <= 0:
            return x
        if self.x is None:
            self.x = x
        lo, hi = x - self.p, x + self.p
        self.x = lo if self.x < lo else hi if self.x > hi else self.x
        return self.x


def lqg_gains(seat, r: float, q_travel: float, floor_hz: float = 0.0, floor_zeta: float = 0.3) -> dict:
    """The comfort law's gains from the LQR on the seat state (unweighted operator acceleration cost).

    The LQR state [q1, qs, v1, vs] (+ floor velocity and acceleration with a floor model) is rebuilt from
    q1 = x + q, qs = x, v1 = v + q' + v0, vs = v + v0 and q' = (b - k1 q) / c1; the gains of
    :class:`ComfortLaw` follow by collecting terms.
    """
    K = lqr_gain(seat, r, q_travel, floor_hz, floor_zeta, weighting="none")
    k1, c1 = seat.design().k1, seat.design().c1
    g = {"g_x": K[0] + K[1], "g_v": K[2] + K[3], "g_q": K[0] - K[2] * k1 / c1, "g_b": K[2] / c1,
         "g_v0": K[2] + K[3], "g_a0": 0.0}
    if len(K) > 4:  # the floor model's states: v0 and a0
        g["g_v0"] += K[4]
        g["g_a0"] = K[5]
    return {k: float(v) for k, v in g.items()}


def skyhook_gains(c_sky: float, c_gnd: float = 0.0, a: float = 1.0) -> dict:
    """Hybrid skyhook/groundhook as comfort-law gains: F = a c_sky vs - (1 - a) c_gnd v0."""
    if not 0.0 <= a <= 1.0:
        raise InputError("hybrid weight a must be in [0, 1]")
    return {"g_x": 0.0, "g_v": -a * c_sky, "g_q": 0.0, "g_b": 0.0,
            "g_v0": -(a * c_sky - (1.0 - a) * c_gnd), "g_a0": 0.0}


def sky_rel_gains(c_sky: float, c_rel: float = 0.0) -> dict:
    """Skyhook with a relative damping part as comfort-law gains: F = c_sky vs + c_rel v_rel (the adaptive
    skyhook's band: a passive damper's force on top of the skyhook's)."""
    return {"g_x": 0.0, "g_v": -(c_sky + c_rel), "g_q": 0.0, "g_b": 0.0, "g_v0": -c_sky, "g_a0": 0.0}


GAIN_NAMES = ("g_x", "g_v", "g_q", "g_b", "g_v0", "g_a0")


@dataclass(frozen=True)
class Adaptation:
    """How a comfort law follows the floor and guards the end stops (issue 26); the defaults do neither.

    Attributes
    ----------
    sev_edges : tuple of float
        the floor's severity, measured as the deflection's running rms [m], at which the law moves to its next
        gain set (ascending; empty: one set)
    t_sev : float
        the running rms's time constant [s]
    x_stop : float
        the end zone: where the seat must have stopped, each side of mid-ride [m] (0: no end zone)
    a_end : float
        the deceleration [m/s^2] the end zone leaves to the rest of the law: the seat, moving toward the stop
        at v_o = v sgn(x) with d = x_stop - |x| to go, is braked only when v_o^2 > 2 a_end d (it could not
        stop in time at a_end)
    g_end : float
        the braking force per excess squared velocity [N s^2/m^2 = kg/m]:
        F_end = g_end max(0, v_o^2 - 2 a_end d) sgn(x) while v_o > 0, else 0 -- continuous in the deflection
        and its rate (no force step where the zone starts: a step shakes the person on a smooth floor), and
        dissipative wherever it acts
    mass_ref : float
        the operator [kg] the gains are given for: with another on the seat they scale with the suspended mass
        (the weight adjustment tells the ECU who sits there), the same damping ratios; 0: as given
    """

    sev_edges: tuple = ()
    t_sev: float = 2.0
    x_stop: float = 0.0
    a_end: float = 0.0
    g_end: float = 0.0
    mass_ref: float = 0.0

    def __post_init__(self):
        e = tuple(float(v) for v in self.sev_edges)
        if any(not (math.isfinite(v) and v > 0) for v in e) or list(e) != sorted(e) or len(e) > 3:
            raise InputError(f"the severity edges must be up to 3 ascending positive deflections [m], got {e}")
        for f in ("t_sev", "x_stop", "a_end", "g_end", "mass_ref"):
            v = getattr(self, f)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise InputError(f"adaptation {f} must be a finite number >= 0, got {v!r}")
        if e and not self.t_sev > 0:
            raise InputError("adaptation t_sev must be > 0 with severity edges")

    @classmethod
    def of(cls, p: dict) -> "Adaptation":
        """From a law's parameters: ``sev_1``, ``sev_2``, ``sev_3`` (0: unused), ``t_sev``, ``x_stop``, ``a_end``,
        ``g_end``."""
        edges = tuple(float(p[k]) for k in ("sev_1", "sev_2", "sev_3") if float(p.get(k, 0.0)) > 0)
        return cls(edges, float(p.get("t_sev", 2.0)), float(p.get("x_stop", 0.0)), float(p.get("a_end", 0.0)),
                   float(p.get("g_end", 0.0)), float(p.get("mass_ref", 0.0)))


def sky_adapt_gains(p: dict) -> list[dict]:
    """The adaptive skyhook's gain sets, one per severity band: ``c_sky`` [N s/m] and the relative damping
    ``c_rel`` [N s/m] of band 1, ``c_sky_j`` / ``c_rel_j`` of band j (``c_sky_j`` 0, ``c_rel_j`` < 0: band 1's)."""
    n = len(Adaptation.of(p).sev_edges)
    out = [sky_rel_gains(float(p["c_sky"]), float(p["c_rel"]))]
    for j in range(2, 2 + n):
        cs = float(p[f"c_sky_{j}"]) or float(p["c_sky"])
        cr = float(p[f"c_rel_{j}"]) if float(p[f"c_rel_{j}"]) >= 0 else float(p["c_rel"])
        out.append(sky_rel_gains(cs, cr))
    return out


#: the adaptation's parameters every comfort law takes, with their defaults (none: the law as it was)
ADAPT_DEFAULTS = {"sev_1": 0.0, "sev_2": 0.0, "sev_3": 0.0, "t_sev": 2.0, "x_stop": 0.0, "a_end": 0.0, "g_end": 0.0,
                  "mass_ref": 0.0}


class ComfortLaw:
    """F = -(g_x x + g_v v + g_q q + g_b b + g_v0 v0 + g_a0 a_floor) [N] (module docstring), with the gains of the
    floor's present severity and the end zone's force (:class:`Adaptation`).

    ``gains`` [N/m, N s/m, N/m, 1, N s/m, N s^2/m] as :func:`lqg_gains` or :func:`skyhook_gains` make them: one set,
    or a list of one set per severity band (``adapt.sev_edges`` has one edge fewer).
    The chain gives each sample the damper's model force at the present motion (``model_force``).
    """

    needs_model_force = True

    def __init__(self, gains, f_corner: float = 0.2, sensing: str = "measured", adapt: Adaptation | None = None,
                 **describe):
        sets = gains if isinstance(gains, (list, tuple)) else [gains]
        self.gain_sets = [{k: float(g[k]) for k in GAIN_NAMES} for g in sets]
        self.given_sets = list(self.gain_sets)
        self.gains = self.gain_sets[0]
        self.adapt = adapt or Adaptation()
        if len(self.gain_sets) not in (1, len(self.adapt.sev_edges) + 1):
            raise InputError(f"{len(self.gain_sets)} gain sets for {len(self.adapt.sev_edges)} severity edges")
        self.est = AbsoluteMotion(f_corner, sensing)
        self._describe = describe

    def reset(self, ctx):
        """Clear the state for a run with control period ``ctx.dt`` [s] (the context's damper and seat)."""
        st = ctx.seat.design()
        self.ms, self.ks, self.k1, self.c1 = st.ms, st.ks, st.k1, st.c1
        self.eq = math.exp(-self.k1 / self.c1 * ctx.dt)
        self.q = 0.0
        self.est.reset(ctx.dt)
        self.model_force = 0.0
        a = self.adapt
        self.mass_scale = 1.0
        if a.mass_ref > 0.0:  # the operator on the seat: gains of the same damping ratios
            self.mass_scale = ctx.seat.suspended_mass() / ctx.seat.suspended_mass(a.mass_ref)
            self.gain_sets = [{k: v * self.mass_scale for k, v in g.items()} for g in self.given_sets]
            self.gains = self.gain_sets[0]
        self.g_end = a.g_end * self.mass_scale  # a force: it follows the mass; a_end, a deceleration, does not
        self.e_sev = math.exp(-ctx.dt / a.t_sev) if a.sev_edges else 0.0
        self.sev2 = 0.0  # the deflection's running mean square [m^2]
        self.edges2 = [e * e for e in a.sev_edges]
        if len(self.gain_sets) == 1 and a.sev_edges:
            self.gain_sets = self.gain_sets * (len(a.sev_edges) + 1)
        self.band = 0

    def demand(self, s) -> float:
        """The force demand [N] for sensor sample ``s``: the linear law on the measured signals with the gains of
        the floor's severity band, plus the end zone's force (:class:`Adaptation`).
        """
        b = self.ms * s.a_seat + self.ks * s.x_rel + self.model_force
        # b = k1 q + c1 q', b held over the period: q exactly discretised
        self.q = self.eq * self.q + (1.0 - self.eq) * b / self.k1
        _, vs = self.est.update(s)
        v0 = vs - s.v_rel
        if self.edges2:  # the deflection's running mean square picks the band
            x = s.x_rel
            self.sev2 = self.e_sev * self.sev2 + (1.0 - self.e_sev) * (x * x)
            band = 0
            for e2 in self.edges2:
                if self.sev2 >= e2:
                    band += 1
            self.band = band
            self.gains = self.gain_sets[band]
        g = self.gains
        f = -(g["g_x"] * s.x_rel + g["g_v"] * s.v_rel + g["g_q"] * self.q + g["g_b"] * b + g["g_v0"] * v0
              + g["g_a0"] * s.a_floor)
        a = self.adapt
        if a.x_stop > 0.0:
            vo = s.v_rel if s.x_rel > 0.0 else -s.v_rel  # toward the nearer stop
            if vo > 0.0:
                ex = vo * vo - 2.0 * a.a_end * (a.x_stop - abs(s.x_rel))
                if ex > 0.0:
                    fe = self.g_end * ex
                    f += fe if s.x_rel > 0.0 else -fe
        return f

    def commit(self, f_applied: float) -> None:
        """After the limiter: the force the damper is asked for, ``f_applied`` [N]; updates the law's state."""
        pass

    def compiled_law(self, form) -> None:
        """Write this law (after reset) into a compiled form (:mod:`mrseat.kernel.laws`)."""
        # inside: mrseat.kernel imports numba, which the reference path never needs
        from ..kernel import laws

        form.cp[laws.CP_LAW] = laws.L_COMFORT
        form.estimator(self.est)
        g = self.gain_sets[0]
        a = self.adapt
        form.law(g["g_x"], g["g_v"], g["g_q"], g["g_b"], g["g_v0"], g["g_a0"], self.ms, self.ks, self.k1, self.eq,
                 len(self.edges2), self.e_sev, a.x_stop, a.a_end, self.g_end, *self.edges2)
        for k, gs in enumerate(self.gain_sets[1:4]):
            form.cp[laws.CP_K + 6 * k:laws.CP_K + 6 * k + 6] = [gs[n] for n in GAIN_NAMES]

    def describe(self):
        """The law's parameters for the report (JSON-serialisable)."""
        d = {**self._describe, **{k: round(v, 9) for k, v in self.gain_sets[0].items()}, "sensing": self.est.sensing}
        a = self.adapt
        if a.sev_edges:
            d["severity"] = {"edges_m": list(a.sev_edges), "t_s": a.t_sev,
                             "gain_sets": [{k: round(v, 9) for k, v in g.items()} for g in self.gain_sets]}
        if a.x_stop:
            d["end_zone"] = {"x_stop_m": a.x_stop, "a_end_m_per_s2": a.a_end, "g_end_kg_per_m": a.g_end}
        if a.mass_ref:
            d["mass_ref_kg"] = a.mass_ref
        return d


def lqg_law(r: float = 1e-6, q_travel: float = 100.0, floor_hz: float = 0.0, floor_zeta: float = 0.3,
            f_corner: float = 0.2, sensing: str = "measured", seat=None, bands=(), adapt: Adaptation | None = None):
    """A :class:`ComfortLaw` with LQR gains, designed at reset on the context's seat (its person at the operator's
    mass: the law follows the weight adjustment); ``bands``: the (r, q_travel) of the severity bands above the
    first (``adapt.sev_edges``)."""
    return _LQGLaw(r, q_travel, floor_hz, floor_zeta, f_corner, sensing, bands, adapt)


class _LQGLaw(ComfortLaw):
    def __init__(self, r, q_travel, floor_hz, floor_zeta, f_corner, sensing, bands=(), adapt=None):
        self.design = {"r": float(r), "q_travel": float(q_travel), "floor_hz": float(floor_hz),
                       "floor_zeta": float(floor_zeta)}
        self.bands = [(float(rb), float(qb)) for rb, qb in bands]
        adapt = adapt or Adaptation()
        super().__init__([{k: 0.0 for k in GAIN_NAMES}] * (len(self.bands) + 1), f_corner, sensing, adapt)

    def reset(self, ctx):
        d = self.design
        self.gain_sets = [lqg_gains(ctx.seat, **d)] + [
            lqg_gains(ctx.seat, rb, qb, d["floor_hz"], d["floor_zeta"]) for rb, qb in self.bands]
        self.given_sets = list(self.gain_sets)
        self.gains = self.gain_sets[0]
        super().reset(ctx)

    def describe(self):
        return {**self.design, **super().describe()}


def comfort_gains_array(gains: dict) -> np.ndarray:
    """The gains in the firmware's order (g_x, g_v, g_q, g_b, g_v0, g_a0)."""
    return np.array([gains[k] for k in ("g_x", "g_v", "g_q", "g_b", "g_v0", "g_a0")])
