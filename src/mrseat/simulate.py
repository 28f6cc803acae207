"""The offline closed loop and the controller comparison behind ``mrseat simulate``.

One run = one controller on one seed of one scenario::

    sc = Scenario.from_preset("tractor", duration=60).validate()
    hist = run_closed_loop(sc, make("skyhook"), seed=0)   # -> dict of arrays
    m = evaluate_run(sc, hist)                             # -> dict of metrics

The loop: at t = k/fs the controller reads the sensors (the scenario's sensor
chain on the plant's true state) and returns a command, which the plant holds
over [t, t + 1/fs) (after ``delay`` whole periods if one is set: the HIL's frame
transmission time). The plant steps with its own sub-steps (see
:mod:`mrseat.models.plant`). Metrics are taken on the true state and leave out the
first ``settle`` seconds (start from rest).

What a scenario is, and its presets (the realistic tractor floor by default,
the paper's road-to-seat-base scenario as ``paper``): :mod:`mrseat.scenario`.
"""
from __future__ import annotations

import copy
import dataclasses
import functools
import gc
import hashlib
import json
import math
import sys
from collections import deque

import numpy as np
from tqdm import tqdm

from . import kernel, metrics, preview
from .actuator.delay import ActuationDelay
from .controllers import Controller, ControllerSpec, build
from .controllers.optimal import floor_model
from .errors import InputError
from .jit import MISSING
from .kernel import loop as kernel_loop
from .kernel.laws import compiled_form
from .models.plant import Plant
from .models.seat import SeatParams
from .scenario import Scenario, ScenarioError  # noqa: F401  (ScenarioError: re-exported for callers)
from .workers import Workers, auto_jobs

HISTORY_CHANNELS = ("t", "z0", "x_rel", "v_rel", "a1", "a_seat", "a_floor", "force", "current",
                    "demand", "desired", "e_damper", "e_in", "a_surface", "clipped", "faults")
#: the closed loop's paths: "compiled" (mrseat.kernel, the default where a controller has a compiled form) and
#: "reference" (this module's Python loop over mrseat.models.plant.Plant, what the compiled loop is checked against)
PATHS = ("compiled", "reference")


def run_closed_loop(sc: Scenario, controller: Controller, seed: int, plant: Plant | None = None,
                    path: str = "compiled") -> dict:
    """Run one controller on one seed; returns the time history (see HISTORY_CHANNELS).

    Arrays are sampled at ``sc.fs``; sample k is the true state at t = (k+1)/fs
    together with the command that was held over the period before it. The
    controller sees the scenario's sensor readings of the state
    (:meth:`Scenario.sensor_chain`), the history keeps the truth.

    ``path`` "compiled" (the default) runs the loop as machine code (:mod:`mrseat.kernel`) when the
    controller has a compiled form and numba is installed, else the reference; "reference" always runs
    this module's Python loop over ``plant`` (a :class:`~mrseat.models.plant.Plant`: both paths give the same
    history, bit for bit).
    """
    if path not in PATHS:
        raise InputError(f"unknown closed-loop path {path!r}; use one of {', '.join(PATHS)}")
    ctx = sc.context()
    if plant is None:
        plant = Plant(sc.excitation(seed), ctx.seat, ctx.damper)
    chain = sc.sensor_chain(seed)
    dt = ctx.dt
    n = sc.periods(plant.t_end)
    if path == "compiled" and not kernel.COMPILED:
        _say_once(MISSING)
    if path == "compiled" and kernel.COMPILED and isinstance(plant, Plant) and plant.t == 0.0:
        form = compiled_form(controller, ctx)
        if form is not None:
            return kernel_loop.run(plant, chain, form, n, dt, sc.delay_periods, sc.delay_fraction)
    controller.reset(ctx)
    read = None if chain.ideal else chain.read
    s = plant.state_output()
    outs = [None] * n
    cmds = [None] * n
    clips = [0] * n
    # The loop keeps 2n small objects alive; the cyclic garbage collector would
    # rescan them over and over as they accumulate (measured: +40-60 % wall time).
    # They hold no reference cycles, so it is paused for the loop.
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        _loop(n, sc.delay_periods, sc.delay_fraction, controller.step, plant.step, read, dt, s, outs, cmds, clips)
    finally:
        if gc_was_enabled:
            gc.enable()
    return history(outs, cmds, n, clips)


