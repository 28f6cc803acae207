"""Training the loop inverse (:mod:`mrseat.anfis.inverse`) on the states the loop visits (issue 17).

**Data that covers the loop, with the exact inverse as the teacher** (DAgger, Ross et al. 2011): round 0
runs the chain with the analytic inverse on the study's cases (tuning seeds) and records every interior
sample: its inputs at the true state, labelled with the exact current (:func:`mrseat.models.plant.
current_for_force` at the true state: what the damper really needed), and the inputs the controller saw
(measured sensors, observed hysteresis); each next round runs the chain with the network just trained,
records the states *it* visits, labels them the same way, adds them and retrains. The network is trained
on the true-state inputs (a clean regression, as the paper's data sets are) and runs in the loop on the
measured ones, as the analytic inverse does. The report says how much of the loop's states the training
covers (:func:`coverage`), the **checking force error** in the paper's Fig. 7 flow on those states
(teacher current -> the damper's force at the true state -> network -> force again, against the first)
and the **in-loop force error** with the measured inputs beside the analytic inverse's (what sensor and
observer errors cost any inverse that sees only the measured state).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..actuator.command import Command
from ..anfis.inverse import INPUT_KINDS, LOOP_INPUTS, STATE_INPUTS, LoopInverse, end_current, loop_inputs
from ..anfis.model import ANFIS
from ..controllers import make
from ..errors import InputError
from ..models.bouc_wen import BoucWenParams
from ..models.plant import current_for_force
from ..simulate import run_closed_loop
from .train import train

#: the share of a run's samples the data keeps at most (every k-th interior sample)
MAX_SAMPLES_PER_RUN = 40000


@dataclass
class LoopData:
    """Per visited interior state: the inputs as the controller saw them U (N, n), the same inputs at the
    true state Ut (N, n), the state inputs (v, zeta, f_m) at the true state T (N, 3) (for forces), the
    teacher's current y (N,) and the DAgger round."""

    U: np.ndarray
    Ut: np.ndarray
    T: np.ndarray
    y: np.ndarray
    round: np.ndarray
    meta: dict = field(default_factory=dict)

    def __add__(self, other: "LoopData") -> "LoopData":
        return LoopData(*(np.concatenate([getattr(self, k), getattr(other, k)]) for k in ("U", "Ut", "T", "y", "round")),
                        {**self.meta, **other.meta})

    def take(self, idx) -> "LoopData":
        """The samples at ``idx`` (an index array, mask or slice)."""
        return LoopData(self.U[idx], self.Ut[idx], self.T[idx], self.y[idx], self.round[idx], self.meta)

    def save(self, path) -> None:
        """Write the data to an ``.npz`` file."""
        np.savez(path, U=self.U, Ut=self.Ut, T=self.T, y=self.y, round=self.round)


class _Recorder:
    """Records interior calls: the loop inputs and the exact current at the true state."""

    def __init__(self, p: BoucWenParams, every: int, kind: str):
        self.p, self.every, self.k = p, max(1, every), 0
        self.U, self.Ut, self.T, self.y = [], [], [], []
        self.kind = kind

    def __call__(self, u, f_desired, s):
        self.k += 1
        if self.k % self.every:
            return
        p = self.p
        xt, vt = s.zs - s.z0, s.vs - s.v0
        self.U.append(u)
        self.Ut.append(loop_inputs(p, xt, vt, s.hyst_z / p.z_sat, f_desired, self.kind))
        self.T.append(loop_inputs(p, xt, vt, s.hyst_z / p.z_sat, f_desired, "state"))
        self.y.append(current_for_force(p, f_desired, 1000.0 * xt, 1000.0 * vt, s.hyst_z))


class _AnalyticRecorded:
    """The analytic inverse, recording the interior calls as :class:`LoopInverse` would (DAgger round 0)."""

    name = "analytic"
    uses_truth = False

    def __init__(self, damper, recorder, kind):
        self.p, self.recorder, self.kind = damper, recorder, kind

    def command(self, f_desired, s, z_hat):
        i = current_for_force(self.p, f_desired, 1000.0 * s.x_rel, 1000.0 * s.v_rel, z_hat)
        if end_current(self.p, s.x_rel, s.v_rel, z_hat, f_desired) is None:
            self.recorder(loop_inputs(self.p, s.x_rel, s.v_rel, z_hat / self.p.z_sat, f_desired, self.kind),
                          f_desired, s)
        return Command(i)


