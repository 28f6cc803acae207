"""The ISO 5007 laboratory seat test, simulated: ``mrseat seat-test`` for a damper preset and a controller.

    res = run(SeatTestSpec(controller="fw-sky-adapt", damper="mr", seat="mr"), jobs=2)
    write_report(res, out)                  # report.md, results.json, seat_test.csv and the figures

ISO 5007:2003 (agricultural wheeled tractors, operator's seat, laboratory measurement of transmitted
vibration, after ISO 10326-1) measures a seat on a vibration platform in two tests; both are run here on
the simulated seat, operator and damper of :mod:`mrseat.models.plant` with the controller in the loop:

1. **Simulated input vibration** (its clause 6.5): the platform reproduces the floor of a tractor class
   (class 1 up to 3 600 kg, class 2 3 600-6 500 kg, class 3 over 6 500 kg: the PSDs of
   :func:`mrseat.models.road.iso5007_psd`), with a light and a heavy test person. Each class and person is run
   ``runs`` times (the three trials of ISO 10326-1; here three random-phase realisations of the floor, the
   seeds 0, 1, 2), ``duration`` seconds each, with the controller, with the same seat passive at 0 A
   (the coil off) and with ``passive-ref`` (the best linear passive seat of the same stroke, tuned per class
   and person: the seat a user would pick instead). The result is the **SEAT factor** a_w,seat / a_w,floor
   (ISO 2631-1 Wk at the seat surface -- ISO 10326-1's pad between the cushion and the person -- over the
   platform, mean +- sd over the runs), beside the suspended frame's, the operator's a_w and VDV, the
   suspension travel and the end-stop hits.
2. **Damping test** (its clause 7.2, the resonance test): sinusoidal platform motion of constant
   displacement ``amplitude`` at ``freqs`` (a stepped sine, each step long enough for ``periods`` whole
   periods after the start-up); the **transmissibility** is the seat surface's acceleration over the
   platform's at the excitation frequency (the fundamental, by a single-bin DFT over whole periods: the
   MR damper is nonlinear and adds harmonics). Reported: the curve, the resonance frequency and the
   transmissibility there.

What could be verified and what is assumed (the standard's text was not available here; its scope, the
class boundaries and the clause titles are public; the PSDs are DOMAIN.md section 2's, marked *check*):

- verified: three input classes by tractor mass; a light and a heavy person; SEAT as the weighted-rms
  ratio seat over platform with ISO 2631-1's Wk; a resonance (damping) test; evaluation of vertical
  vibration only, through the seat;
- assumed: the class PSDs as DOMAIN.md gives them; 55 kg and 98 kg operators modelled by the scenario's
  person (the seated person as measured by default, :mod:`mrseat.models.person`; the standard uses people, and an
  inert mass for the damping test: here the heavy operator model); three runs of 60 s; the damping test's
  amplitude (20 mm, 40 mm peak to peak) and frequencies (0.5-4 Hz); the seat surface is the cushion's top
  (the frame on a seat without a cushion); the suspension starts at mid-travel, moving with the platform;
- **acceptance limits are not applied unless given** (``seat_limit``, ``transmissibility_limit``): the
  standard's numbers could not be checked, and a report that invented them would be worse than none.
"""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from scipy.integrate import trapezoid
from scipy.signal import welch

from . import __version__, presets
from .design import damper_spec
from .errors import InputError
from .metrics import wk_weighting
from .models.bouc_wen import BoucWenParams
from .models.road import iso5007_psd
from .outputs import save_figure
from .scenario import Scenario
from .simulate import CasePlan, run_plans
from .workers import Workers, auto_jobs

OPERATORS = {"light": 55.0, "heavy": 98.0}  # test persons [kg] (DOMAIN.md section 2: about 55 and 98 kg)
REFERENCE = "passive"  # the same seat with the coil off (0 A)
PASSIVE_REF = "passive-ref"  # the best linear passive seat of the same stroke, tuned per class and person
NO_PEAK = 1.05  # a largest transmissibility at or below this is reported as "no resonance peak"
REFINE = 6  # frequencies the damping test adds between the peak's neighbours
METRICS = ("seat_factor_surface", "aw_surface", "seat_factor", "aw_seat", "aw_floor", "aw_operator", "vdv_operator",
           "travel_rms", "travel_peak",
           "stop_hits", "current_mean")