_SAID: set = set()


def _say_once(line: str) -> None:
    """One line on stderr, once per process."""
    if line not in _SAID:
        _SAID.add(line)
        sys.stderr.write(f"mrseat: {line}\n")


def _loop(n, nd, frac, step, pstep, read, dt, s, outs, cmds, clips):
    if nd == 0 and frac == 0.0:
        if read is None:
            for k in range(n):
                cmd = step(s)
                s = pstep(cmd.current, dt, cmd.force, True, cmd.direct)
                outs[k] = s
                cmds[k] = cmd
                clips[k] = cmd.clipped
        else:
            for k in range(n):
                r = read(s)
                cmd = step(r)
                s = pstep(cmd.current, dt, cmd.force, True, cmd.direct)
                outs[k] = s
                cmds[k] = cmd
                clips[k] = r.clipped | cmd.clipped
        return
    delay = ActuationDelay(nd, frac)
    for k in range(n):
        r = s if read is None else read(s)
        issued = step(r)
        s, cmd = delay.advance(issued, pstep, dt)
        outs[k] = s
        cmds[k] = cmd
        clips[k] = r.clipped | issued.clipped


def history(outs, cmds, n, clips=None) -> dict:
    """The time history (:data:`HISTORY_CHANNELS`) of ``n`` periods from the plant's samples ``outs``
    (:class:`~mrseat.models.plant.PlantOutput`, the truth at each period's end), the commands that acted ``cmds``
    (:class:`~mrseat.controllers.Command`) and the readings' clipped signals ``clips`` (bit masks, or None)."""
    return {
        "t": np.fromiter((o.t for o in outs), float, n),
        "z0": np.fromiter((o.z0 for o in outs), float, n),
        "x_rel": np.fromiter((o.x_rel for o in outs), float, n),
        "v_rel": np.fromiter((o.v_rel for o in outs), float, n),
        "a1": np.fromiter((o.a1 for o in outs), float, n),
        "a_seat": np.fromiter((o.a_seat for o in outs), float, n),
        "a_floor": np.fromiter((o.a_floor for o in outs), float, n),
        "force": np.fromiter((o.force for o in outs), float, n),
        "current": np.fromiter((o.current for o in outs), float, n),
        "demand": np.fromiter((c.demand for c in cmds), float, n),
        "desired": np.fromiter((c.desired for c in cmds), float, n),
        "e_damper": np.fromiter((o.e_damper for o in outs), float, n),
        "e_in": np.fromiter((o.e_in for o in outs), float, n),
        "a_surface": np.fromiter((o.a_surface for o in outs), float, n),
        "clipped": np.zeros(n, np.int64) if clips is None else np.fromiter(clips, np.int64, n),
        "faults": np.fromiter((c.faults for c in cmds), np.int64, n),
    }


def evaluate_run(sc: Scenario, hist: dict, tuning: bool = False) -> dict:
    """Metrics of one run (see :func:`mrseat.metrics.evaluate`; ``tuning``: only what tuning judges by)."""
    seat = sc.seat_params()
    return metrics.evaluate(hist, sc.fs, travel_limit=seat.travel_limit,
                            coil_resistance=sc.damper_params().coil_resistance, settle=sc.settle_time, tuning=tuning)


# -- the comparison ---------------------------------------------------------------------------------
#: passive-best: a constant current "locks" the seat when its travel rms falls below this share of
#: the 0 A seat's (the suspension no longer works as one); such a current is not a passive design
LOCK_TRAVEL_RATIO = 0.2
TUNE_DURATION = 20.0  # s per tuning run
TUNE_SEEDS = 2
#: the bounds' grid: weights r [1/N^2] and q_travel [1/m^2], each relative to (m/s^2)^2 of a_w, and the
#: floor model ("white" or the scenario's resonant "floor", mrseat.controllers.optimal.floor_model)
#: and the cost's weighting of the operator acceleration (Wk, or none: measured, the unweighted design clips
#: better on several scenarios, so the bound takes the better of the two)
LQR_GRID = {"r": (1e-7, 1e-6, 1e-5), "q_travel": (0.0, 1e2, 1e4, 1e6), "floor": ("white", "floor"),
              "weighting": ("wk", "none")}