def collect(cases, law: str, model: ANFIS | None, seeds, round_no: int = 0, every: int | None = None,
            kind: str = "envelope") -> LoopData:
    """Run ``law``'s chain on every case and seed with the analytic inverse (``model`` None) or the network,
    and return the interior samples it visited (inputs of ``kind``) with the teacher's labels."""

    Us, Uts, Ts, ys = [], [], [], []
    for sc in cases:
        p = sc.damper_params()
        n = int(sc.run_duration * sc.fs)
        for seed in seeds:
            rec = _Recorder(p, every or max(1, n // MAX_SAMPLES_PER_RUN), kind)
            ctrl = make(law)
            ctrl.inverse_factory = ((lambda d, _r=rec: _AnalyticRecorded(d, _r, kind)) if model is None
                                    else (lambda d, _r=rec: LoopInverse(d, model, _r)))
            run_closed_loop(sc, ctrl, seed)
            Us += rec.U
            Uts += rec.Ut
            Ts += rec.T
            ys += rec.y
    n_in = len(INPUT_KINDS[kind])
    return LoopData(np.array(Us, float).reshape(-1, n_in), np.array(Uts, float).reshape(-1, n_in),
                    np.array(Ts, float).reshape(-1, 3), np.array(ys, float), np.full(len(ys), round_no))


def coverage(train: LoopData, visited: LoopData) -> dict:
    """How much of the visited loop states lies inside the training data's range, per input and jointly,
    and how much of it the training's occupied cells cover (a 10-bins-per-input histogram)."""
    lo, hi = train.U.min(0), train.U.max(0)
    n = train.U.shape[1]
    names = LOOP_INPUTS if n == 2 else STATE_INPUTS
    inside = (visited.U >= lo) & (visited.U <= hi)
    out = {name: float(np.mean(inside[:, j])) for j, name in enumerate(names)}
    out["all inputs"] = float(np.mean(inside.all(1)))
    edges = [np.linspace(lo[j], hi[j], 11) for j in range(n)]
    cell = lambda U: tuple(np.clip(np.searchsorted(edges[j], U[:, j]) - 1, 0, 9) for j in range(n))  # noqa: E731
    occ = np.zeros((10,) * n, bool)
    occ[cell(train.U)] = True
    vi = cell(visited.U[inside.all(1)])
    out["in occupied cells"] = float(np.mean(occ[vi])) * out["all inputs"] if len(vi[0]) else 0.0
    return out


@dataclass
class DaggerResult:
    model: ANFIS
    data: LoopData
    rounds: list
    seconds: float


def dagger(cases, law: str = "lqg", rounds: int = 3, n_mfs=(5, 4), epochs: int = 8, seeds=(1000,),
           max_train: int = 30000, ridge: float = 1e-6, seed: int = 0, kind: str = "envelope",
           clusters: int | None = None, progress=None) -> DaggerResult:
    """Train the loop inverse by DAgger rounds (module docstring). Returns the last round's model, the
    aggregated data and a report per round (samples, coverage of that round's visits, checking force
    error)."""

    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    p = cases[0].damper_params()
    if kind not in INPUT_KINDS:
        raise InputError(f"input kind must be one of {', '.join(INPUT_KINDS)}, got {kind!r}")
    names = list(INPUT_KINDS[kind])
    data = collect(cases, law, None, seeds, 0, kind=kind)
    model = None
    report = []
    for r in range(rounds):
        if len(data.y) < 100:
            raise InputError(f"the loop visited only {len(data.y)} interior states: nothing to learn from")
        idx = rng.permutation(len(data.y))
        k = min(len(idx), max_train)
        tr, ck = idx[: int(0.8 * k)], idx[int(0.8 * k): k]
        model = (ANFIS.clusters(data.Ut[tr], clusters, p.current_max, names, seed=seed) if clusters
                 else ANFIS.grid(data.Ut[tr], list(n_mfs), p.current_max, names))
        res = train(model, data.Ut[tr], data.y[tr], epochs=epochs, U_check=data.Ut[ck], y_check=data.y[ck],
                    ridge=ridge)
        d_ck = data.take(ck)
        err = force_error(p, model, d_ck, inputs="true")
        err_loop = force_error(p, model, d_ck)
        err_an = force_error(p, None, d_ck, predict=lambda U: analytic_current(p, U, kind))
        visited = collect(cases, law, model, seeds, r + 1, kind=kind)
        cov = coverage(data, visited) if len(visited.y) else {}
        report.append({"round": r, "samples": int(len(data.y)), "train_seconds": res.seconds,
                       "check_force_error_pct": err, "in_loop_force_error_pct": err_loop,
                       "analytic_in_loop_force_error_pct": err_an,
                       "visited_next": int(len(visited.y)), "coverage_of_next": cov})
        if progress:
            progress(r + 1, rounds)
        if r < rounds - 1:
            data = data + visited
    model.meta.update({"data": {"law": law, "rounds": rounds, "samples": int(len(data.y)), "kind": kind,
                                "cases": [sc.describe() for sc in cases], "seeds": list(seeds)},
                       "dagger": report})
    return DaggerResult(model, data, report, time.perf_counter() - t0)


def forces_of(p: BoucWenParams, U: np.ndarray, current: np.ndarray) -> np.ndarray:
    """The current-dependent force c0(I) v + alpha(I) z_sat zeta [N] of loop inputs at ``current``."""
    i = np.clip(current, 0.0, p.current_max)
    c0 = p.c0_poly[0] + i * (p.c0_poly[1] + i * p.c0_poly[2])
    al = p.alpha_poly[0] + i * (p.alpha_poly[1] + i * p.alpha_poly[2])
    return c0 * 1000.0 * U[:, 0] + al * p.z_sat * U[:, 1]


def analytic_current(p: BoucWenParams, U: np.ndarray, kind: str = "envelope") -> np.ndarray:
    """The analytic inverse's current for loop inputs (the model's own inverse of the inputs it sees):
    the root of u = rho s^2 + (1 - rho) s in [0, 1] times I_max, or for the state inputs the quadratic's
    root at (v, zeta) with f_m = F - k0 (x - x0)."""
    if kind == "state":
        return np.array([current_for_force(p, fm + p.k0 * (0.0 - p.x0), 0.0, 1000.0 * v, zeta * p.z_sat)
                         for v, zeta, fm in U])
    u, rho = U[:, 0], U[:, 1]
    lin = np.abs(rho) < 1e-9
    disc = np.maximum((1.0 - rho) ** 2 + 4.0 * rho * u, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(lin, u, (-(1.0 - rho) + np.sqrt(disc)) / (2.0 * np.where(lin, 1.0, rho)))
    return p.current_max * np.clip(np.nan_to_num(s, nan=0.0), 0.0, 1.0)


def force_error(p: BoucWenParams, model, d: LoopData, predict=None, inputs: str = "measured") -> float:
    """The force error on loop data [% of the demanded force's rms]: the force the predicted current makes
    at the **true** state of each row against the force the teacher's current makes there. ``inputs``:
    "true" feeds the network the true-state inputs (the paper's Fig. 7 checking flow: its approximation
    error), "measured" the inputs the controller saw (the in-loop error; the analytic inverse's figure on
    the same rows, ``predict=analytic_current``, is the baseline)."""
    U = d.Ut if inputs == "true" else d.U
    i_pred = model.predict(U) if predict is None else predict(U)
    f_p = forces_of(p, d.T, i_pred)
    f_t = forces_of(p, d.T, d.y)
    ref = float(np.sqrt(np.mean(d.T[:, 2] ** 2)))
    return 100.0 * float(np.sqrt(np.mean((f_p - f_t) ** 2))) / ref if ref > 0 else math.nan
