"""Bouc-Wen identification from test-rig data (paper Sect. 2, Tables 1-2, Eq. 1, Fig. 4).

A test is one record at a constant coil current: displacement x [mm], velocity v [mm/s], current
I [A] and force F [N]. :func:`fit_level` fits, by bounded nonlinear least squares
(``scipy.optimize.least_squares``, trust-region reflective, Table 1's ranges as bounds),

    F = c0 v + k0 (x - x0) + alpha z,   dz/dx = A - (gamma sgn(v z) + beta) |z|   (n = 1)

to one test; :func:`identify` fits every level, then the current dependence of c0 and alpha as
quadratics (Table 2's form, ``numpy.polyfit``) and the shared beta, gamma, k0, x0 as medians over
the levels (``mode="levels"``), or refines all of them jointly over every test from that start
(``mode="joint"``). The result is a :class:`mrseat.models.bouc_wen.BoucWenParams`, written as a damper preset
file that the plant, the ANFIS data generator and the firmware's limiter and inverse read.

Assumptions, stated because they change what a fit means:

- n = 1 (Table 2's value; the hysteresis update is then exact, :mod:`mrseat.models.bouc_wen`).
- alpha and A are **not separately identifiable** for n = 1: z = A w(x; beta, gamma) is linear in A,
  so only the product alpha A reaches the force. A is held at a given value (default Table 2's
  55.237) and alpha carries the product; a fit that also freed A would wander along that valley.
- The first sample's hysteresis state is z = 0; the first ``settle`` seconds (default: the first
  10 % of each test) are left out of the residual so that state has been forgotten.
- Quality per test (after the settle time): NRMSE = rms(F_model - F) / rms(F - mean F) (the usual,
  rms-based figure, = sqrt(1 - R^2)), R^2 = 1 - SSE / SST, and beside them the range NRMSE
  rms(F_model - F) / (max F - min F), 4 to 6 times smaller (``nrmse_range``).
"""
from __future__ import annotations

import json
import math
import os
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import presets
from .models import bouc_wen, spencer
from .models.bouc_wen import BoucWenParams, simulate_force
from .models.damper_recursions import bouc_wen_force, bouc_wen_states
from .outputs import save_figure
from .records import MIN_SAMPLES, RecordError, read_columns

# Table 1: parameter ranges (the identification's default bounds); units mm, N, s.
TABLE1_BOUNDS = {"c0": (0.1, 0.6), "beta": (0.0001, 1.0), "gamma": (0.0001, 5.0), "k0": (0.0, 5.0),
                 "x0": (0.0, 5.0), "A": (0.0, 100.0), "alpha": (0.0, 80.0)}
LEVEL_PARAMS = ("c0", "k0", "x0", "alpha", "beta", "gamma")


#: Bouc-Wen A held fixed in every fit (Table 2's; the module docstring says why A is not fitted)
FIXED_A = 55.237


class IdentifyError(RecordError):
    """Bad input data or options: a one-line message for the user."""


@dataclass
class Test:
    """One record at constant current. x [mm], v [mm/s], current [A], force [N], fs [Hz]."""

    name: str
    x: np.ndarray
    v: np.ndarray
    current: float
    force: np.ndarray
    fs: float


@dataclass
class Record:
    """A record with a varying command: x [mm], v [mm/s], cmd [A or V, as the driver takes it], force [N]."""

    name: str
    x: np.ndarray
    v: np.ndarray
    cmd: np.ndarray
    force: np.ndarray
    fs: float
    t0: float = 0.0  #: the first sample's time after the record's start [s] (a --window's start)


@dataclass
class LevelFit:
    """One constant-current test's fit: ``params`` in Table 1's units (c0 N s/mm, k0 N/mm, x0 mm, alpha N/mm,
    beta and gamma 1/mm^2), ``stderr`` their standard errors from the Jacobian at the optimum (the residuals'
    variance times (J^T J)^-1: a lower bound where the residuals are correlated), ``at_bound`` the parameters
    the search left on a bound of its box (constrained there, not identified)."""

    test: str
    current: float
    params: dict[str, float]
    nrmse: float
    r2: float
    cost: float
    nfev: int
    stderr: dict[str, float] = field(default_factory=dict)
    at_bound: list[str] = field(default_factory=list)


@dataclass
class Identification:
    params: BoucWenParams
    levels: list[LevelFit]
    quality: list[dict] = field(default_factory=list)  # per test with the final model
    mode: str = "levels"


