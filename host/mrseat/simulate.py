"""The offline closed loop and the controller comparison behind ``mrseat simulate``.

One run = one controller on one seed of one scenario::

    sc = Scenario(road="C", speed=10, duration=60, fs=2000)
    hist = run_closed_loop(sc, make("adrc"), seed=0)      # -> dict of arrays
    m = evaluate_run(sc, hist)                             # -> dict of metrics

The loop: at t = k/fs the controller reads the plant's sensors and returns a
command, which the plant holds over [t, t + 1/fs) (after ``delay`` whole
periods if one is set: the HIL's frame transmission time). The plant steps with
its own sub-steps (see :mod:`mrseat.plant`). Metrics leave out the first
``settle`` seconds (start from rest).

Scenario defaults are the paper's Sect. 5: ISO 8608 class C at 10 m/s, the
Table 2 damper, the Table 4 seat with an 80 kg operator, sampled at 2 kHz, 60 s.
``road_fs`` is the rate at which the road's white noise is generated and held
(the paper does not say; by default the control rate, as DOMAIN.md's
re-simulation did). The base velocity of an ISO 8608 road is white up to
road_fs/2, which matters here: see the README's "Results" section.
"""
from __future__ import annotations

import gc
import math
from collections import deque
from dataclasses import asdict, dataclass, field

import numpy as np

from . import metrics, road
from .bouc_wen import BoucWenParams
from .controllers import ControlContext, Controller, make
from .plant import Plant
from .seat import SeatParams

INPUT_KINDS = ("iso8608", "iso5007", "sweep", "bump")
HISTORY_CHANNELS = ("t", "z0", "x_rel", "v_rel", "a1", "a_seat", "a_floor", "force", "current",
                    "demand", "desired")


class ScenarioError(ValueError):
    """A scenario option is out of range."""