_EXCITATIONS: dict = {}  # (scenario JSON, seed) -> Excitation: the last few, per process


def cached_excitation(sc: Scenario, seed: int):
    """The run's excitation, kept per process for the next run on the same floor and seed (a study runs every
    row, and a tuning every trial, on the same floors: synthesising a 60 s tractor floor costs as much as the
    compiled run on it)."""
    key = (sc.excitation_key(), seed)
    e = _EXCITATIONS.get(key)
    if e is None:
        if len(_EXCITATIONS) >= 32:  # a tune: 13 cases x 2 seeds
            _EXCITATIONS.pop(next(iter(_EXCITATIONS)))
        e = _EXCITATIONS[key] = sc.excitation(seed)
    return e


def run_task(args):
    """One run of a comparison, where a worker runs it: ``(scenario dict, ControllerSpec, seed, keep history?)``
    -> ``(row name, seed, metrics, history or None, the controller's description)``; ``keep`` None: a tuning
    run, judged by :data:`mrseat.metrics.TUNING_METRICS` only."""
    sc_dict, spec, seed, keep = args
    sc = Scenario.from_dict(sc_dict)
    if spec.law == "preview-limit":  # an optimisation over the known floor, then its profile replayed
        prof, rep = preview.profile(sc, seed, **spec.params)
        ctrl = preview.Replay(prof, rep)
        hist = run_closed_loop(preview.replay_scenario(sc), ctrl, seed)
        return spec.name, seed, evaluate_run(sc, hist, tuning=keep is None), (hist if keep else None), ctrl.describe()
    ctx = sc.context()
    ctrl = build(spec, sensing=sc.sensing, current_max=ctx.damper.current_max)
    plant = Plant(cached_excitation(sc, seed), ctx.seat, ctx.damper)
    hist = run_closed_loop(sc, ctrl, seed, plant=plant)
    m = evaluate_run(sc, hist, tuning=keep is None)
    return spec.name, seed, m, (hist if keep else None), ctrl.describe()


def _tuning_scenario(sc: Scenario) -> Scenario:
    return sc.replace(duration=min(sc.run_duration, TUNE_DURATION), settle=None, seeds=1)


def _mean_metrics(rows) -> dict:
    keys = rows[0].keys()
    return {k: float(np.mean([r[k] for r in rows])) for k in keys}


def choose_passive(per: dict, currents, seeds, short: Scenario) -> tuple[float, dict]:
    """passive-best from the sweep's mean metrics per current (``per[current]``): the constant current of lowest
    operator a_w on the tuning seeds among those that keep the seat a suspension (travel rms at least
    :data:`LOCK_TRAVEL_RATIO` of the 0 A seat's) and use no more travel and no more end-stop hits than 0 A.
    Returns (current [A], sweep report)."""
    ref = per[0.0]
    rows, ok = [], []
    for i in currents:
        m = per[i]
        locked = m["travel_rms"] < LOCK_TRAVEL_RATIO * ref["travel_rms"]
        admissible = (not locked and m["travel_rms"] <= ref["travel_rms"] * (1 + 1e-9)
                      and m["stop_hits"] <= ref["stop_hits"])
        rows.append({"current": i, "aw_operator": m["aw_operator"], "travel_rms": m["travel_rms"],
                     "stop_hits": m["stop_hits"], "locked": locked, "admissible": admissible})
        if admissible:
            ok.append((m["aw_operator"], i))
    best = min(ok)[1] if ok else 0.0
    free = min(rows, key=lambda r: r["aw_operator"])
    return best, {"current": best, "tuning_seeds": seeds, "tuning_duration": short.run_duration,
                  "lock_travel_ratio": LOCK_TRAVEL_RATIO, "sweep": rows,
                  "unconstrained": {"current": free["current"], "aw_operator": free["aw_operator"],
                                    "travel_ratio": free["travel_rms"] / ref["travel_rms"] if ref["travel_rms"] else
                                    float("nan"), "locked": free["locked"]}}


