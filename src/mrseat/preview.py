"""The preview limit: what this semi-active damper could do if it knew the floor ahead (issue 26, DOMAIN.md §10).

A clipped LQR tuned per case (``clipped-lqr``) is a good law, not an upper limit. This is the limit's
estimate: not a law but an optimisation over the known floor record, the row ``preview-limit``.

**What is optimised.** The coil current the damper is commanded, held over knots :data:`KNOT` s apart, in
[0, I_max], over a window of :data:`HORIZON` s of the floor ahead; the cost is the energy of the
Wk-weighted operator acceleration over the window (ISO 2631-1's weighting, the filter's state carried
from the run so far) plus a steep penalty on travel beyond the free stroke (the stops). The window's first
:data:`STRIDE` s are applied, and the next window starts there (receding horizon), warm-started from the
last solution. The model the optimiser drives is the compiled plant itself (:mod:`mrseat.kernel.plant`): the
damper's Bouc-Wen force at the current it is given, with its hysteresis and the driver's lag, so every
force it finds is one this damper makes at that motion -- within its envelope and, as a passive device,
dissipative: the constraints DOMAIN.md names are the model's own, not added ones.

**How.** L-BFGS-B (scipy) with forward-difference gradients computed in one compiled call: the base run
keeps the state at every knot, and each knot's perturbed run starts from it. Each window starts from the best
of the last solution moved on, 0 A and a tenth of I_max.

**How it is reported.** The profile found is replayed through the ordinary loop by :class:`Replay` (ideal
sensing, no actuation delay: the limit knows the state and acts at once), so its metrics are those of every
row, and a study gives each law's a_w gain as a share of this one's ("of limit").

Assumptions, stated with the figures: a local optimiser's best is a *lower* estimate of the true limit (the
true optimum can only be better, so "of limit" is an upper estimate of a law's share); the knots' 20 ms
resolve what a 10 ms driver lag lets through; the cost weighs the operator only (not SEAT at the seat surface).
It costs minutes a seed for a 60 s run (``tools/bench/bench_goals.py`` gives it on the realistic default).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import optimize

from . import metrics
from .controllers import PREVIEW_DEFAULTS
from .controllers.base import Command, Controller
from .errors import InputError
from .kernel import JIT, njit
from .kernel.plant import NOUT, O_A1, O_XREL, disc_array, plant_arrays, plant_step, state_array
from .models.plant import Plant

#: the current's knots [s], the window [s], the part of it applied before the next [s], the optimiser's iterations
#: per window (the row's parameters: ``[controllers.X] law = "preview-limit"`` may change them)
KNOT, HORIZON, STRIDE, MAX_ITER = (PREVIEW_DEFAULTS[k] for k in ("knot", "horizon", "stride", "max_iter"))
#: the penalty on travel beyond the free stroke [1/(m^2 s^4) per m^2]: 0.3 mm into the stops costs as much as
#: 1 m/s^2 of weighted acceleration
STOP_WEIGHT = 1.0e7


@njit(**JIT)
def _run(st, prm, elem, masses, disc, zl, knots, k0, knot_steps, n_steps, dt, sos, zi, lim, w_stop, out, work):
    """From state ``st`` and Wk filter state ``zi`` (both advanced in place), ``n_steps`` periods with the
    current ``knots[k0 + j // knot_steps]``; returns the cost (module docstring)."""
    ns = sos.shape[0]
    cost = 0.0
    for j in range(n_steps):
        i = knots[k0 + j // knot_steps]
        plant_step(st, prm, elem, masses, disc, zl, i, dt, 0.0, False, False, True, out, work)
        y = out[O_A1]
        for s in range(ns):  # the Wk cascade, direct form II transposed (scipy's sosfilt)
            b0, b1, b2, a1, a2 = sos[s, 0], sos[s, 1], sos[s, 2], sos[s, 4], sos[s, 5]
            x = y
            y = b0 * x + zi[s, 0]
            zi[s, 0] = b1 * x - a1 * y + zi[s, 1]
            zi[s, 1] = b2 * x - a2 * y
        cost += y * y
        d = abs(out[O_XREL]) - lim
        if d > 0.0:
            cost += w_stop * d * d
    return cost * dt


@njit(**JIT)
def _cost_grad(st0, prm, elem, masses, disc, zl, knots, knot_steps, n_steps, dt, sos, zi0, lim, w_stop, eps, imax,
               out, work):
    """The window's cost and its forward-difference gradient in the knots: the base run keeps the state, the
    filter's and the cost so far at every knot; knot k's perturbed run starts from there."""
    nk = len(knots)
    n_st = len(st0)
    sts = np.empty((nk, n_st))
    zis = np.empty((nk, zi0.shape[0], 2))
    part = np.zeros(nk + 1)
    st = st0.copy()
    zi = zi0.copy()
    for k in range(nk):
        sts[k] = st
        zis[k] = zi
        steps = min(knot_steps, n_steps - k * knot_steps)
        part[k + 1] = part[k] + _run(st, prm, elem, masses, disc, zl, knots, k, knot_steps, steps, dt, sos, zi, lim,
                                     w_stop, out, work)
    cost = part[nk]
    grad = np.zeros(nk)
    kn = knots.copy()
    for k in range(nk):
        h = eps if knots[k] + eps <= imax else -eps
        kn[k] = knots[k] + h
        st = sts[k].copy()
        zi = zis[k].copy()
        c = part[k] + _run(st, prm, elem, masses, disc, zl, kn, k, knot_steps, n_steps - k * knot_steps, dt, sos, zi,
                           lim, w_stop, out, work)
        grad[k] = (c - cost) / h
        kn[k] = knots[k]
    return cost, grad


def profile(sc, seed: int, knot: float = KNOT, horizon: float = HORIZON, stride: float = STRIDE,
            max_iter: float = MAX_ITER) -> tuple[np.ndarray, dict]:
    """The preview limit's commanded current for every control period of one run [A], and a report (the windows,
    the optimiser's iterations, the cost against 0 A's)."""
    for name, v in (("knot", knot), ("horizon", horizon), ("stride", stride)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise InputError(f"preview limit: {name} must be a positive time [s], got {v!r}")
    if stride > horizon:
        raise InputError("preview limit: the stride must not exceed the horizon")
    ctx = sc.context()
    dt = ctx.dt
    plant = Plant(sc.excitation(seed), ctx.seat, ctx.damper)
    n = sc.periods(plant.t_end)
    prm, elem, masses, zl = plant_arrays(plant)
    disc = disc_array(plant, dt)
    st = state_array(plant)
    out = np.zeros(NOUT)
    work = np.zeros(6 * plant.model.n)
    sos = np.ascontiguousarray(metrics.wk_sos(sc.fs))
    zi = np.zeros((sos.shape[0], 2))
    lim = ctx.seat.travel_limit
    imax = ctx.damper.current_max
    ks = max(1, int(round(knot / dt)))
    n_h, n_s = int(round(horizon / dt)), max(ks, int(round(stride / dt)) // ks * ks)
    applied = np.zeros(n)
    prev = None
    iters, windows, gains = 0, 0, []
    k = 0
    while k < n:
        steps = min(n_h, n - k)
        nk = -(-steps // ks)
        x0 = np.full(nk, 0.0)
        if prev is not None:  # the last solution moved on by the stride, its end held
            m = min(len(prev), nk)
            x0[:m] = prev[:m]
            x0[m:] = prev[-1] if len(prev) else 0.0

        def fg(x, st=st, zi=zi, steps=steps):
            c, g = _cost_grad(st, prm, elem, masses, disc, zl, np.ascontiguousarray(x), ks, steps, dt, sos, zi, lim,
                              STOP_WEIGHT, 1e-3 * imax, imax, out, work)
            return c, g

        c_off, _ = fg(np.zeros(nk))
        # from the best of three starts: the last solution moved on, 0 A, a tenth of I_max
        starts = [x0, np.zeros(nk), np.full(nk, 0.1 * imax)]
        x0 = min(starts, key=lambda x: fg(x)[0])
        res = optimize.minimize(fg, x0, jac=True, method="L-BFGS-B", bounds=[(0.0, imax)] * nk,
                                options={"maxiter": max(1, int(max_iter))})
        x = np.clip(res.x, 0.0, imax)
        iters += int(res.nit)
        windows += 1
        gains.append(float(res.fun / c_off) if c_off > 0 else 1.0)
        take = min(n_s, n - k)
        for j in range(take):
            applied[k + j] = x[j // ks]
        _run(st, prm, elem, masses, disc, zl, x, 0, ks, take, dt, sos, zi, lim, STOP_WEIGHT, out, work)
        prev = x[take // ks:]
        k += take
    return applied, {"knot_s": ks * dt, "horizon_s": n_h * dt, "stride_s": n_s * dt, "windows": windows,
                     "iterations": iters, "max_iter": max(1, int(max_iter)),
                     "window_cost_vs_0A": {"mean": float(np.mean(gains)), "max": float(np.max(gains))}}


class Replay(Controller):
    """A current profile [A], one value per control period, whatever the samples (the preview limit's)."""

    needs_model_force = False

    def __init__(self, currents, report: dict | None = None):
        self.currents = np.asarray(currents, dtype=float)
        self.report = dict(report or {})

    def reset(self, ctx):
        """Back to the first period."""
        self.k = 0

    def step(self, s) -> Command:
        """The next period's current [A]."""
        i = float(self.currents[min(self.k, len(self.currents) - 1)])
        self.k += 1
        return Command(i)

    def describe(self):
        """The optimisation's settings and outcome (JSON-serialisable)."""
        return {"preview": self.report}


def replay_scenario(sc):
    """The scenario the profile is replayed on: the limit senses ideally and acts without delay."""
    return sc.replace(sensing="ideal", delay=0.0)