def read_csv(path, x_col="x", v_col="v", i_col="current", f_col="force", t_col: str | None = "t",
             x_scale=1.0, v_scale=1.0, i_scale=1.0, f_scale=1.0, fs: float | None = None,
             level_tol: float = 1e-3, window: tuple[float, float] | None = None, strict: bool = False) -> list[Test]:
    """Constant-current tests from one CSV: columns by name, each scaled to mm, mm/s, A, N.

    A file may hold several constant-current levels one after the other: it is split where the
    current changes by more than ``level_tol`` A. ``window`` and ``strict``: as :func:`mrseat.records.
    read_columns` (displacement and force screened for clipped, stuck and jumping samples). Errors as
    :func:`read_columns`, and for a level shorter than MIN_SAMPLES.
    """
    path = Path(path)
    c, fs = read_columns(path, [x_col, v_col, i_col, f_col], t_col, fs, window=window,
                         screen_cols=[x_col, f_col], strict=strict)
    x, v, cur, f = c[x_col] * x_scale, c[v_col] * v_scale, c[i_col] * i_scale, c[f_col] * f_scale
    cuts = [0] + [k for k in range(1, len(cur)) if abs(cur[k] - cur[k - 1]) > level_tol] + [len(cur)]
    tests = []
    for j, (lo, hi) in enumerate(zip(cuts[:-1], cuts[1:])):
        if hi - lo < MIN_SAMPLES:
            raise IdentifyError(f"{path}: the level starting on line {lo + 2} has only {hi - lo} samples; "
                                f"need at least {MIN_SAMPLES} at a constant current (a record with a varying "
                                "command: --mode driven)")
        name = path.stem if len(cuts) == 2 else f"{path.stem}#{j + 1}"
        tests.append(Test(name, x[lo:hi], v[lo:hi], float(np.median(cur[lo:hi])), f[lo:hi], fs))
    return tests


def read_record(path, x_col="x", v_col="v", u_col="current", f_col="force", t_col: str | None = "t",
                x_scale=1.0, v_scale=1.0, u_scale=1.0, f_scale=1.0, fs: float | None = None,
                stride: int = 1, window: tuple[float, float] | None = None, strict: bool = False) -> "Record":
    """One record with a varying command (current or driver voltage), for ``mode="driven"``; ``window``
    and ``strict`` as :func:`read_csv`."""
    if stride < 1:
        raise IdentifyError(f"stride must be >= 1, got {stride}")
    path = Path(path)
    c, fs = read_columns(path, [x_col, v_col, u_col, f_col], t_col, fs, window=window,
                         screen_cols=[x_col, f_col], strict=strict)
    sl = slice(None, None, stride)
    t0 = 0.0 if window is None else math.ceil(window[0] * fs - 1e-9) / fs  # the window's first sample
    return Record(path.stem, c[x_col][sl] * x_scale, c[v_col][sl] * v_scale, c[u_col][sl] * u_scale,
                  c[f_col][sl] * f_scale, fs / stride, t0)


def _model(p: dict, x, v, A: float = FIXED_A):
    bw = BoucWenParams((p["c0"], 0.0, 0.0), (p["alpha"], 0.0, 0.0), p["k0"], p["x0"], p["beta"], p["gamma"],
                       1.0, A)
    return simulate_force(bw, x, v, 0.0)[0]


def quality(f_model, f_meas) -> tuple[float, float, float]:
    """(NRMSE, R^2, range NRMSE) of a model's force against the measured one, on the samples given (the
    caller passes the active part: after the settle time).

    NRMSE is the usual, rms-based figure: rms(F_model - F) / rms(F - mean F), which is sqrt(1 - R^2); the
    range NRMSE divides the same rms error by max F - min F instead (4 to 6 times smaller on damper
    records: reported beside it, never in its place)."""
    e = f_model - f_meas
    rng = float(np.ptp(f_meas)) or 1.0
    sd = float(np.std(f_meas)) or 1.0
    sst = float(np.sum((f_meas - f_meas.mean()) ** 2)) or 1.0
    rms = float(np.sqrt(np.mean(e ** 2)))
    return rms / sd, float(1.0 - np.sum(e ** 2) / sst), rms / rng


def _skip(t: Test, settle: float | None) -> int:
    return int(round((0.1 * len(t.x) / t.fs if settle is None else settle) * t.fs))


def _tick(progress) -> None:
    """One model evaluation done: ``progress(1)`` if the caller passed a progress callback (the CLI's bar)."""
    if progress is not None:
        progress(1)


def fit_level(t: Test, A: float = FIXED_A, bounds: dict | None = None, start: dict | None = None,
              settle: float | None = None, progress=None) -> LevelFit:
    """Bounded least-squares fit of c0, k0, x0, alpha, beta, gamma to one constant-current test;
    ``progress(1)`` is called after each model evaluation."""
    # scipy on first use: about 0.3 s to import, which most callers of this module never need
    from scipy.optimize import least_squares

    b = dict(TABLE1_BOUNDS, **(bounds or {}))
    lo = np.array([b[k][0] for k in LEVEL_PARAMS])
    hi = np.array([b[k][1] for k in LEVEL_PARAMS])
    # a start inside the box, scaled to the data: alpha from the force amplitude
    amp = 0.5 * float(np.ptp(t.force))
    guess = {"c0": 0.3, "k0": 1.0, "x0": 0.5, "alpha": min(max(amp / max(A / 3.0, 1e-6), 1.0), 70.0),
             "beta": 0.1, "gamma": 2.0}
    guess.update(start or {})
    p0 = np.clip(np.array([guess[k] for k in LEVEL_PARAMS]), lo + 1e-9, hi - 1e-9)
    k0 = _skip(t, settle)
    scale = float(np.std(t.force[k0:])) or 1.0

    def res(p):
        _tick(progress)
        d = dict(zip(LEVEL_PARAMS, p))
        return (_model(d, t.x, t.v, A=A)[k0:] - t.force[k0:]) / scale

    r = least_squares(res, p0, bounds=(lo, hi), x_scale=np.maximum(hi - lo, 1e-3) * 0.1, method="trf",
                      max_nfev=400)
    d = {k: float(v) for k, v in zip(LEVEL_PARAMS, r.x)}
    nr, r2, _ = quality(_model(d, t.x, t.v, A=A)[k0:], t.force[k0:])
    return LevelFit(t.name, t.current, d, nr, r2, float(r.cost), int(r.nfev), _stderr(r, scale),
                    [k for k, v, a, b_ in zip(LEVEL_PARAMS, r.x, lo, hi) if _on_bound(v, a, b_)])