def lqr_grid(sc: Scenario, spec: ControllerSpec, grid_spec: dict | None = None) -> list[dict]:
    """The bound's grid points (:data:`LQR_GRID`, or ``grid_spec``) on the scenario: its floor model comes
    from the first tuning seed's floor."""
    short = _tuning_scenario(sc)
    seeds = sc.tuning_seeds(TUNE_SEEDS)
    fl_hz, fl_zeta = floor_model(short.excitation(seeds[0]).z0, short.road_fs or short.fs)
    floors = {"white": {"floor_hz": 0.0}, "floor": {"floor_hz": fl_hz, "floor_zeta": fl_zeta}}
    # the active bound knows the floor as white only: with the floor model an ideal actuator cancels a
    # band-limited floor almost exactly (a_w ~ 0.01 m/s^2 on ISO 5007 class 3), which no seat can use
    gs = grid_spec or LQR_GRID
    use = [fl for fl in gs["floor"] if fl == "white" or (fl_hz > 0 and spec.law == "clipped-lqr")]
    return [{"r": r, "q_travel": q, **floors[fl], "weighting": w} for w in gs["weighting"]
            for r in gs["r"] for q in gs["q_travel"] for fl in use]


def choose_lqr(grid: list[dict], per: list[dict], ref: dict, seeds, short: Scenario) -> tuple[dict, dict]:
    """The bound's LQR weights: the grid point of lowest a_w on the tuning seeds (``per[k]``: point k's mean
    metrics) with the travel rms and the end-stop hits no larger than the passive (0 A) seat's ``ref``.
    Returns (params, report)."""
    rows, ok = [], []
    for k, g in enumerate(grid):
        m = per[k]
        admissible = m["travel_rms"] <= ref["travel_rms"] * (1 + 1e-9) and m["stop_hits"] <= ref["stop_hits"]
        rows.append({**g, "aw_operator": m["aw_operator"], "travel_rms": m["travel_rms"], "admissible": admissible})
        if admissible:
            ok.append((m["aw_operator"], k))
    k = min(ok)[1] if ok else min(range(len(grid)), key=lambda j: rows[j]["travel_rms"])
    params = dict(grid[k])
    return params, {**params, "tuning_seeds": seeds, "tuning_duration": short.run_duration, "grid": rows,
                    "constraint_met": bool(ok)}


#: passive-ref's grid: the ride frequency with the person [Hz] (not below 1.0 Hz: DOMAIN.md section 10) and the
#: damping ratio of a viscous damper on the suspended mass [-]
REF_GRID = {"frequency": (1.0, 1.1, 1.2, 1.3, 1.45, 1.6), "damping_ratio": (0.05, 0.075, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.7)}


def spring_for(seat: SeatParams, frequency: float) -> float:
    """The spring rate [N/m] that gives ``seat`` (with its person) the ride frequency ``frequency`` [Hz]."""
    # the answer depends on neither the seat's own rate nor its name: one bisection per seat and frequency in a
    # process (a design study asked for the same 78 points on every design, 80 eigenvalue problems each)
    return _spring_for(seat.with_(ks=1.0, name=""), float(frequency))


@functools.lru_cache(maxsize=256)
def _spring_for(seat: SeatParams, frequency: float) -> float:
    lo, hi = 1.0, 1e7
    for _ in range(80):  # bisection on the lowest mode: it grows with the rate
        mid = math.sqrt(lo * hi)
        if seat.with_(ks=mid).ride_frequency() < frequency:
            lo = mid
        else:
            hi = mid
    return math.sqrt(lo * hi)


def reference_grid(sc: Scenario, grid_spec: dict | None = None) -> list[dict]:
    """passive-ref's grid points on the case's seat and person (:data:`REF_GRID`): each a spring rate [N/m] and
    viscous damping [N s/m], c = 2 zeta sqrt(k M) with M the suspended mass (frame, cushion, the person's
    supported mass)."""
    gs = grid_spec or REF_GRID
    seat = sc.seat_params()
    lm = seat.lumped()
    m_susp = sum(lm.masses)
    out = []
    for f in gs["frequency"]:
        k = spring_for(seat, f)
        for z in gs["damping_ratio"]:
            out.append({"frequency": f, "damping_ratio": z, "spring_rate": k,
                        "viscous_damper": 2.0 * z * math.sqrt(k * m_susp)})
    return out


