"""Bouc-Wen identification from test-rig data (paper Sect. 2, Tables 1-2, Eq. 1, Fig. 4).

A test is one record at a constant coil current: displacement x [mm], velocity v [mm/s], current
I [A] and force F [N]. :func:`fit_level` fits, by bounded nonlinear least squares
(``scipy.optimize.least_squares``, trust-region reflective, Table 1's ranges as bounds),

    F = c0 v + k0 (x - x0) + alpha z,   dz/dx = A - (gamma sgn(v z) + beta) |z|   (n = 1)

to one test; :func:`identify` fits every level, then the current dependence of c0 and alpha as
quadratics (Table 2's form, ``numpy.polyfit``) and the shared beta, gamma, k0, x0 as medians over
the levels (``mode="levels"``), or refines all of them jointly over every test from that start
(``mode="joint"``). The result is a :class:`mrseat.bouc_wen.BoucWenParams`, written as a damper preset
file that the plant, the ANFIS data generator and the firmware's limiter and inverse read.

Assumptions, stated because they change what a fit means:

- n = 1 (Table 2's value; the hysteresis update is then exact, :mod:`mrseat.bouc_wen`).
- alpha and A are **not separately identifiable** for n = 1: z = A w(x; beta, gamma) is linear in A,
  so only the product alpha A reaches the force. A is held at a given value (default Table 2's
  55.237) and alpha carries the product; a fit that also freed A would wander along that valley.
- The first sample's hysteresis state is z = 0; the first ``settle`` seconds (default: the first
  10 % of each test) are left out of the residual so that state has been forgotten.
- Quality per test: NRMSE = rms(F_model - F) / (max F - min F) and R^2 = 1 - SSE / SST.
"""
from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .bouc_wen import BoucWenParams, simulate_force

# Table 1: parameter ranges (the identification's default bounds); units mm, N, s.
TABLE1_BOUNDS = {"c0": (0.1, 0.6), "beta": (0.0001, 1.0), "gamma": (0.0001, 5.0), "k0": (0.0, 5.0),
                 "x0": (0.0, 5.0), "A": (0.0, 100.0), "alpha": (0.0, 80.0)}
LEVEL_PARAMS = ("c0", "k0", "x0", "alpha", "beta", "gamma")
MIN_SAMPLES = 200


class IdentifyError(ValueError):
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
class LevelFit:
    test: str
    current: float
    params: dict[str, float]
    nrmse: float
    r2: float
    cost: float
    nfev: int


@dataclass
class Identification:
    params: BoucWenParams
    levels: list[LevelFit]
    quality: list[dict] = field(default_factory=list)  # per test with the final model
    mode: str = "levels"


def _floats(path, rows, cols):
    out = []
    for lineno, r in rows:
        try:
            out.append([float(r[c]) for c in cols])
        except (ValueError, IndexError):
            raise IdentifyError(f"{path}:{lineno}: non-numeric or short row") from None
        if not all(math.isfinite(v) for v in out[-1]):
            raise IdentifyError(f"{path}:{lineno}: a value is not finite")
    return np.array(out)


def read_csv(path, x_col="x", v_col="v", i_col="current", f_col="force", t_col: str | None = "t",
             x_scale=1.0, v_scale=1.0, i_scale=1.0, f_scale=1.0, fs: float | None = None,
             level_tol: float = 1e-3) -> list[Test]:
    """Tests from one CSV: columns by name, each scaled to mm, mm/s, A, N.

    A file may hold several constant-current levels one after the other: it is split where the
    current changes by more than ``level_tol`` A. The rate comes from ``fs``, else from the time
    column ``t_col``. Raises IdentifyError with the file and line on a missing column, a
    non-numeric row or fewer than MIN_SAMPLES samples in a level.
    """
    path = Path(path)
    try:
        with open(path, newline="") as fh:
            rows = list(csv.reader(fh))
    except OSError as e:
        raise IdentifyError(f"cannot read {path}: {e.strerror}") from None
    if not rows:
        raise IdentifyError(f"{path}: empty file")
    header = [h.strip() for h in rows[0]]
    need = [x_col, v_col, i_col, f_col] + ([t_col] if fs is None else [])
    for c in need:
        if c is None or c not in header:
            raise IdentifyError(f"{path}: no column {c!r} (columns: {', '.join(h for h in header if h)})"
                                + ("; give --fs or a time column" if c == t_col else ""))
    body = [(i + 2, r) for i, r in enumerate(rows[1:]) if any(c.strip() for c in r)]
    a = _floats(path, body, [header.index(c) for c in need])
    if len(a) < MIN_SAMPLES:
        raise IdentifyError(f"{path}: only {len(a)} samples; need at least {MIN_SAMPLES}")
    if fs is None:
        dt = np.diff(a[:, 4])
        if np.any(dt <= 0):
            raise IdentifyError(f"{path}: the time column {t_col!r} does not increase")
        fs = 1.0 / float(np.median(dt))
    x, v, cur, f = a[:, 0] * x_scale, a[:, 1] * v_scale, a[:, 2] * i_scale, a[:, 3] * f_scale
    cuts = [0] + [k for k in range(1, len(cur)) if abs(cur[k] - cur[k - 1]) > level_tol] + [len(cur)]
    tests = []
    for j, (lo, hi) in enumerate(zip(cuts[:-1], cuts[1:])):
        if hi - lo < MIN_SAMPLES:
            raise IdentifyError(f"{path}: the level starting on line {lo + 2} has only {hi - lo} samples; "
                                f"need at least {MIN_SAMPLES} at a constant current")
        name = path.stem if len(cuts) == 2 else f"{path.stem}#{j + 1}"
        tests.append(Test(name, x[lo:hi], v[lo:hi], float(np.median(cur[lo:hi])), f[lo:hi], fs))
    return tests