def _on_bound(v: float, lo: float, hi: float) -> bool:
    """Whether a fitted value sits on its box's bound (within 1e-6 of the box's width)."""
    tol = 1e-6 * (hi - lo)
    return v <= lo + tol or v >= hi - tol


def _stderr(r, scale: float) -> dict[str, float]:
    """Standard errors of a least_squares result ``r`` of residuals divided by ``scale``, in the parameters'
    units: sqrt(diag((J^T J)^+) s^2), s^2 the residual variance (nan where a parameter is not determined)."""
    J = np.asarray(r.jac, float)
    m, n = J.shape
    if m <= n:
        return {k: float("nan") for k in LEVEL_PARAMS}
    s2 = 2.0 * float(r.cost) / (m - n)
    cov = np.linalg.pinv(J.T @ J) * s2
    return {k: float(np.sqrt(c)) if c > 0 else float("nan") for k, c in zip(LEVEL_PARAMS, np.diag(cov))}


def check_bounds(bounds: dict) -> dict:
    """``{name: (lo, hi)}`` for :data:`LEVEL_PARAMS`, checked: a known name, finite, lo < hi."""
    out = {}
    for k, v in bounds.items():
        if k not in LEVEL_PARAMS:
            raise IdentifyError(f"no bound for {k!r}: the fitted parameters are {', '.join(LEVEL_PARAMS)}")
        lo, hi = (float(x) for x in v)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise IdentifyError(f"the bounds of {k} must be finite with LO < HI, got {lo:g}:{hi:g}")
        out[k] = (lo, hi)
    return out


def _params_from(levels: list[LevelFit], A: float, name: str, current_max: float) -> BoucWenParams:
    I = np.array([lf.current for lf in levels])
    if len(set(np.round(I, 6))) < 3:
        raise IdentifyError(f"the quadratics c0(I) and alpha(I) need at least 3 current levels; got "
                            f"{len(set(np.round(I, 6)))} ({', '.join(f'{i:g} A' for i in sorted(set(I)))})")
    c0 = np.polyfit(I, [lf.params["c0"] for lf in levels], 2)[::-1]
    al = np.polyfit(I, [lf.params["alpha"] for lf in levels], 2)[::-1]
    med = {k: float(np.median([lf.params[k] for lf in levels])) for k in ("k0", "x0", "beta", "gamma")}
    return BoucWenParams(tuple(float(c) for c in c0), tuple(float(c) for c in al), med["k0"], med["x0"],
                         med["beta"], med["gamma"], 1.0, A, current_max=current_max, name=name)


def _joint(tests: list[Test], p: BoucWenParams, settle: float | None, progress=None) -> BoucWenParams:
    # scipy on first use: about 0.3 s to import, which most callers of this module never need
    from scipy.optimize import least_squares

    # the ten parameters: c0 polynomial (3), alpha polynomial (3), k0, x0, beta, gamma
    v0 = np.array([*p.c0_poly, *p.alpha_poly, p.k0, p.x0, p.beta, p.gamma])
    b = TABLE1_BOUNDS
    lo = np.array([-np.inf] * 6 + [b["k0"][0], b["x0"][0], b["beta"][0], b["gamma"][0]])
    hi = np.array([np.inf] * 6 + [b["k0"][1], b["x0"][1], b["beta"][1], b["gamma"][1]])
    v0 = np.clip(v0, lo + 1e-9, hi - 1e-9)
    scale = float(np.std(np.concatenate([t.force for t in tests]))) or 1.0

    def build(v):
        return p.with_(c0_poly=tuple(v[0:3]), alpha_poly=tuple(v[3:6]), k0=v[6], x0=v[7], beta=v[8], gamma=v[9])

    def res(v):
        _tick(progress)
        q = build(v)
        out = []
        for t in tests:
            k0 = _skip(t, settle)
            out.append((simulate_force(q, t.x, t.v, t.current)[0][k0:] - t.force[k0:]) / scale)
        return np.concatenate(out)

    r = least_squares(res, v0, bounds=(lo, hi), method="trf", x_scale=np.maximum(np.abs(v0), 1e-2), max_nfev=200)
    return build(r.x)