def choose_reference(grid: list[dict], per: list[dict], seeds, short: Scenario) -> tuple[dict, dict]:
    """passive-ref: the grid point of lowest operator a_w on the tuning seeds with no end-stop hit (the fewest
    hits, then the lowest a_w, when none has none). Returns (the point, report)."""
    ok = [(per[k]["aw_operator"], k) for k in range(len(grid)) if per[k]["stop_hits"] == 0]
    k = min(ok)[1] if ok else min(range(len(grid)), key=lambda j: (per[j]["stop_hits"], per[j]["aw_operator"]))
    rows = [{**g, **{m: per[j][m] for m in ("aw_operator", "travel_rms", "stop_hits")}} for j, g in enumerate(grid)]
    return dict(grid[k]), {**grid[k], "tuning_seeds": seeds, "tuning_duration": short.run_duration, "grid": rows,
                           "constraint_met": bool(ok)}


class CasePlan:
    """Every run one case of a comparison needs, in the order they become known: the tuning runs of
    passive-best and the bounds, then each row on each seed (a row whose tuning is done is run at once).

    :meth:`start` gives the first tasks, :meth:`take` each finished run and returns the tasks it makes
    possible; when :attr:`done`, :meth:`outcome` is what :func:`compare` returns. Tasks are ``(tag, args)``
    with ``args`` for :func:`run_task`.
    """

    def __init__(self, sc: Scenario, names: list[str], specs: dict | None = None,
                 keep_history_seed: int | None = None, sweep_step: float = 0.1, lqr_grid_spec: dict | None = None):
        sc.validate()
        specs = dict(specs or {})
        self.sc, self.names = sc, list(names)
        imax = sc.damper_params().current_max
        self.resolved = []
        for n in self.names:  # fail before any work on a bad name or parameter
            spec = specs.get(n) or ControllerSpec(n)
            if spec.law not in ("passive-best", "passive-ref", "preview-limit"):
                build(spec, sensing=sc.sensing, current_max=imax)
            self.resolved.append(spec)
        self.keep_seed = sc.seed if keep_history_seed is None else keep_history_seed
        self.short = _tuning_scenario(sc)
        self.tseeds = sc.tuning_seeds(TUNE_SEEDS)
        self.sc_dict, self.short_dict = sc.to_dict(), self.short.to_dict()
        self.info: dict[str, dict] = {}
        self.final: dict[str, ControllerSpec] = {}
        self.out: list = []
        self.pending = 0
        self.sweep = None
        self.lqrs: dict[str, dict] = {}
        self.ref_runs: list = []
        self.need_ref = False
        self.ref_seat = None
        for spec in self.resolved:
            if spec.law == "passive-ref":
                grid = reference_grid(sc)
                self.ref_seat = {"spec": spec, "grid": grid, "runs": [[] for _ in grid]}
            elif spec.law == "passive-best":
                step = sweep_step
                self.currents = [round(k * step, 10) for k in range(int(math.floor(imax / step + 1e-9)) + 1)]
                self.sweep = {"spec": spec, "runs": {i: [] for i in self.currents}}
            elif spec.law in ("clipped-lqr", "active-lqr") and not {"r", "q_travel", "floor_hz", "weighting"} & set(spec.params):
                grid = lqr_grid(sc, spec, lqr_grid_spec)
                self.lqrs[spec.name] = {"spec": spec, "grid": grid, "runs": [[] for _ in grid]}
                self.need_ref = True
            else:
                self.final[spec.name] = spec
        self.total = (len(self.currents) * len(self.tseeds) if self.sweep else 0) + \
            sum(len(b["grid"]) * len(self.tseeds) for b in self.lqrs.values()) + \
            (len(self.tseeds) if self.need_ref and not self.sweep else 0) + len(self.resolved) * sc.seeds + \
            (len(self.ref_seat["grid"]) * len(self.tseeds) if self.ref_seat else 0)

    def work(self) -> float:
        """About how long the plan's runs take on one core [s] (compiled: about 1.5 us a period and 15 ms a run
        for the floor, the noise and the metrics), for ``--jobs auto``."""
        n_short = self.total - len(self.resolved) * self.sc.seeds
        per = lambda s: 1.5e-6 * s.run_duration * s.fs + 0.015  # noqa: E731
        return n_short * per(self.short) + len(self.resolved) * self.sc.seeds * per(self.sc)

    def _final_tasks(self, spec: ControllerSpec, sc_dict: dict | None = None) -> list:
        d = self.sc_dict if sc_dict is None else sc_dict
        return [(("final", spec.name, s), (d, spec, s, s == self.keep_seed)) for s in self.sc.seed_list()]

    def start(self) -> list:
        """The tasks that can run now."""
        tasks = []
        if self.sweep:
            tasks += [(("sweep", i, sd), (self.short_dict, ControllerSpec(f"passive-{i:g}", "passive", {"current": i}),
                                          sd, None)) for i in self.currents for sd in self.tseeds]
        elif self.need_ref:
            tasks += [(("ref", sd), (self.short_dict, ControllerSpec("passive"), sd, None)) for sd in self.tseeds]
        for name, b in self.lqrs.items():
            spec = b["spec"]
            tasks += [(("grid", name, k, sd), (self.short_dict, ControllerSpec(f"{name}:{k}", spec.law,
                                                                                 {**spec.params, **g}), sd, None))
                      for k, g in enumerate(b["grid"]) for sd in self.tseeds]
        if self.ref_seat:
            for k, g in enumerate(self.ref_seat["grid"]):
                d = self.short.replace(spring_rate=g["spring_rate"], viscous_damper=g["viscous_damper"]).to_dict()
                tasks += [(("refseat", k, sd), (d, ControllerSpec(f"passive-ref:{k}", "passive"), sd, None))
                          for sd in self.tseeds]
        for spec in self.final.values():
            tasks += self._final_tasks(spec)
        self.pending = len(tasks)
        return tasks

    def _ref(self):
        if self.sweep:
            runs = self.sweep["runs"][0.0]
            return _mean_metrics(runs) if len(runs) == len(self.tseeds) else None
        return _mean_metrics(self.ref_runs) if len(self.ref_runs) == len(self.tseeds) else None

    def take(self, tag, result) -> list:
        """A finished run (its ``tag`` and :func:`run_task`'s result); returns the tasks it makes possible."""
        self.pending -= 1
        new = []
        kind = tag[0]
        if kind == "final":
            self.out.append(result)
        elif kind == "sweep":
            self.sweep["runs"][tag[1]].append(result[2])
            if all(len(r) == len(self.tseeds) for r in self.sweep["runs"].values()):
                per = {i: _mean_metrics(r) for i, r in self.sweep["runs"].items()}
                best, rep = choose_passive(per, self.currents, self.tseeds, self.short)
                spec = self.sweep["spec"]
                self.info[spec.name] = {"tuning": rep}
                self.sweep["done"] = True
                new += self._final_tasks(ControllerSpec(spec.name, "passive", {"current": best}))
                new += self._lqrs_ready()
        elif kind == "ref":
            self.ref_runs.append(result[2])
            new += self._lqrs_ready()
        elif kind == "refseat":
            rs = self.ref_seat
            rs["runs"][tag[1]].append(result[2])
            if all(len(r) == len(self.tseeds) for r in rs["runs"]):
                point, rep = choose_reference(rs["grid"], [_mean_metrics(r) for r in rs["runs"]], self.tseeds,
                                              self.short)
                spec = rs["spec"]
                self.info[spec.name] = {"tuning": rep}
                d = self.sc.replace(spring_rate=point["spring_rate"], viscous_damper=point["viscous_damper"]).to_dict()
                new += self._final_tasks(ControllerSpec(spec.name, "passive"), d)
        else:  # grid
            self.lqrs[tag[1]]["runs"][tag[2]].append(result[2])
            new += self._lqrs_ready()
        self.pending += len(new)
        return new

    def _lqrs_ready(self) -> list:
        ref = self._ref()
        if ref is None:
            return []
        new = []
        for name, b in self.lqrs.items():
            if b.get("done") or not all(len(r) == len(self.tseeds) for r in b["runs"]):
                continue
            per = [_mean_metrics(r) for r in b["runs"]]
            params, rep = choose_lqr(b["grid"], per, ref, self.tseeds, self.short)
            self.info[name] = {"tuning": rep}
            b["done"] = True
            spec = b["spec"]
            new += self._final_tasks(ControllerSpec(spec.name, spec.law, {**spec.params, **params}))
        return new

    @property
    def done(self) -> bool:
        """Whether every run of the case has finished."""
        return self.pending == 0 and len(self.out) == len(self.resolved) * self.sc.seeds

    def outcome(self):
        """``(results, histories, info)`` as :func:`compare` returns them."""
        per: dict[str, list[dict]] = {n: [] for n in self.names}
        histories: dict[str, dict] = {}
        info = self.info
        order = {s: k for k, s in enumerate(self.sc.seed_list())}
        for name, seed, m, hist, desc in sorted(self.out, key=lambda r: (self.names.index(r[0]), order[r[1]])):
            per[name].append(m)
            info.setdefault(name, {}).update({k: v for k, v in desc.items() if k != "tuning"})
            if hist is not None:
                histories[name] = hist
        results = {}
        for n in self.names:
            keys = per[n][0].keys()
            results[n] = {}
            for k in keys:
                vals = np.array([m[k] for m in per[n]], dtype=float)
                results[n][k] = {"mean": float(np.mean(vals)),
                                 "sd": float(np.std(vals, ddof=1)) if len(vals) > 1 else 0.0,
                                 "values": [float(v) for v in vals]}
        return results, histories, {n: info.get(n, {}) for n in self.names}