class SeatTestError(InputError):
    """A seat test that cannot run as asked (one line)."""


@dataclass(frozen=True)
class SeatTestSpec:
    """What to test and how. Masses [kg], times [s], amplitude [m], frequencies [Hz], rates [Hz]."""

    controller: str = "fw-sky-adapt"
    damper: str = "mr"
    seat: str = "mr"
    person: str = "seated"
    classes: tuple[int, ...] = (1, 2, 3)
    runs: int = 3
    duration: float = 60.0
    fs: float = 2000.0
    tau: float | None = None  # driver lag [s]; None: the scenario default
    amplitude: float = 0.020
    freqs: tuple[float, ...] = tuple(float(f) for f in np.round(np.geomspace(0.5, 4.0, 22), 3))
    periods: int = 8
    seat_limit: float | None = None
    transmissibility_limit: float | None = None

    def check(self) -> "SeatTestSpec":
        """Raise :class:`SeatTestError` on values the test cannot run with."""
        if not self.classes or any(c not in (1, 2, 3) for c in self.classes):
            raise SeatTestError(f"ISO 5007 classes are 1, 2 and 3, got {list(self.classes)}")
        if self.runs < 1:
            raise SeatTestError(f"need at least one run per class and operator, got {self.runs}")
        if not (math.isfinite(self.amplitude) and 0 < self.amplitude <= 0.1):
            raise SeatTestError(f"damping-test amplitude must be in (0, 0.1] m, got {self.amplitude}")
        if not self.freqs or any(not (math.isfinite(f) and 0.1 <= f <= 20.0) for f in self.freqs):
            raise SeatTestError("damping-test frequencies must be in [0.1, 20] Hz")
        for name in ("seat_limit", "transmissibility_limit"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and v > 0):
                raise SeatTestError(f"{name.replace('_', ' ')} must be positive, got {v}")
        return self

    def scenario(self, **changes) -> Scenario:
        """The test's scenario (floor class or sine, operator) on the spec's damper, seat and driver lag."""
        base = {"damper": self.damper, "seat": self.seat, "person": self.person, "fs": self.fs}
        if self.tau is not None:
            base["tau"] = self.tau
        return Scenario.from_preset("tractor", **base, **changes).validate()


@dataclass
class SeatTestResult:
    """The two tests' results: ``random[(class, operator)][row][metric] = {mean, sd, values}``;
    ``damping[row] = {"freqs": [...], "transmissibility": [...], "stop_hits": [...], "f_res": Hz, "t_res": -}``;
    the input check and the damper's identity."""

    spec: SeatTestSpec
    random: dict = field(default_factory=dict)
    damping: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)
    #: the input check per class: ``{"f": Hz, "psd": achieved (first run), "target": the class PSD
    #: [(m/s^2)^2/Hz], "aw_target", "aw_achieved" [m/s^2] (mean over runs)}``
    inputs: dict = field(default_factory=dict)
    #: the damper tested: name, file, SHA-256, current range [A], force at 0 A and at I_max (design.damper_spec)
    damper: dict = field(default_factory=dict)


def fundamental_ratio(out, inp, fs: float, freq: float) -> float:
    """|X_out(f)| / |X_in(f)| at ``freq`` [Hz] by a single-bin DFT over the samples given (whole periods)."""
    t = np.arange(len(inp)) / fs
    e = np.exp(-2j * np.pi * freq * t)
    den = abs(np.dot(np.asarray(inp, float), e))
    return float(abs(np.dot(np.asarray(out, float), e)) / den) if den > 0 else float("nan")


def _sine_scenario(spec: SeatTestSpec, f: float) -> Scenario:
    T = 1.0 / f
    settle = max(2.0, 3 * T)
    dur = settle + (spec.periods + 1) * T  # the sweep's fade-out takes the last period
    return spec.scenario(input="sweep", sweep={"amplitude": spec.amplitude, "f_start": f, "f_end": f},
                         duration=dur, mass=OPERATORS["heavy"], seeds=1, settle=settle)