def identify(tests: list[Test], mode: str = "levels", A: float = FIXED_A, name: str = "identified",
             current_max: float | None = None, settle: float | None = None, progress=None,
             bounds: dict | None = None) -> Identification:
    """Fit every level, then Table 2's current dependence (``levels``) or everything at once (``joint``);
    ``progress(1)`` after each model evaluation; ``bounds`` ``{name: (lo, hi)}`` replace Table 1's search box
    for those parameters of the level fits (:func:`check_bounds`)."""
    if mode not in ("levels", "joint"):
        raise IdentifyError(f"unknown mode {mode!r} (levels or joint)")
    if not tests:
        raise IdentifyError("no tests given")
    if not (0.0 < A <= TABLE1_BOUNDS["A"][1]):
        raise IdentifyError(f"A must be in (0, {TABLE1_BOUNDS['A'][1]:g}], got {A:g}")
    bounds = check_bounds(bounds or {})
    levels = [fit_level(t, A=A, bounds=bounds, settle=settle, progress=progress) for t in tests]
    imax = current_max if current_max is not None else max(max(t.current for t in tests), 1e-3)
    p = _params_from(levels, A, name, imax)
    if mode == "joint":
        p = _joint(tests, p, settle, progress)
    q = []
    for t in tests:
        k0 = _skip(t, settle)
        nr, r2, nrr = quality(simulate_force(p, t.x, t.v, t.current)[0][k0:], t.force[k0:])
        q.append({"test": t.name, "current": t.current, "nrmse": nr, "r2": r2, "nrmse_range": nrr})
    return Identification(p, levels, q, mode)


def write_results(res: Identification, tests: list[Test], out: Path, source: str) -> list[Path]:
    """The damper preset (``damper.json``), the fit report (``fit.json``) and Fig. 4-style plots."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    preset = res.params.to_dict()
    preset["source"] = f"mrseat identify ({res.mode}, n = 1, A held at {res.params.A:g}) from {source}"
    written = [out / "damper.json", out / "fit.json", out / "fig4.png"]
    written[0].write_text(json.dumps(preset, indent=2) + "\n")
    report = {"mode": res.mode, "A_held": res.params.A,
              "levels": [{"test": lf.test, "current": lf.current, "params": lf.params, "stderr": lf.stderr,
                          "at_bound": lf.at_bound, "nrmse": lf.nrmse, "r2": lf.r2, "nfev": lf.nfev}
                         for lf in res.levels],
              "final": res.quality}
    written[1].write_text(json.dumps(report, indent=2) + "\n")
    # matplotlib only when a figure is drawn (about 0.5 s to import)
    import matplotlib

    matplotlib.use("Agg")
    # matplotlib only when a figure is drawn (about 0.5 s to import)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(11, 4.5))
    for t in tests:
        fm = simulate_force(res.params, t.x, t.v, t.current)[0]
        k0 = _skip(t, None)
        line, = ax[0].plot(t.x[k0:], t.force[k0:], ".", ms=1.5, alpha=0.5)
        ax[0].plot(t.x[k0:], fm[k0:], "-", color=line.get_color(), lw=1, label=f"{t.current:g} A")
        ax[1].plot(t.v[k0:], t.force[k0:], ".", ms=1.5, alpha=0.5, color=line.get_color())
        ax[1].plot(t.v[k0:], fm[k0:], "-", color=line.get_color(), lw=1)
    ax[0].set(xlabel="displacement [mm]", ylabel="force [N]", title="force vs displacement (dots: measured)")
    ax[1].set(xlabel="velocity [mm/s]", ylabel="force [N]", title="force vs velocity (lines: model)")
    ax[0].legend(fontsize=8)
    save_figure(fig, written[2])
    return written


# -- records with a varying command (voltage- or current-driven, with the driver's lag) --------------

@dataclass
class DrivenFit:
    """One model fitted to one record. ``fit`` / ``check``: NRMSE and R^2 on the fitted part and on the
    held-out end of the record (``check_fraction``), the model run over the whole record."""

    model: str
    params: object  # BoucWenParams or mrseat.models.spencer.SpencerParams
    fit: dict
    check: dict
    seconds: float
    nfev: int
    force: np.ndarray  # the model's force over the whole record [N]
    start: dict = field(default_factory=dict)  # quality of the start (Spencer: the published values)
    capped: bool = False  # the search stopped at its evaluation cap, not at convergence


def _parts(rec: Record, settle: float | None, check_fraction: float) -> tuple[slice, slice]:
    if not 0.0 <= check_fraction < 0.9:
        raise IdentifyError(f"check fraction must be in [0, 0.9), got {check_fraction}")
    n = len(rec.x)
    k0 = int(round((0.02 * n / rec.fs if settle is None else settle) * rec.fs))
    k1 = int(round(n * (1.0 - check_fraction)))
    if k1 - k0 < MIN_SAMPLES:
        raise IdentifyError(f"{rec.name}: {k1 - k0} samples left to fit after the settle time; need {MIN_SAMPLES}")
    return slice(k0, k1), slice(k1, n)


def _q(fm, f, part: slice) -> dict:
    if part.stop is None or part.stop - (part.start or 0) < 2:
        return {}
    nr, r2, nrr = quality(fm[part], f[part])
    return {"nrmse": nr, "r2": r2, "nrmse_range": nrr, "rmse_N": float(np.sqrt(np.mean((fm[part] - f[part]) ** 2)))}


def _bw_design(rec: Record, beta: float, gamma: float, eta: float, A: float) -> np.ndarray:
    u, z = bouc_wen_states(np.ascontiguousarray(rec.x), np.ascontiguousarray(rec.cmd), 1.0 / rec.fs, eta, beta,
                           gamma, A)
    v = rec.v
    return np.column_stack([v, u * v, u * u * v, z, u * z, u * u * z, rec.x, np.ones_like(v)])


#: the coil and current driver's first-order lag a fit may report without a warning [s] (DOMAIN.md section 4:
#: typically 5-30 ms); beyond it the record's command is more likely late, filtered or not the coil's current
LAG_PLAUSIBLE = 0.030


def lag_warning(p: BoucWenParams) -> str | None:
    """What to tell the user about a driven fit's driver lag ``p.tau`` [s]: None when it is plausible."""
    if p.tau <= LAG_PLAUSIBLE:
        return None
    return (f"the fitted driver lag is {1e3 * p.tau:.0f} ms, above the {1e3 * LAG_PLAUSIBLE:.0f} ms an MR coil and "
            "its current driver take: check that the command column is the coil's current and in time with the "
            "force (a late or filtered command shows up as lag)")