class RunMemo:
    """Runs already made, by what they simulate: a run whose physics, controller and seed equal one made before
    is not made again (:func:`run_plans`). A design study needs it: ``passive-ref``'s grid (a linear spring and
    a viscous damper on the case's seat and person) is the same on every design that only scales the MR
    damper or the spring it replaces, and so is every run of it; without the memo the study ran each of them
    once per design (6 240 of its 7 280 comparison runs on the 4 designs of ``mrseat design --config floors``).

    The key (:meth:`key`) is the scenario as simulated: its fields, with the damper and the seat as their
    resolved parameters (:meth:`Scenario.damper_params`, :meth:`Scenario.seat_params`) instead of the preset's
    name or file, so two design folders' files of the same values are one; the controller's law and
    parameters (not its row name); the seed and whether the run is a tuning run. Runs that keep a history are
    never memoised. The memo lives as long as the object (one study in one process); a run is deterministic
    in what the key holds (seeded noise and floor), so a memoised result is the result that run would give,
    bit for bit (tested: ``tests/simulation/test_design.py``).
    """

    def __init__(self):
        self.done: dict[str, tuple] = {}  # key -> (seed, metrics, description)
        self.flight: dict[str, int] = {}  # key -> the pool key of the run that makes it
        self._scenarios: dict[str, str] = {}  # a scenario dict's JSON -> the scenario as simulated
        self.served = 0  # runs answered from the memo

    def _scenario(self, sc_dict: dict) -> str:
        raw = json.dumps(sc_dict, sort_keys=True, default=str)
        out = self._scenarios.get(raw)
        if out is None:
            sc = Scenario.from_dict(sc_dict)
            damper = dataclasses.asdict(sc.damper_params())
            seat = dataclasses.asdict(sc.seat_params())
            damper.pop("name", None)
            seat.pop("name", None)
            rest = {k: v for k, v in sc_dict.items() if k not in ("damper", "seat", "name")}
            out = self._scenarios[raw] = json.dumps({"scenario": rest, "damper": damper, "seat": seat},
                                                    sort_keys=True, default=repr)
        return out

    def key(self, args) -> str | None:
        """The key of :func:`run_task`'s ``args`` (class docstring), or None for a run that is not memoised (it
        keeps a history, or its scenario does not resolve: the run itself then says why)."""
        sc_dict, spec, seed, keep = args
        if keep:
            return None
        try:
            scen = self._scenario(sc_dict)
        except InputError:
            return None
        what = json.dumps({"law": spec.law, "params": spec.params, "seed": seed, "tuning": keep is None},
                          sort_keys=True, default=repr)
        return hashlib.sha256((scen + what).encode()).hexdigest()

    def answer(self, key: str, name: str):
        """The memoised run of ``key`` as :func:`run_task` returns it for the row ``name``."""
        seed, m, desc = self.done[key]
        return name, seed, copy.deepcopy(m), None, copy.deepcopy(desc)