@dataclass
class Scenario:
    """Everything that defines a simulated test, JSON-serialisable.

    Attributes
    ----------
    input : {"iso8608", "iso5007", "sweep", "bump"}  base excitation kind
    road : str  ISO 8608 class A-H
    speed : float  [m/s]
    floor_class : int  ISO 5007 class 1-3
    duration : float  [s]
    fs : float  control and sample rate [Hz]
    road_fs : float or None  road generation rate [Hz] (None: fs)
    mass : float  operator mass [kg]
    seeds : int  number of seeds (0 .. seeds-1 added to ``seed``)
    seed : int  first seed
    delay : float  actuation delay [s]: the command computed at t_k acts from t_k + delay
        (whole periods and a fraction; the HIL's frame transmission time)
    sensing : {"measured", "ideal"}  what the controllers see (estimators.py)
    damper : str  damper preset name or file
    tau : float or None  current-driver time constant [s] (None: the preset's)
    end_stops : bool
    frames : bool  quantise the firmware controllers' sensors and commands as the HIL's CAN frames do
    settle : float or None  start-up time left out of the metrics [s]
        (None: min(1 s, duration / 4))
    """

    input: str = "iso8608"
    road: str = "C"
    speed: float = 10.0
    floor_class: int = 1
    duration: float = 60.0
    fs: float = 2000.0
    road_fs: float | None = None
    mass: float = 80.0
    seeds: int = 1
    seed: int = 0
    delay: float = 0.0
    sensing: str = "measured"
    damper: str = "table2"
    seat: str = "table4"
    tau: float | None = None
    end_stops: bool = False
    frames: bool = False
    settle: float | None = None
    sweep: dict = field(default_factory=lambda: {"amplitude": 0.01, "f_start": 0.5, "f_end": 10.0})
    bump: dict = field(default_factory=lambda: {"height": 0.05, "length": 0.5, "speed": 2.0})

    def validate(self) -> "Scenario":
        if self.input not in INPUT_KINDS:
            raise ScenarioError(f"unknown input {self.input!r}; use one of {', '.join(INPUT_KINDS)}")
        if str(self.road).upper() not in road.ISO8608_GD:
            raise ScenarioError(f"unknown road class {self.road!r}; use one of {', '.join(road.ISO8608_GD)}")
        self.road = str(self.road).upper()
        if not (self.speed > 0 and math.isfinite(self.speed)):
            raise ScenarioError(f"speed must be positive, got {self.speed:g}")
        if self.floor_class not in road.ISO5007_CLASSES:
            raise ScenarioError(f"unknown ISO 5007 floor class {self.floor_class}; use 1, 2 or 3")
        if not (self.duration > 0 and math.isfinite(self.duration)):
            raise ScenarioError(f"duration must be positive, got {self.duration:g}")
        if not (self.fs >= 400 and math.isfinite(self.fs)):
            raise ScenarioError(f"sample rate must be at least 400 Hz (ISO 2631-1 Wk weighting), got {self.fs:g}")
        if self.road_fs is not None and not (self.road_fs > 0 and math.isfinite(self.road_fs)):
            raise ScenarioError(f"road sample rate must be positive, got {self.road_fs:g}")
        if not (self.mass > 0 and math.isfinite(self.mass)):
            raise ScenarioError(f"operator mass must be positive, got {self.mass:g}")
        if self.seeds < 1:
            raise ScenarioError(f"seeds must be at least 1, got {self.seeds}")
        if not (self.delay >= 0 and math.isfinite(self.delay)):
            raise ScenarioError(f"delay must be >= 0, got {self.delay:g}")
        if self.sensing not in ("measured", "ideal"):
            raise ScenarioError(f"sensing must be 'measured' or 'ideal', got {self.sensing!r}")
        if self.tau is not None and not (self.tau >= 0 and math.isfinite(self.tau)):
            raise ScenarioError(f"driver time constant must be >= 0, got {self.tau:g}")
        if self.settle is not None and not 0 <= self.settle < self.duration:
            raise ScenarioError(f"settle time must be in [0, duration), got {self.settle:g}")
        return self

    @property
    def settle_time(self) -> float:
        """Start-up time left out of the metrics [s]."""
        return min(1.0, 0.25 * self.duration) if self.settle is None else self.settle

    @property
    def delay_periods(self) -> int:
        """Whole control periods of the actuation delay."""
        return int(math.floor(self.delay * self.fs + 1e-9))

    @property
    def delay_fraction(self) -> float:
        """The rest of the delay beyond whole periods [s] (0 <= r < 1/fs)."""
        r = self.delay - self.delay_periods / self.fs
        return 0.0 if r < 1e-12 else r

    def seed_list(self) -> list[int]:
        return [self.seed + k for k in range(self.seeds)]

    def to_dict(self) -> dict:
        d = asdict(self)
        d["road_fs_effective"] = self.road_fs or self.fs
        d["delay_periods"] = self.delay_periods
        d["delay_fraction"] = self.delay_fraction
        d["settle_time"] = self.settle_time
        return d

    # -- building blocks ---------------------------------------------------------
    def damper_params(self) -> BoucWenParams:
        p = BoucWenParams.preset(self.damper)
        return p if self.tau is None else p.with_(tau=self.tau)

    def seat_params(self) -> SeatParams:
        s = SeatParams.preset(self.seat)
        if self.mass != s.m1:
            s = s.with_operator_mass(self.mass)
        if self.end_stops:
            s = s.with_(end_stops=True)
        return s

    def excitation(self, seed: int) -> road.Excitation:
        rfs = self.road_fs or self.fs
        dur = self.duration
        if self.input == "iso8608":
            return road.iso8608(self.road, self.speed, dur, rfs, seed=seed)
        if self.input == "iso5007":
            return road.iso5007(self.floor_class, dur, rfs, seed=seed)
        if self.input == "sweep":
            sw = self.sweep
            return road.sine_sweep(sw["amplitude"], sw["f_start"], sw["f_end"], dur, rfs)
        b = self.bump
        return road.bump(b["height"], b["length"], b["speed"], dur, rfs)

    def context(self) -> ControlContext:
        return ControlContext(1.0 / self.fs, self.damper_params(), self.seat_params(), self.frames)


def run_closed_loop(sc: Scenario, controller: Controller, seed: int, plant: Plant | None = None) -> dict:
    """Run one controller on one seed; returns the time history (see HISTORY_CHANNELS).

    Arrays are sampled at ``sc.fs``; sample k is the state at t = (k+1)/fs
    together with the command that was held over the period before it.
    """
    ctx = sc.context()
    if plant is None:
        plant = Plant(sc.excitation(seed), ctx.seat, ctx.damper)
    controller.reset(ctx)
    dt = ctx.dt
    n = int(round(sc.duration * sc.fs))
    # the excitation may end a hair early through rounding; never step past it
    n = min(n, int(math.floor(plant.t_end * sc.fs + 1e-6)))
    s = plant.state_output()
    outs = [None] * n
    cmds = [None] * n
    nd = sc.delay_periods
    pending = deque()
    # The loop keeps 2n small objects alive; the cyclic garbage collector would
    # rescan them over and over as they accumulate (measured: +40-60 % wall time).
    # They hold no reference cycles, so it is paused for the loop.
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        _loop(n, nd, sc.delay_fraction, pending, controller.step, plant.step, dt, s, outs, cmds)
    finally:
        if gc_was_enabled:
            gc.enable()
    return _history(outs, cmds, n)