def fit_bouc_wen_driven(rec: Record, A: float = FIXED_A, settle: float | None = None, check_fraction: float = 0.3,
                        name: str = "identified", progress=None) -> DrivenFit:
    """The paper's Bouc-Wen (n = 1, A held) with c0, alpha quadratic in the lagged command u, u' = -eta (u - cmd).

    Given (beta, gamma, eta) the force is linear in the other eight coefficients (c0 and alpha
    polynomials, k0, the offset -k0 x0), so those come from a linear least-squares solve inside the
    residual (variable projection; k0 is left free, so a negative value says what the data say) and ``least_squares`` searches only beta, gamma, eta, from a few
    starts; the best is kept.
    """

    # scipy on first use: about 0.3 s to import, which most callers of this module never need
    from scipy.optimize import least_squares

    if not (0.0 < A <= TABLE1_BOUNDS["A"][1]):
        raise IdentifyError(f"A must be in (0, {TABLE1_BOUNDS['A'][1]:g}], got {A:g}")
    t0 = time.perf_counter()
    fit, check = _parts(rec, settle, check_fraction)
    f = rec.force
    scale = float(np.std(f[fit])) or 1.0
    nfev = 0

    def solve(th):
        M = _bw_design(rec, th[0], th[1], th[2], A)
        coef, *_ = np.linalg.lstsq(M[fit], f[fit], rcond=None)
        return M, coef

    def res(th):
        _tick(progress)
        M, coef = solve(th)
        return (M[fit] @ coef - f[fit]) / scale

    lo, hi = np.array([1e-4, 1e-4, 1.0]), np.array([50.0, 50.0, 5000.0])
    best = None
    for g0 in (0.3, 1.0, 3.0):
        for eta0 in (50.0, 300.0):
            r = least_squares(res, np.array([0.3 * g0, g0, eta0]), bounds=(lo, hi), x_scale=np.array([g0, g0, eta0]),
                              method="trf", max_nfev=60)
            nfev += r.nfev
            if best is None or r.cost < best.cost:
                best = r
    M, coef = solve(best.x)
    beta, gamma, eta = (float(v) for v in best.x)
    k0 = float(coef[6])
    x0 = -float(coef[7]) / k0 if abs(k0) > 1e-9 else 0.0
    p = BoucWenParams(tuple(float(c) for c in coef[0:3]), tuple(float(c) for c in coef[3:6]), k0, x0, beta, gamma,
                      1.0, A, current_max=float(max(np.max(rec.cmd), 1e-3)), tau=1.0 / eta, name=name)
    fm = simulate_driven(p, rec)  # the preset's own forward model (equals M @ coef up to rounding)
    return DrivenFit("bouc-wen", p, _q(fm, f, fit), _q(fm, f, check), time.perf_counter() - t0, nfev, fm)


def simulate_driven(p: BoucWenParams, rec: Record) -> np.ndarray:
    """The paper model's force along a record, the command lagged by tau (compiled recursion)."""

    eta = 1.0 / p.tau if p.tau > 0 else 0.0
    return bouc_wen_force(np.ascontiguousarray(rec.x), np.ascontiguousarray(rec.v), np.ascontiguousarray(rec.cmd),
                          1.0 / rec.fs, eta, np.array(p.c0_poly), np.array(p.alpha_poly), p.k0, p.x0, p.beta,
                          p.gamma, p.A)


SPENCER_FREE = ("alpha_a", "alpha_b", "c0a", "c0b", "c1a", "c1b", "k0", "k1", "x0", "gamma", "beta", "eta")