def run_plans(plans: list[CasePlan], pool: Workers, on_done=None, memo: RunMemo | None = None):
    """Run the plans on ``pool``, all at once (a case's rows run while another case tunes); yields
    ``(index, outcome)`` for each plan as it completes. ``on_done()`` after every finished run. With a
    ``memo`` (:class:`RunMemo`), a run it knows, or one in flight, is not made again."""
    where: dict[int, list] = {}  # pool key -> the (plan, tag, row name) waiting for that run
    made: dict[int, str] = {}  # pool key -> its memo key
    ready: deque = deque()  # (plan, tag, result) answered by the memo

    def put(idx, tag, args):
        k = memo.key(args) if memo is not None else None
        if k is not None and k in memo.done:
            memo.served += 1
            ready.append((idx, tag, memo.answer(k, args[1].name)))
        elif k is not None and k in memo.flight:
            memo.served += 1
            where[memo.flight[k]].append((idx, tag, args[1].name))
        else:
            pk = pool.submit(run_task, args)
            where[pk] = [(idx, tag, args[1].name)]
            if k is not None:
                made[pk] = k
                memo.flight[k] = pk

    def finish(idx, tag, res):
        plan = plans[idx]
        for tag2, args in plan.take(tag, res):
            put(idx, tag2, args)
        if on_done:
            on_done()
        if plan.done:
            yield idx, plan.outcome()

    for idx, plan in enumerate(plans):
        for tag, args in plan.start():
            put(idx, tag, args)
    while ready or where:
        while ready:
            yield from finish(*ready.popleft())
        for key, res in pool.completed():
            waiting = where.pop(key)
            k = made.pop(key, None)
            if k is not None:
                memo.flight.pop(k, None)
                memo.done[k] = (res[1], copy.deepcopy(res[2]), copy.deepcopy(res[4]))
            for n, (idx, tag, name) in enumerate(waiting):
                yield from finish(idx, tag, res if n == 0 else memo.answer(k, name))
            while ready:
                yield from finish(*ready.popleft())