def _damping(spec: SeatTestSpec, rows: list[str], hists: dict, hits: dict | None = None) -> dict:
    """The stepped-sine resonance test on the heavy operator from its runs (``hists[f][row]``, every frequency
    run, the refinement's included; ``hits[f][row]`` the end-stop hits): transmissibility per row and frequency."""
    out = {r: {"freqs": [], "transmissibility": [], "stop_hits": []} for r in rows}
    for f in sorted(hists):
        sc = _sine_scenario(spec, f)
        T = 1.0 / f
        n = int(round(spec.periods * T * sc.fs))
        k0 = int(round(sc.settle * sc.fs))
        for r in rows:
            h = hists[f][r]
            out[r]["freqs"].append(f)
            out[r]["transmissibility"].append(fundamental_ratio(h["a_surface"][k0:k0 + n],
                                                                h["a_floor"][k0:k0 + n], sc.fs, f))
            out[r]["stop_hits"].append(float((hits or {}).get(f, {}).get(r, float("nan"))))
    for r in rows:
        tr = out[r]["transmissibility"]
        k = int(np.nanargmax(tr))
        out[r]["f_res"], out[r]["t_res"] = out[r]["freqs"][k], tr[k]
        out[r]["at_edge"] = k in (0, len(tr) - 1)  # the peak at an end of the range: the resonance may lie outside
        out[r]["no_peak"] = bool(tr[k] <= NO_PEAK)  # the seat passes the floor through (stuck) or isolates: no peak
    return out


def refined(freqs, tr, points: int = REFINE) -> list[float]:
    """Frequencies [Hz] that resolve the peak of ``tr`` over ``freqs``: ``points`` between the peak's neighbours
    (geometric), those not yet run; none when the peak is at an end of the range."""
    k = int(np.nanargmax(tr))
    if k in (0, len(freqs) - 1):
        return []
    new = np.round(np.geomspace(freqs[k - 1], freqs[k + 1], points + 2)[1:-1], 4)
    return [float(f) for f in new if min(abs(f - g) for g in freqs) > 1e-3]


def _sine_plans(spec: SeatTestSpec, rows: list[str], freqs) -> list[CasePlan]:
    """One plan per damping-test frequency [Hz], its history kept (the transmissibility is read from it)."""
    return [CasePlan(sc, rows, keep_history_seed=sc.seed) for sc in (_sine_scenario(spec, f) for f in freqs)]


def _sweep(spec: SeatTestSpec, rows: list[str], pool, on_step=None) -> dict:
    """The damping test on ``pool``: the spec's frequencies, then :func:`refined` around each row's peak."""
    hists, hits = {}, {}

    def step(freqs):
        plans = _sine_plans(spec, rows, freqs)
        for idx, (r, hist, _) in run_plans(plans, pool):
            hists[freqs[idx]] = hist
            hits[freqs[idx]] = {row: r[row]["stop_hits"]["mean"] for row in rows}
            if on_step is not None:
                on_step(1)

    step(list(spec.freqs))
    coarse = _damping(spec, rows, hists, hits)
    more = sorted({f for r in rows if not coarse[r]["no_peak"]
                   for f in refined(coarse[r]["freqs"], coarse[r]["transmissibility"])})
    if more:
        step(more)
    out = _damping(spec, rows, hists, hits)
    for r in rows:
        out[r]["refined"] = [f for f in more if f in out[r]["freqs"]]
    return out


def damping_test(spec: SeatTestSpec, rows: list[str], jobs: int = 1, scheduler: str | None = None) -> dict:
    """The stepped-sine resonance test alone (:func:`run` runs it with the random test on one pool), refined at
    the resonance."""
    work = sum(p.work() for p in _sine_plans(spec, rows, spec.freqs))
    with Workers(jobs or auto_jobs(work), scheduler) as pool:
        return _sweep(spec, rows, pool)