def fit_spencer(rec: Record, start=None, settle: float | None = None, check_fraction: float = 0.3,
                max_nfev: int = 100, max_step: float = 1.0, progress=None) -> DrivenFit:
    """Spencer et al. (1997), all parameters but A and n (held, as alpha and A trade off exactly as in
    the paper's model), from ``start`` (default: their published values) by bounded least squares.

    The fit integrates with RK4 sub-steps of at most ``max_step`` (z-rate x step, 1.0: within 0.4 % of
    the force range of 0.5 on the Dyke record) for speed; the reported quality uses 0.5."""

    # scipy on first use: about 0.3 s to import, which most callers of this module never need
    from scipy.optimize import least_squares

    t0 = time.perf_counter()
    p0 = start or spencer.SPENCER_1997
    fit, check = _parts(rec, settle, check_fraction)
    idx = [spencer.NAMES.index(k) for k in SPENCER_FREE]
    base = p0.vector()
    f = rec.force
    scale = float(np.std(f[fit])) or 1.0
    lo = np.array([-1e3 if k == "x0" else (1.0 if k == "eta" else 0.0) for k in SPENCER_FREE])
    hi = np.array([1e4 if k == "eta" else 1e5 for k in SPENCER_FREE])
    v0 = np.clip(base[idx], lo + 1e-9, hi - 1e-9)
    end = fit.stop

    def full(v):
        w = base.copy()
        w[idx] = v
        return w

    last: dict = {}

    def sim(v):
        _tick(progress)
        w = full(v)
        fm = spencer.simulate(spencer.SpencerParams.from_vector(w), rec.x[:end], rec.v[:end], rec.cmd[:end], rec.fs,
                              max_step=max_step)
        return (fm[fit] - f[fit]) / scale

    def res(v):
        r_ = sim(v)
        last["v"], last["r"] = v.copy(), r_  # least_squares asks for the Jacobian at the point it just evaluated
        return r_

    def jac(v):
        """Forward differences (scipy's 2-point step, kept inside the bounds), the columns on threads:
        the compiled recursion releases the GIL, so each core runs one simulation at a time."""

        h = np.sqrt(np.finfo(float).eps) * np.maximum(1.0, np.abs(v))
        h = np.where(v + h > hi, -h, h)
        cols = [v + np.eye(len(v))[i] * h[i] for i in range(len(v))]
        known = "v" in last and np.array_equal(last["v"], v)
        with ThreadPoolExecutor(max_workers=max(1, min(len(cols), os.cpu_count() or 1))) as ex:
            rs = list(ex.map(sim, cols if known else [v, *cols]))
        r0 = last["r"] if known else rs.pop(0)
        return np.column_stack([(ri - r0) / hi_ for ri, hi_ in zip(rs, h)])

    r = least_squares(res, v0, jac=jac, bounds=(lo, hi), x_scale=np.maximum(np.abs(v0), 1e-2), method="trf",
                      max_nfev=max_nfev)
    p = spencer.SpencerParams.from_vector(full(r.x))
    fm = spencer.simulate(p, rec.x, rec.v, rec.cmd, rec.fs)
    f0 = spencer.simulate(p0, rec.x, rec.v, rec.cmd, rec.fs)
    return DrivenFit("spencer", p, _q(fm, f, fit), _q(fm, f, check), time.perf_counter() - t0, int(r.nfev), fm,
                     start={"fit": _q(f0, f, fit), "check": _q(f0, f, check)}, capped=r.status == 0)


def write_driven(rec: Record, fits: list[DrivenFit], out: Path, source: str, command_unit: str = "A") -> list[Path]:
    """damper.json (the paper model, usable by the plant), spencer.json, fit.json and fig4.png.

    ``command_unit`` is the record's command: ``A`` (a coil current) or ``V`` (the driver's voltage). A
    voltage-driven fit is labelled so (its "current" entries in V, ``command: voltage``), and the plant
    refuses it as a damper (:meth:`mrseat.models.bouc_wen.BoucWenParams.preset`): it takes a current."""
    if command_unit not in ("A", "V"):
        raise IdentifyError(f"the command unit is A or V, got {command_unit!r}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    report = {"record": rec.name, "source": source, "fs": rec.fs, "samples": len(rec.x), "models": {}}
    for ft in fits:
        if ft.model == "bouc-wen":
            d = ft.params.to_dict()
            d["source"] = (f"mrseat identify (driven, n = 1, A held at {ft.params.A:g}; the 'current' is the "
                           f"record's command, lag tau = 1/eta) from {source}")
            path = out / "damper.json"
        else:
            d = ft.params.to_dict(command_unit)
            d["source"] = f"mrseat identify (driven, Spencer et al. 1997, A and n held) from {source}"
            path = out / "spencer.json"
        if command_unit == "V" and ft.model == "bouc-wen":
            d["command"] = "voltage"
            d.setdefault("units", {})["current"] = "V"
            if isinstance(d.get("driver", {}).get("current_max"), dict):
                d["driver"]["current_max"]["unit"] = "V"
        path.write_text(json.dumps(d, indent=2) + "\n")
        written.append(path)
        report["models"][ft.model] = {"fit": ft.fit, "check": ft.check, "seconds": ft.seconds, "nfev": ft.nfev,
                                      "stopped": "at the evaluation cap" if ft.capped else "converged"}
        if ft.start:
            report["models"][ft.model]["start"] = ft.start
    if len(fits) > 1:
        better = min(fits, key=lambda ft: ft.check.get("nrmse", ft.fit["nrmse"]))
        report["better_on_check"] = better.model
    (out / "fit.json").write_text(json.dumps(report, indent=2) + "\n")
    written.append(out / "fit.json")
    _plot_driven(rec, fits, out / "fig4.png")
    written.append(out / "fig4.png")
    return written


def _plot_driven(rec: Record, fits: list[DrivenFit], path: Path) -> None:
    """``fig4.png`` at ``path``: one second of the record's held-out part against each fit's force, in time and
    as force-displacement and force-velocity loops (the paper's Fig. 4)."""
    # matplotlib only when a figure is drawn (about 0.5 s to import)
    import matplotlib

    matplotlib.use("Agg")
    # matplotlib only when a figure is drawn (about 0.5 s to import)
    import matplotlib.pyplot as plt

    n = len(rec.x)
    lo = int(n * 0.85)
    w = slice(lo, min(n, lo + int(1.0 * rec.fs)))  # one second of the held-out part
    t = np.arange(n)[w] / rec.fs
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.5))
    ax[0].plot(t, rec.force[w], "k.", ms=1.5, label="measured")
    ax[1].plot(rec.x[w], rec.force[w], "k.", ms=1.5)
    ax[2].plot(rec.v[w], rec.force[w], "k.", ms=1.5)
    for ft in fits:
        lab = f"{ft.model} (check NRMSE {ft.check.get('nrmse', float('nan')):.3f})"
        ax[0].plot(t, ft.force[w], "-", lw=1, label=lab)
        ax[1].plot(rec.x[w], ft.force[w], "-", lw=0.8)
        ax[2].plot(rec.v[w], ft.force[w], "-", lw=0.8)
    ax[0].set(xlabel="time [s]", ylabel="force [N]", title="force, 1 s of the held-out part")
    ax[1].set(xlabel="displacement [mm]", ylabel="force [N]", title="force vs displacement")
    ax[2].set(xlabel="velocity [mm/s]", ylabel="force [N]", title="force vs velocity")
    ax[0].legend(fontsize=8)
    save_figure(fig, path)