def compare(sc: Scenario, names: list[str], jobs: int = 1, progress: bool = True,
            keep_history_seed: int | None = None, specs: dict[str, ControllerSpec] | None = None,
            sweep_step: float = 0.1, lqr_grid: dict | None = None, scheduler: str | None = None):
    """Run every controller on every seed.

    ``names`` are the rows; ``specs`` maps a name to its :class:`ControllerSpec`
    (a name without one is a controller name, :func:`mrseat.controllers.make`).
    ``passive-best`` and the bounds without given weights are tuned first, on
    the scenario's tuning seeds (:meth:`Scenario.tuning_seeds`), never on the
    reported ones (``sweep_step`` [A] and ``lqr_grid``, default :data:`LQR_GRID`, set their grids).
    ``jobs`` local Dask workers (1: this process; 0: :func:`mrseat.workers.auto_jobs`) or the Dask
    ``scheduler`` run the runs (:class:`mrseat.workers.Workers`).

    Returns ``(results, histories, info)``: ``results[name][metric] = {"mean",
    "sd", "values"}``; ``histories[name]`` the time history of
    ``keep_history_seed`` (default: the first seed); ``info[name]`` the
    controller's parameters (and its tuning).
    """
    plan = CasePlan(sc, names, specs, keep_history_seed, sweep_step, lqr_grid)
    with Workers(jobs or auto_jobs(plan.work()), scheduler) as pool:
        bar = tqdm(total=plan.total, desc="simulating", unit="run", disable=not progress or None)
        try:
            for _, outcome in run_plans([plan], pool, on_done=bar.update):
                return outcome
        finally:
            bar.close()
    raise RuntimeError("the comparison ended without its runs")  # pragma: no cover - run_plans always yields