def run(spec: SeatTestSpec, jobs: int = 1, on_step=None, scheduler: str | None = None) -> SeatTestResult:
    """Both tests for ``spec`` (checked first), every run on one pool of workers (``jobs``, 0: auto, or
    ``scheduler``: :class:`mrseat.workers.Workers`); ``on_step(1)`` after each class-operator case and each
    sine step."""
    spec.check()
    rows = [spec.controller, REFERENCE] if spec.controller != REFERENCE else [REFERENCE]
    rows_random = rows + [PASSIVE_REF]  # the seat a user would pick instead: tuned on a floor, not on a sine
    res = SeatTestResult(spec)
    cases = [(c, op, spec.scenario(input="iso5007", floor_class=c, mass=mass, duration=spec.duration,
                                   seeds=spec.runs)) for c in spec.classes for op, mass in OPERATORS.items()]
    plans = [CasePlan(sc, rows_random, keep_history_seed=sc.seed) for _, _, sc in cases]
    sine = _sine_plans(spec, rows, spec.freqs)  # run by _sweep; here for the pool's size
    with Workers(jobs or auto_jobs(sum(p.work() for p in plans + sine)), scheduler) as pool:
        for idx, (r, hist, info) in run_plans(plans, pool):
            c, op, sc = cases[idx]
            res.random[(c, op)] = {row: {m: r[row][m] for m in METRICS} for row in rows_random}
            res.info.update({row: {k: v for k, v in info.get(row, {}).items() if k != "tuning"} for row in rows})
            if "tuning" in info.get(PASSIVE_REF, {}):
                t = info[PASSIVE_REF]["tuning"]
                res.info.setdefault(PASSIVE_REF, {})[f"class {c}, {op}"] = {
                    k: t[k] for k in ("frequency", "damping_ratio", "spring_rate", "viscous_damper")}
            if c not in res.inputs:  # the floor does not depend on the operator: the first case of a class
                res.inputs[c] = input_check(c, hist[REFERENCE]["a_floor"], sc.fs, r[REFERENCE]["aw_floor"]["mean"])
            if on_step is not None:
                on_step(1)
        res.damping = _sweep(spec, rows, pool, on_step)
    res.random = {k: res.random[k] for k in ((c, op) for c, op, _ in cases)}
    res.damper = damper_identity(spec.damper)
    return res


def input_check(floor_class: int, a_floor, fs: float, aw_achieved: float) -> dict:
    """The achieved floor against the target of ``floor_class``: the target's a_w [m/s^2] (its PSD weighted by Wk
    and integrated), the achieved a_w (``aw_achieved``, the mean over runs), and the PSD of one run's floor
    acceleration ``a_floor`` [m/s^2] sampled at ``fs`` [Hz] (Welch, 8 s segments) beside the target PSD
    [(m/s^2)^2/Hz]."""
    f_t = np.linspace(0.05, 100.0, 40_000)
    target = iso5007_psd(f_t, floor_class)
    aw_target = float(np.sqrt(trapezoid(target * wk_weighting(f_t) ** 2, f_t)))
    a = np.asarray(a_floor, float)
    f, p = welch(a - a.mean(), fs=fs, nperseg=min(len(a), int(8 * fs)))
    keep = (f >= 0.5) & (f <= 10.0)
    return {"f": f[keep].tolist(), "psd": p[keep].tolist(), "target": iso5007_psd(f[keep], floor_class).tolist(),
            "aw_target": aw_target, "aw_achieved": float(aw_achieved)}


def damper_identity(damper: str) -> dict:
    """Which damper was tested: its name, the file it was read from and that file's SHA-256, its current range
    [A], and its force [N] at 0 A and at I_max over a stroke's velocities (:func:`mrseat.design.damper_spec`)."""
    origin, raw = presets.source("damper", damper)
    dp = BoucWenParams.preset(damper)
    return {"name": Path(str(damper)).stem, "file": origin, "sha256": hashlib.sha256(raw).hexdigest(),
            "current_range_A": [0.0, dp.current_max], **damper_spec(dp)}


def steps(spec: SeatTestSpec) -> int:
    """How many ``on_step`` calls :func:`run` makes before the damping test's refinement (for a progress bar;
    the refinement adds up to :data:`REFINE` a row)."""
    return len(spec.classes) * len(OPERATORS) + len(spec.freqs)


def _pm(d: dict, fmt: str = ".3f") -> str:
    return f"{d['mean']:{fmt}} ± {d['sd']:{fmt}}"


def _verdict(value: float, limit: float | None) -> str:
    if limit is None:
        return "not applied"
    return "pass" if value <= limit else "FAIL"