# -- scoring a preset on a record (``mrseat identify evaluate``) -------------------------------------

@dataclass
class Evaluation:
    """One damper preset run along one record. ``quality``: NRMSE, R^2, range NRMSE and rms error [N]
    over the record after the settle time (:func:`quality`); ``force``: the model's force [N]."""

    preset: str  # as the user named it
    model: str  # "bouc-wen" or "spencer"
    name: str
    command_unit: str  # "A" or "V"
    force: np.ndarray
    quality: dict


def load_model(name_or_path) -> tuple[str, object, str, str]:
    """``(model, params, command unit, name)`` of a damper preset of either model.

    A path is read by its ``format`` tag (``mrseat-damper/1``: the paper's Bouc-Wen; ``mrseat-spencer/1``:
    Spencer et al. 1997); a name is a shipped preset: ``spencer-NAME`` for ``spencer_NAME.json``
    (``spencer-1997``, the published values), any other name a Bouc-Wen damper (``table2``)."""

    path = Path(name_or_path)
    text = str(name_or_path)
    if path.suffix == ".json" or path.exists():
        data = None
        if path.is_file():
            try:
                data = json.loads(path.read_text())
            except (json.JSONDecodeError, UnicodeDecodeError):
                data = None  # the loader below names what is wrong with it
        if isinstance(data, dict) and data.get("format") == spencer.FORMAT:
            p, unit = spencer.load(path)
            return "spencer", p, unit, path.stem
        p = BoucWenParams.preset(path, voltage_ok=True)  # checks the file (format, model, parameters)
        return "bouc-wen", p, bouc_wen.command_unit(data), p.name
    if text.startswith("spencer-"):
        p, unit = spencer.load(text[len("spencer-"):])
        return "spencer", p, unit, text
    data = presets.load("damper", text, bouc_wen.DAMPER_FORMAT)
    return "bouc-wen", BoucWenParams.preset(text, voltage_ok=True), bouc_wen.command_unit(data), text


def evaluate(rec: Record, preset, command_unit: str = "A", settle: float | None = None) -> Evaluation:
    """Run a damper preset (:func:`load_model`) along a record's displacement, velocity and command and
    score its force against the measured one, after ``settle`` seconds (default: the first 2 %, for the
    model's hysteresis state to forget its start at z = 0).

    The preset must take the record's command (``command_unit``, A or V): a model identified against
    the driver's voltage, scored on a current, would mean nothing and is refused."""

    if command_unit not in ("A", "V"):
        raise IdentifyError(f"the command unit is A or V, got {command_unit!r}")
    model, p, unit, name = load_model(preset)
    if unit != command_unit:
        what = {"A": "a coil current (A)", "V": "the driver's voltage (V)"}
        raise IdentifyError(f"{preset}: identified against {what[unit]}, but the record's command is "
                            f"{what[command_unit]} (--command-unit {command_unit})")
    if model == "bouc-wen":
        f = simulate_driven(p, rec)
    else:
        f = spencer.simulate(p, rec.x, rec.v, rec.cmd, rec.fs)
    n = len(rec.x)
    k0 = int(round((0.02 * n / rec.fs if settle is None else settle) * rec.fs))
    if n - k0 < MIN_SAMPLES:
        raise IdentifyError(f"{rec.name}: {max(n - k0, 0)} samples left after the settle time; need {MIN_SAMPLES}")
    return Evaluation(str(preset), model, name, unit, f, _q(f, rec.force, slice(k0, n)))