def _model(p: dict, x, v, current_a=None, A: float = 55.237):
    bw = BoucWenParams((p["c0"], 0.0, 0.0), (p["alpha"], 0.0, 0.0), p["k0"], p["x0"], p["beta"], p["gamma"],
                       1.0, A)
    return simulate_force(bw, x, v, 0.0)[0]


def quality(f_model, f_meas) -> tuple[float, float]:
    """NRMSE (rms error over the measured range) and R^2."""
    e = f_model - f_meas
    rng = float(np.ptp(f_meas)) or 1.0
    sst = float(np.sum((f_meas - f_meas.mean()) ** 2)) or 1.0
    return float(np.sqrt(np.mean(e ** 2)) / rng), float(1.0 - np.sum(e ** 2) / sst)


def _skip(t: Test, settle: float | None) -> int:
    return int(round((0.1 * len(t.x) / t.fs if settle is None else settle) * t.fs))


def fit_level(t: Test, A: float = 55.237, bounds: dict | None = None, start: dict | None = None,
              settle: float | None = None) -> LevelFit:
    """Bounded least-squares fit of c0, k0, x0, alpha, beta, gamma to one constant-current test."""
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
        d = dict(zip(LEVEL_PARAMS, p))
        return (_model(d, t.x, t.v, A=A)[k0:] - t.force[k0:]) / scale

    r = least_squares(res, p0, bounds=(lo, hi), x_scale=np.maximum(hi - lo, 1e-3) * 0.1, method="trf",
                      max_nfev=400)
    d = {k: float(v) for k, v in zip(LEVEL_PARAMS, r.x)}
    nr, r2 = quality(_model(d, t.x, t.v, A=A)[k0:], t.force[k0:])
    return LevelFit(t.name, t.current, d, nr, r2, float(r.cost), int(r.nfev))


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


def _joint(tests: list[Test], p: BoucWenParams, settle: float | None) -> BoucWenParams:
    from scipy.optimize import least_squares

    names = ["c0_0", "c0_1", "c0_2", "al_0", "al_1", "al_2", "k0", "x0", "beta", "gamma"]
    v0 = np.array([*p.c0_poly, *p.alpha_poly, p.k0, p.x0, p.beta, p.gamma])
    b = TABLE1_BOUNDS
    lo = np.array([-np.inf] * 6 + [b["k0"][0], b["x0"][0], b["beta"][0], b["gamma"][0]])
    hi = np.array([np.inf] * 6 + [b["k0"][1], b["x0"][1], b["beta"][1], b["gamma"][1]])
    v0 = np.clip(v0, lo + 1e-9, hi - 1e-9)
    scale = float(np.std(np.concatenate([t.force for t in tests]))) or 1.0

    def build(v):
        return p.with_(c0_poly=tuple(v[0:3]), alpha_poly=tuple(v[3:6]), k0=v[6], x0=v[7], beta=v[8], gamma=v[9])

    def res(v):
        q = build(v)
        out = []
        for t in tests:
            k0 = _skip(t, settle)
            out.append((simulate_force(q, t.x, t.v, t.current)[0][k0:] - t.force[k0:]) / scale)
        return np.concatenate(out)

    r = least_squares(res, v0, bounds=(lo, hi), method="trf", x_scale=np.maximum(np.abs(v0), 1e-2), max_nfev=200)
    assert len(names) == len(r.x)
    return build(r.x)


def identify(tests: list[Test], mode: str = "levels", A: float = 55.237, name: str = "identified",
             current_max: float | None = None, settle: float | None = None) -> Identification:
    """Fit every level, then Table 2's current dependence (``levels``) or everything at once (``joint``)."""
    if mode not in ("levels", "joint"):
        raise IdentifyError(f"unknown mode {mode!r} (levels or joint)")
    if not tests:
        raise IdentifyError("no tests given")
    if not (0.0 < A <= TABLE1_BOUNDS["A"][1]):
        raise IdentifyError(f"A must be in (0, {TABLE1_BOUNDS['A'][1]:g}], got {A:g}")
    levels = [fit_level(t, A=A, settle=settle) for t in tests]
    imax = current_max if current_max is not None else max(max(t.current for t in tests), 1e-3)
    p = _params_from(levels, A, name, imax)
    if mode == "joint":
        p = _joint(tests, p, settle)
    q = []
    for t in tests:
        k0 = _skip(t, settle)
        nr, r2 = quality(simulate_force(p, t.x, t.v, t.current)[0][k0:], t.force[k0:])
        q.append({"test": t.name, "current": t.current, "nrmse": nr, "r2": r2})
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
              "levels": [{"test": lf.test, "current": lf.current, "params": lf.params, "nrmse": lf.nrmse,
                          "r2": lf.r2, "nfev": lf.nfev} for lf in res.levels],
              "final": res.quality}
    written[1].write_text(json.dumps(report, indent=2) + "\n")
    import matplotlib

    matplotlib.use("Agg")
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
    fig.tight_layout()
    fig.savefig(written[2], dpi=110)
    plt.close(fig)
    return written