def _write_data(res: SeatTestResult, out: Path, stamp: str, command: list[str] | None) -> None:
    """``results.json`` (every figure with its runs) and ``seat_test.csv`` (one row per metric) in ``out``, with
    the time ``stamp`` and the ``command`` that ran the test."""
    spec = res.spec
    data = {"format": "mrseat-seat-test/1", "created": stamp, "mrseat": __version__, "command": command,
            "spec": {**asdict(spec), "classes": list(spec.classes), "freqs": list(spec.freqs)},
            "operators_kg": OPERATORS, "controllers": res.info,
            "random": [{"class": c, "operator": op, "mass_kg": OPERATORS[op], "row": row, **vals}
                       for (c, op), by_row in res.random.items() for row, vals in by_row.items()],
            "damping": res.damping, "inputs": {str(c): d for c, d in res.inputs.items()}, "damper": res.damper}
    (out / "results.json").write_text(json.dumps(data, indent=2) + "\n")
    with open(out / "seat_test.csv", "w") as fh:
        fh.write("test,class,operator,mass [kg],controller,metric,unit,mean,sd,runs\n")
        units = {"seat_factor_surface": "-", "aw_surface": "m/s^2", "seat_factor": "-", "aw_seat": "m/s^2",
                 "aw_floor": "m/s^2", "aw_operator": "m/s^2",
                 "vdv_operator": "m/s^1.75", "travel_rms": "m", "travel_peak": "m", "stop_hits": "-",
                 "current_mean": "A"}
        for (c, op), by_row in res.random.items():
            for row, vals in by_row.items():
                for m, v in vals.items():
                    fh.write(f"random,{c},{op},{OPERATORS[op]:g},{row},{m},{units[m]},{v['mean']:.6g},{v['sd']:.6g},"
                             f"{len(v['values'])}\n")
        for row, d in res.damping.items():
            for f, tr in zip(d["freqs"], d["transmissibility"]):
                fh.write(f"damping,,heavy,{OPERATORS['heavy']:g},{row},transmissibility at {f:g} Hz,-,{tr:.6g},,1\n")


def _damping_section(res: SeatTestResult) -> list[str]:
    """The report's damping test: per seat its resonance, the transmissibility there and the verdict."""
    spec, ctrl = res.spec, res.spec.controller
    L = ["## 2. Damping test: transmissibility at resonance", "",
         "Seat-surface over platform acceleration at the excitation frequency (fundamental); acceptance: "
         + (f"peak transmissibility ≤ {spec.transmissibility_limit:g}." if spec.transmissibility_limit
            else "no limit given (--transmissibility-limit)."), "",
         "| seat | resonance [Hz] | transmissibility at resonance | end-stop hits at resonance | frequencies run "
         "| verdict |", "|---|---:|---:|---:|---|---|"]
    for row, d in res.damping.items():
        edge = " (at the end of the range)" if d["at_edge"] else ""
        if d["no_peak"]:
            edge = f" (no resonance peak: at most {NO_PEAK:g} throughout)"
        verdict = _verdict(d["t_res"], spec.transmissibility_limit) if row == ctrl else ""
        k = d["freqs"].index(d["f_res"])
        hits = d.get("stop_hits", [float("nan")] * len(d["freqs"]))[k]
        ran = f"{len(d['freqs'])}" + (f" ({len(d['refined'])} added around the peaks)" if d.get("refined") else "")
        L.append(f"| `{row}` | {d['f_res']:g}{edge} | {d['t_res']:.3f} | {hits:.1f} | {ran} | {verdict} |")
    return L