def unique_labels(evals: list["Evaluation"]) -> list[str]:
    """Each evaluation's name, made unique where two presets share one (both "identified"): the preset's file
    name is added, then a number."""
    names = [e.name for e in evals]
    out = [n if names.count(n) == 1 else f"{n} ({Path(str(e.preset)).name})" for n, e in zip(names, evals)]
    seen: dict[str, int] = {}
    for k, lab in enumerate(out):
        if out.count(lab) > 1:
            seen[lab] = seen.get(lab, 0) + 1
            out[k] = f"{lab} #{seen[lab]}"
    return out


def write_evaluation(rec: Record, evals: list[Evaluation], out: Path, source: str) -> list[Path]:
    """``evaluate.json`` (the scores), ``evaluate.csv`` (time, measured and each model's force, N) and
    ``evaluate.png`` (measured against predicted: 1 s of force in time, the force-displacement and
    force-velocity loops, and every sample's predicted against measured force) in ``out``."""
    out = Path(out)
    report = {"record": rec.name, "source": source, "fs": rec.fs, "samples": len(rec.x),
              "presets": [{"preset": e.preset, "model": e.model, "name": e.name, "command_unit": e.command_unit,
                           **e.quality} for e in evals]}
    (out / "evaluate.json").write_text(json.dumps(report, indent=2) + "\n")
    t = rec.t0 + np.arange(len(rec.x)) / rec.fs  # the record's own time, a window's included
    cols = np.column_stack([t, rec.x, rec.v, rec.cmd, rec.force] + [e.force for e in evals])
    head = ["t [s]", "x [mm]", "v [mm/s]", f"command [{evals[0].command_unit}]", "force measured [N]"]
    labels = unique_labels(evals)
    head += [f"force {lab} [N]" for lab in labels]
    np.savetxt(out / "evaluate.csv", cols, delimiter=",", fmt="%.6g", header=",".join(head), comments="")
    _plot_evaluation(rec, evals, labels, t, out / "evaluate.png")
    return [out / "evaluate.json", out / "evaluate.csv", out / "evaluate.png"]


def _plot_evaluation(rec: Record, evals: list[Evaluation], labels: list[str], t: np.ndarray, path: Path) -> None:
    """``evaluate.png`` at ``path``: the record ``rec`` (time ``t`` [s]) against each model's force (``evals``,
    named ``labels``), as :func:`write_evaluation` says."""
    import matplotlib  # here, not at the top: a second to import, needed only when the plot is written

    matplotlib.use("Agg")
    # matplotlib only when a figure is drawn (about 0.5 s to import)
    import matplotlib.pyplot as plt

    n = len(rec.x)
    lo = max(0, n // 2 - int(0.5 * rec.fs))
    w = slice(lo, min(n, lo + int(1.0 * rec.fs)))
    fig, ax = plt.subplots(2, 2, figsize=(12, 8.5))
    ax[0, 0].plot(t[w], rec.force[w], "k.", ms=1.5, label="measured")
    ax[1, 0].plot(rec.x[w], rec.force[w], "k.", ms=1.5)
    ax[1, 1].plot(rec.v[w], rec.force[w], "k.", ms=1.5)
    step = max(1, n // 20000)
    fmin, fmax = float(np.min(rec.force)), float(np.max(rec.force))
    ax[0, 1].plot([fmin, fmax], [fmin, fmax], "k-", lw=0.8, label="predicted = measured")
    for e, name in zip(evals, labels):
        lab = f"{name} ({e.model}): NRMSE {e.quality['nrmse']:.3f}, R² {e.quality['r2']:.3f}"
        ax[0, 0].plot(t[w], e.force[w], "-", lw=1, label=lab)
        ax[1, 0].plot(rec.x[w], e.force[w], "-", lw=0.8)
        ax[1, 1].plot(rec.v[w], e.force[w], "-", lw=0.8)
        ax[0, 1].plot(rec.force[::step], e.force[::step], ".", ms=1, alpha=0.4, label=e.name)
    ax[0, 0].set(xlabel="time [s]", ylabel="force [N]", title=f"force, 1 s from t = {t[lo]:.2f} s")
    ax[0, 1].set(xlabel="measured force [N]", ylabel="predicted force [N]", 
               title=f"predicted against measured (every {step}. sample)")
    ax[1, 0].set(xlabel="displacement [mm]", ylabel="force [N]", title="force-displacement, the same 1 s")
    ax[1, 1].set(xlabel="velocity [mm/s]", ylabel="force [N]", title="force-velocity, the same 1 s")
    ax[0, 0].legend(fontsize=8)
    ax[0, 1].legend(fontsize=8, markerscale=8)
    for a in ax.flat:
        a.grid(True, alpha=0.3)
    fig.suptitle(f"{rec.name}: measured against predicted damper force")
    save_figure(fig, path)