def _loop(n, nd, frac, pending, step, pstep, dt, s, outs, cmds):
    if nd == 0 and frac == 0.0:
        for k in range(n):
            cmd = step(s)
            s = pstep(cmd.current, dt, cmd.force)
            outs[k] = s
            cmds[k] = cmd
        return
    from .controllers import Command

    for _ in range(nd):
        pending.append(Command(0.0))
    prev = Command(0.0)
    for k in range(n):
        pending.append(step(s))
        cmd = pending.popleft()
        if frac > 0.0:
            # the previous command still acts until t_k + frac, then this one
            pstep(prev.current, frac, prev.force, sample=False)
            s = pstep(cmd.current, dt - frac, cmd.force)
        else:
            s = pstep(cmd.current, dt, cmd.force)
        prev = cmd
        outs[k] = s
        cmds[k] = cmd


def _history(outs, cmds, n) -> dict:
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
    }


def evaluate_run(sc: Scenario, hist: dict) -> dict:
    """Metrics of one run (see :func:`mrseat.metrics.evaluate`)."""
    seat = sc.seat_params()
    return metrics.evaluate(hist, sc.fs, travel_limit=seat.travel_limit,
                            coil_resistance=sc.damper_params().coil_resistance, settle=sc.settle_time)


def best_constant_current(sc: Scenario, step: float = 0.1, duration: float = 20.0,
                          metric: str = "aw_operator") -> tuple[float, list[tuple[float, float]]]:
    """Sweep constant currents on the first seed; returns (best current, [(I, metric)])."""
    from .controllers.chain import Passive

    short = Scenario(**{**asdict(sc), "duration": min(sc.duration, duration), "settle": None})
    imax = sc.damper_params().current_max
    currents = [round(k * step, 10) for k in range(int(math.floor(imax / step + 1e-9)) + 1)]
    sweep = []
    for i in currents:
        m = evaluate_run(short, run_closed_loop(short, Passive(i), short.seed))
        sweep.append((i, m[metric]))
    best = min(sweep, key=lambda r: r[1])[0]
    return best, sweep


def _task(args):
    sc_dict, name, seed, best_current, keep = args
    sc = Scenario(**sc_dict)
    if name == "passive-best":
        from .controllers.chain import Passive

        ctrl = Passive(best_current, name="passive-best")
    else:
        ctrl = make(name, sensing=sc.sensing, current_max=sc.damper_params().current_max)
    hist = run_closed_loop(sc, ctrl, seed)
    m = evaluate_run(sc, hist)
    return name, seed, m, (hist if keep else None), ctrl.describe()


def compare(sc: Scenario, names: list[str], jobs: int = 1, progress: bool = True,
            keep_history_seed: int | None = None):
    """Run every controller on every seed.

    Returns ``(results, histories, info)``: ``results[name][metric] = {"mean",
    "sd", "values"}``; ``histories[name]`` the time history of
    ``keep_history_seed`` (default: the first seed); ``info[name]`` the
    controller's parameters.
    """
    from tqdm import tqdm

    sc.validate()
    for n in names:  # fail before any work on a bad name
        if n != "passive-best":
            make(n, sensing=sc.sensing)
    info: dict[str, dict] = {}
    best = None
    if "passive-best" in names:
        best, sweep = best_constant_current(sc)
        info["passive-best"] = {"current": best, "sweep": [{"current": i, "aw_operator": v} for i, v in sweep]}
    keep_seed = sc.seed if keep_history_seed is None else keep_history_seed
    tasks = [(asdict(sc), n, s, best, s == keep_seed) for n in names for s in sc.seed_list()]
    per: dict[str, list[dict]] = {n: [] for n in names}
    histories: dict[str, dict] = {}
    bar = tqdm(total=len(tasks), desc="simulating", unit="run", disable=not progress or None)
    if jobs > 1 and len(tasks) > 1:
        import concurrent.futures as cf
        import multiprocessing as mp

        with cf.ProcessPoolExecutor(max_workers=jobs, mp_context=mp.get_context("fork")) as ex:
            for name, seed, m, hist, desc in ex.map(_task, tasks):
                per[name].append(m)
                info.setdefault(name, desc)
                if hist is not None:
                    histories[name] = hist
                bar.update()
    else:
        for t in tasks:
            name, seed, m, hist, desc = _task(t)
            per[name].append(m)
            info.setdefault(name, desc)
            if hist is not None:
                histories[name] = hist
            bar.update()
    bar.close()
    results = {}
    for n in names:
        keys = per[n][0].keys()
        results[n] = {}
        for k in keys:
            vals = np.array([m[k] for m in per[n]], dtype=float)
            results[n][k] = {"mean": float(np.mean(vals)),
                             "sd": float(np.std(vals, ddof=1)) if len(vals) > 1 else 0.0,
                             "values": [float(v) for v in vals]}
    return results, histories, info