def write_report(res: SeatTestResult, out: Path, command: list[str] | None = None) -> list[Path]:
    """``report.md`` (the report to file), ``results.json``, ``seat_test.csv``, ``seat_factor.png`` and
    ``transmissibility.png`` in ``out`` (an existing folder)."""
    out = Path(out)
    spec = res.spec
    ctrl = spec.controller
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    _write_data(res, out, stamp, command)
    _plots(res, out)
    L = [f"# ISO 5007 seat test (simulated): `{ctrl}` on damper `{spec.damper}`, seat `{spec.seat}`", "",
         f"Generated {stamp} by mrseat {__version__}" + (f": `{' '.join(command)}`" if command else "") + ".", "",
         "A simulation of the laboratory test, not a certificate: the seat, the operator and the damper are the "
         "models of mrseat (docs/modelling.md); what of ISO 5007 is followed and what is assumed is listed at the "
         "end.", "", "## Test conditions", "",
         "| item | value |", "|---|---|",
         f"| controller | `{ctrl}` (references: the same seat passive at 0 A; `passive-ref`, the best linear "
         "passive seat of the same stroke, tuned per class and person) |",
         f"| damper, seat, person | `{spec.damper}`, `{spec.seat}`, `{spec.person}` |",
         *_damper_rows(res.damper),
         f"| driver lag | {'scenario default' if spec.tau is None else f'{spec.tau * 1e3:g} ms'} |",
         f"| test persons | light {OPERATORS['light']:g} kg, heavy {OPERATORS['heavy']:g} kg (person model "
         f"`{spec.person}`) |",
         f"| input classes | {', '.join(str(c) for c in spec.classes)} (ISO 5007 floor PSDs) |",
         f"| runs | {spec.runs} per class and person, {spec.duration:g} s each, sampled at {spec.fs:g} Hz |",
         f"| damping test | heavy operator, sine {spec.amplitude * 1e3:g} mm amplitude at {len(spec.freqs)} "
         f"frequencies {min(spec.freqs):g}-{max(spec.freqs):g} Hz |", "",
         *_input_section(res),
         "## 1. Simulated input vibration: SEAT factor", "",
         "SEAT = a_w,seat / a_w,floor (ISO 2631-1 Wk) at the seat surface (SEAT frame: on the suspended frame), "
         "mean ± sd over the runs; a_w and VDV of the operator; "
         "acceptance: " + (f"SEAT ≤ {spec.seat_limit:g}." if spec.seat_limit else "no limit given (--seat-limit)."),
         "",
         "| class | person | seat | SEAT | SEAT frame | a_w floor [m/s²] | a_w surface [m/s²] | a_w operator [m/s²] | "
         "VDV operator [m/s^1.75] | travel rms [mm] | end-stop hits | verdict |",
         "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|", *_seat_rows(res)]
    L += ["", "![SEAT factor per class and person](seat_factor.png)", "", *_damping_section(res)]
    L += ["", "![Transmissibility](transmissibility.png)", "",
          "## What of ISO 5007 this follows, and what is assumed", ""]
    doc = __doc__.split("What could be verified and what is assumed")[1]
    body = doc.split(":\n", 1)[1].strip()
    L += [ln[2:] if ln.startswith("  ") else ln for ln in body.splitlines()]
    L += ["", "Files: `results.json` (every figure with its runs), `seat_test.csv` (one row per metric), "
          "`input_psd.png`, `seat_factor.png`, `transmissibility.png`.", ""]
    (out / "report.md").write_text("\n".join(L))
    return [out / n for n in ("report.md", "results.json", "seat_test.csv", "input_psd.png", "seat_factor.png",
                              "transmissibility.png")]


def _seat_rows(res: SeatTestResult) -> list[str]:
    """Section 1's table rows: SEAT, a_w, VDV, travel and hits per class, person and row, the verdict on the
    tested controller's."""
    spec, L = res.spec, []
    for (c, op), by_row in res.random.items():
        for row, v in by_row.items():
            label = f"`{row}`" + (" (reference, 0 A)" if row == REFERENCE and row != spec.controller else "")
            verdict = _verdict(v["seat_factor_surface"]["mean"], spec.seat_limit) if row == spec.controller else ""
            L.append(f"| {c} | {op} ({OPERATORS[op]:g} kg) | {label} | {_pm(v['seat_factor_surface'])} | "
                     f"{_pm(v['seat_factor'], '.2f')} | "
                     f"{_pm(v['aw_floor'])} | {_pm(v['aw_surface'])} | {_pm(v['aw_operator'])} | "
                     f"{_pm(v['vdv_operator'])} | {v['travel_rms']['mean'] * 1e3:.1f} | "
                     f"{v['stop_hits']['mean']:.1f} | {verdict} |")
    return L


def _damper_rows(d: dict) -> list[str]:
    """The test conditions' rows that say which damper was tested."""
    if not d:
        return []
    forces = ", ".join(f"{r['velocity_m_s']:g} m/s: {r['force_0A_N']:g} / {r['force_Imax_N']:g} N"
                       for r in d["stroke_velocity_forces"])
    return [f"| damper file | `{d['file']}`, SHA-256 `{d['sha256'][:16]}…` (in full in results.json) |",
            f"| damper current range | {d['current_range_A'][0]:g}–{d['current_range_A'][1]:g} A |",
            f"| damper force at 0 A / at I_max | {forces} |"]


def _input_section(res: SeatTestResult) -> list[str]:
    """Section 0: the floor each class was run on against the class's target."""
    if not res.inputs:
        return []
    L = ["## 0. Input check: the simulated floor against the class target", "",
         "The target is the class's floor PSD (DOMAIN.md section 2); its a_w is that PSD weighted by Wk and "
         "integrated. The achieved a_w is the mean over the runs, the achieved PSD one run's (Welch, 8 s segments). "
         "No tolerance is applied: the standard's tolerance band could not be checked here.", "",
         "| class | target a_w [m/s²] | achieved a_w [m/s²] | deviation |", "|---|---:|---:|---:|"]
    for c, d in res.inputs.items():
        L.append(f"| {c} | {d['aw_target']:.3f} | {d['aw_achieved']:.3f} | "
                 f"{100 * (d['aw_achieved'] / d['aw_target'] - 1):+.1f} % |")
    return L + ["", "![Input PSD against the class targets](input_psd.png)", ""]


def _plots(res: SeatTestResult, out: Path) -> None:
    import matplotlib  # here, not at the top: a second to import, needed only when a report is written

    matplotlib.use("Agg")
    # matplotlib only when a figure is drawn (about 0.5 s to import)
    import matplotlib.pyplot as plt

    _plot_input(plt, res, out / "input_psd.png")
    _plot_seat_factor(plt, res, out / "seat_factor.png")
    _plot_damping(plt, res, out / "transmissibility.png")


def _plot_input(plt, res: SeatTestResult, path: Path) -> None:
    """``input_psd.png`` at ``path``: each class's achieved floor PSD against its target (``plt``: pyplot)."""
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for j, (c, d) in enumerate(res.inputs.items()):
        col = ("#1f77b4", "#ff7f0e", "#2ca02c")[j % 3]
        ax.semilogy(d["f"], d["psd"], color=col, lw=0.9, label=f"class {c}, achieved (one run)")
        ax.semilogy(d["f"], d["target"], color=col, lw=1.6, ls="--", label=f"class {c}, target")
    ax.set(xlabel="frequency [Hz]", ylabel="floor acceleration PSD [(m/s²)²/Hz]",
           title="ISO 5007 input: achieved floor PSD against the class target")
    if res.inputs:
        peak = max(max(d["target"]) for d in res.inputs.values())
        ax.set_ylim(peak * 1e-4, peak * 5)
        ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    save_figure(fig, path)


def _plot_seat_factor(plt, res: SeatTestResult, path: Path) -> None:
    """``seat_factor.png`` at ``path``: SEAT at the seat surface per class and person, a bar per row."""
    rows = list(next(iter(res.random.values()))) if res.random else list(res.damping)
    cases = list(res.random)
    fig, ax = plt.subplots(figsize=(max(6.0, 1.3 * len(cases) + 2), 4.2))
    w = 0.8 / len(rows)
    x = np.arange(len(cases))
    for i, row in enumerate(rows):
        m = [res.random[c][row]["seat_factor_surface"]["mean"] for c in cases]
        sd = [res.random[c][row]["seat_factor_surface"]["sd"] for c in cases]
        ax.bar(x + (i - (len(rows) - 1) / 2) * w, m, w, yerr=sd, capsize=3,
               label=row + (" (0 A)" if row == REFERENCE else ""))
    if res.spec.seat_limit:
        ax.axhline(res.spec.seat_limit, color="k", ls="--", lw=1, label=f"limit {res.spec.seat_limit:g}")
    ax.axhline(1.0, color="grey", lw=0.6)
    ax.set_xticks(x, [f"class {c}\n{op} {OPERATORS[op]:g} kg" for c, op in cases])
    ax.set(ylabel="SEAT factor [-]", title="ISO 5007 simulated input: SEAT (mean ± sd over runs)")
    ax.legend(fontsize=8)
    ax.grid(True, axis="y", alpha=0.3)
    save_figure(fig, path)


def _plot_damping(plt, res: SeatTestResult, path: Path) -> None:
    """``transmissibility.png`` at ``path``: the damping test's transmissibility per row, its resonance marked."""
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for row in res.damping:
        d = res.damping[row]
        ax.plot(d["freqs"], d["transmissibility"], "o-", ms=3, label=row + (" (0 A)" if row == REFERENCE else ""))
        ax.plot([d["f_res"]], [d["t_res"]], "kx")
    if res.spec.transmissibility_limit:
        ax.axhline(res.spec.transmissibility_limit, color="k", ls="--", lw=1, label="limit")
    ax.axhline(1.0, color="grey", lw=0.6)
    ax.set_xscale("log")
    ax.set(xlabel="frequency [Hz]", ylabel="transmissibility, seat surface / platform [-]",
           title=f"damping test: heavy operator, {res.spec.amplitude * 1e3:g} mm sine")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    save_figure(fig, path)
