"""``mrseat design``: the MR seat designed for control -- which damper, spring and seat make it beat the seat a user
would pick instead (issue 26).

    result = design_study(study, off=(0.02, 0.1), spread=(1.0,), spring=(1.0, 2.0), friction=(1.0,),
                          law="fw-sky-adapt", out=..., trials=40)

Every design is a damper and a seat derived from the study's own (the realistic presets' MR damper and seat by
default), run on every case of the study (floors x operators):

- **off-state scale** ``off``: the damper's force at 0 A, alpha(0) z_sat and c0(0), times ``off`` (the constant
  terms of its quadratics);
- **force-range scale** ``spread``: the current-controlled part (the I and I^2 terms of c0 and alpha) times
  ``spread``: how much force the coil adds between 0 A and I_max;
- **seat spring scale** ``spring``: the suspension spring ks times ``spring`` (the ride frequency moves by its
  square root; the weight adjustment keeps the seat at mid-ride whatever the rate);
- **friction scale** ``friction``: the guide and linkage friction times ``friction``.

The weight adjustment's range is not a design variable here: the model is linear about mid-ride, where the
adjustment's preload puts every operator in the range (its range only refuses the others); the stroke is the
study's (``--seat`` with another file changes it).

Per design and case it runs three rows: ``passive-ref`` (the best linear passive seat of the same stroke,
frame, cushion and friction, tuned per case), ``passive-best`` (the same MR seat at its best constant current)
and the law. With ``trials`` the law is **re-tuned per design** (:func:`mrseat.tune.tune` on the design's cases,
the twin float law's space, objective ``tune_objective`` against passive-ref, on the same Dask pool as every
tune) and its tuned parameters run as the row; without, the law's shipped preset. Tuning (passive-best,
passive-ref, the law) uses the cases' tuning seeds; the rows are reported on the study's seeds.

The **recommended** design is the one whose law reaches the lowest worst-case a_w ratio to passive-ref over the
cases, among those with no more end-stop hits than passive-ref in any case (the lowest worst case if none has);
``beats_passive_ref`` says whether it beats passive-ref in every case with no more hits (when it does not, no
design of the sweep does, and the command says so: the presets written are then the closest design's, not a
recommendation). It is written
as a damper preset (``recommended_damper.json``), a seat preset (``recommended_seat.json``) and, re-tuned, the
law preset (``recommended_law.json``), which ``mrseat simulate --damper/--seat`` and ``--param NAME.preset=``
take; ``design.json`` gives the damper's specification as a supplier builds to it (:func:`damper_spec`).

Writes ``design.csv`` (one row per design, case and row), ``design.json``, ``design.png`` and the presets.
"""
from __future__ import annotations

import csv
import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .controllers import ControllerSpec, law_parameters
from .controllers.c_chain import FW_TWINS
from .errors import InputError
from .models.bouc_wen import BoucWenParams
from .models.plant import force_envelope
from .models.seat import SeatParams
from .outputs import save_figure
from .simulate import CasePlan, RunMemo, run_plans
from .study import Case, Study
from .workers import Workers, auto_jobs

DESIGN_SWEEP_STEP = 0.25  # A
ROWS = ("passive-ref", "passive-best")
METRICS = ("aw_operator", "vdv_operator", "seat_factor_surface", "travel_rms", "stop_hits", "seat_factor",
           "current_mean")
#: the velocities [m/s] of the damper's specification (its force at 0 A and at I_max)
SPEC_VELOCITIES = (0.02, 0.05, 0.1, 0.2, 0.3, 0.5)


class DesignError(InputError):
    """A design study that cannot run as asked (one line)."""


@dataclass(frozen=True)
class Design:
    """One damper and seat design: scales of the off-state force, the force range, the seat spring and the
    seat's friction."""

    off: float
    spread: float
    spring: float
    friction: float = 1.0

    @property
    def name(self) -> str:
        """The design's name, e.g. ``off0.25-range1-spring0.7-friction1``."""
        return f"off{self.off:g}-range{self.spread:g}-spring{self.spring:g}-friction{self.friction:g}"

    def damper(self, base: BoucWenParams) -> BoucWenParams:
        """The damper of this design: ``base`` with its off-state terms scaled by ``off`` and its current terms by
        ``spread``.
        """
        c0, al = base.c0_poly, base.alpha_poly
        return base.with_(c0_poly=(c0[0] * self.off, c0[1] * self.spread, c0[2] * self.spread),
                          alpha_poly=(al[0] * self.off, al[1] * self.spread, al[2] * self.spread),
                          name=f"{base.name}-{self.name}")

    def seat(self, base: SeatParams) -> SeatParams:
        """The seat of this design: ``base`` with its spring rate scaled by ``spring`` and its friction by
        ``friction``."""
        return base.with_(ks=base.ks * self.spring, friction=base.friction * self.friction,
                          name=f"{base.name}-spring{self.spring:g}-friction{self.friction:g}")


def _check_scales(name: str, values, zero: bool = False) -> tuple[float, ...]:
    vals = tuple(float(v) for v in values)
    lo_ok = (lambda v: v >= 0.0) if zero else (lambda v: v > 0.0)
    if not vals or not all(math.isfinite(v) and lo_ok(v) and v <= 10.0 for v in vals):
        rng = "[0, 10]" if zero else "(0, 10]"
        raise DesignError(f"--{name} needs scales in {rng}, got {', '.join(map(str, values)) or 'none'}")
    return vals


def damper_spec(dp: BoucWenParams, velocities=SPEC_VELOCITIES) -> dict:
    """The damper as a supplier builds to it: the force [N] at 0 A and at I_max at each velocity [m/s] of a
    steady stroke (the hysteresis at its saturation, the stiffness term at mid-stroke), and the response time
    [s] (the coil driver's time constant: 63 % of a current step; the fluid's own is below a millisecond)."""
    zs = dp.z_sat
    rows = []
    for v in velocities:
        lo, hi = force_envelope(dp, 0.0, 1e3 * v, zs)
        rows.append({"velocity_m_s": v, "force_0A_N": round(lo, 1), "force_Imax_N": round(hi, 1)})
    return {"current_max_A": dp.current_max, "response_time_s": dp.tau, "coil_resistance_ohm": dp.coil_resistance,
            "stroke_velocity_forces": rows}


def _cases(study: Study, d: Design, out: Path) -> list[Case]:
    """The study's cases on design ``d`` (its damper and seat files written under ``out``)."""
    cases = []
    for case in study.cases:
        sc0 = case.scenario
        dfile = out / "dampers" / f"{d.name}.json"
        if not dfile.exists():
            dfile.write_text(json.dumps(d.damper(BoucWenParams.preset(sc0.damper)).to_dict(), indent=2) + "\n")
        sfile = out / "seats" / f"{d.name}-{Path(str(sc0.seat)).stem}.json"
        if not sfile.exists():
            sfile.write_text(json.dumps(d.seat(SeatParams.preset(sc0.seat)).to_dict(), indent=2) + "\n")
        cases.append(Case(case.name, sc0.replace(damper=str(dfile), seat=str(sfile)).validate()))
    return cases


def design_study(study: Study, off, spread, spring, law: str, out: Path, jobs: int = 2, progress=None,
                 scheduler: str | None = None, journal: Path | None = None, friction=(1.0,), trials: int = 0,
                 tune_objective: str = "comfort-worst", say=None) -> dict:
    """Run every design on every case of ``study``; returns the summary written to ``design.json``.

    With ``trials``, the law is re-tuned per design first (a tune folder per design under ``out/tunes``, resumed
    when run again). Every (design, case) comparison then runs on one pool of workers (``jobs`` local Dask
    workers or ``scheduler``, :class:`mrseat.workers.Workers`), all at once. With a ``journal`` (a JSON-lines
    file), each finished comparison is appended to it as it completes, and one already there (from an
    interrupted run of the same study) is not run again: an interrupted design study resumes. ``progress(done,
    total)`` after each run; ``say(line)`` for each design's tune."""
    off, spread = _check_scales("off", off, zero=True), _check_scales("range", spread)
    spring, friction = _check_scales("spring", spring), _check_scales("friction", friction, zero=True)
    designs = [Design(o, r, k, f) for o in off for r in spread for k in spring for f in friction]
    if len(designs) > 200:
        raise DesignError(f"{len(designs)} designs: at most 200 in one study")
    if trials and law not in FW_TWINS and law not in _float_laws():
        raise DesignError(f"--trials re-tunes a comfort law: {law} has no search space (use fw-sky-adapt, "
                          f"sky-adapt, lqg, ...)")
    out.mkdir(parents=True, exist_ok=True)
    (out / "dampers").mkdir(exist_ok=True)
    (out / "seats").mkdir(exist_ok=True)
    cases = {d.name: _cases(study, d, out) for d in designs}
    memo = RunMemo()  # passive-ref's grid is the same on every design: run once (RunMemo's docstring)
    plan = None if trials else _Comparisons(study, designs, cases, law, {}, trials, tune_objective, journal)
    size = jobs or (2 if trials else auto_jobs(plan.work()))
    # one pool for the tunes and the comparisons: the workers start (and load the compiled loop) once, and the
    # memo serves every design
    if trials or plan.plans:
        with Workers(size, scheduler) as pool:
            if trials:
                tuned = _tune_designs(study, designs, cases, law, trials, out, pool, tune_objective, say, memo)
                plan = _Comparisons(study, designs, cases, law, tuned, trials, tune_objective, journal)
            plan.run(pool, memo, progress)
    done, todo, run, tuned = plan.done, plan.todo, plan.run_list, plan.tuned
    rows = _rows(study, designs, done, law)
    summary = _summarise(designs, study, rows, law, tuned)
    summary["runs"] = {"this_run": plan.total, "from_journal": len(todo) - len(run), "comparisons": len(todo),
                       "memoised": memo.served}
    summary["passive_ref"] = {f"{d}/{c}": v["_passive_ref"] for (d, c), v in done.items() if "_passive_ref" in v}
    _write(out, rows, summary, law, cases)
    return summary


def _rows(study: Study, designs, done: dict, law: str) -> list[dict]:
    """``design.csv``'s rows: each design's case rows (the references and ``law``) from the finished comparisons
    ``done`` ((design, case) -> row -> metrics), with passive-ref's a_w [m/s^2], SEAT and hits beside each."""
    rows = []
    for d in designs:
        for case in study.cases:
            res = done[(d.name, case.name)]
            ref = res["passive-ref"]
            for row in list(ROWS) + [law]:
                rows.append({"design": d.name, "off": d.off, "range": d.spread, "spring": d.spring,
                             "friction": d.friction, "case": case.name, "row": row, **res[row],
                             "ref_aw": ref["aw_operator"], "ref_seat": ref["seat_factor_surface"],
                             "ref_hits": ref["stop_hits"]})
    return rows


def _tune_designs(study: Study, designs, cases: dict, law: str, trials: int, out: Path, pool: Workers,
                  objective: str, say, memo) -> dict:
    """The law re-tuned on each design's cases (``trials`` trials, ``objective``; a tune folder per design under
    ``out/tunes``, resumed when run again) on ``pool``'s workers; ``{design: parameters}``. ``say(line)`` after
    each; ``memo``: the study's :class:`mrseat.simulate.RunMemo`."""
    # optuna on first use: the tune module imports it only to tune
    from .tune import tune

    twin = FW_TWINS.get(law, law)
    # each design's search starts from the shipped preset (the law's defaults): a few trials then refine
    # what already works instead of starting blind
    start = [law_parameters(twin)]
    address = None if pool.local else pool.client.scheduler.address
    tuned = {}
    for d in designs:
        tdir = out / "tunes" / d.name
        sub = Study(f"{study.name}: {d.name}", cases[d.name], [], {}, {})
        t = tune(sub, twin, trials, tdir, workers=pool.size, scheduler=address, objective=objective,
                 reference="passive-ref", start=start, memo=memo)
        tuned[d.name] = t["chosen"]["params"] if t.get("chosen") else {}
        if say:
            ch = t.get("chosen") or {}
            say(f"  {d.name}: {twin} tuned, {objective} x {ch.get(objective + '_ratio', float('nan')):.3f}"
                " on the tuning seeds")
    return tuned


class _Comparisons:
    """Every (design, case) comparison of a design study, those in the ``journal`` left out (the journal of
    the same setup: :func:`_setup_key`); :meth:`run` runs the rest and appends each to the journal."""

    def __init__(self, study: Study, designs, cases: dict, law: str, tuned: dict, trials: int, objective: str,
                 journal: Path | None):
        self.tuned, self.journal = tuned, journal
        self.key = _setup_key(study, designs, law, trials, objective, tuned)
        self.done = _read_journal(journal, self.key)
        self.todo = []
        for d in designs:
            spec = ControllerSpec(law, law, dict(tuned.get(d.name, {})))
            for case in cases[d.name]:
                self.todo.append((d.name, case, case.scenario, list(ROWS) + [law], {law: spec}))
        self.run_list = [t for t in self.todo if (t[0], t[1].name) not in self.done]
        self.plans = [CasePlan(sc, rows, specs, keep_history_seed=-1, sweep_step=DESIGN_SWEEP_STEP)
                      for _, _, sc, rows, specs in self.run_list]
        self.total = sum(p.total for p in self.plans)

    def work(self) -> float:
        """The comparisons' estimated CPU time [s] (:meth:`mrseat.simulate.CasePlan.work`)."""
        return sum(p.work() for p in self.plans)

    def run(self, pool: Workers, memo, progress=None) -> None:
        """Run the comparisons on ``pool`` with ``memo``; ``progress(done, total)`` after each run."""
        count = 0

        def tick():
            nonlocal count
            count += 1
            if progress:
                progress(count, self.total)

        for idx, (res, _, info) in run_plans(self.plans, pool, on_done=tick, memo=memo):
            dname, case = self.run_list[idx][0], self.run_list[idx][1]
            entry = {"key": self.key, "design": dname, "case": case.name,
                     "rows": {row: {m: res[row][m]["mean"] for m in METRICS} for row in res},
                     "passive_ref": {k: info["passive-ref"]["tuning"][k] for k in
                                     ("frequency", "damping_ratio", "spring_rate", "viscous_damper")}}
            self.done[(dname, case.name)] = entry["rows"] | {"_passive_ref": entry["passive_ref"]}
            if self.journal is not None:
                with self.journal.open("a") as fh:
                    fh.write(json.dumps(entry) + "\n")


def _float_laws():
    # the tune's spaces (optuna is imported by tune() only)
    from .tune import SPACES

    return SPACES


def _setup_key(study: Study, designs, law: str, trials: int, objective: str, tuned: dict) -> str:
    """What a journal's lines must have been made by: the cases' scenarios, the designs, the law and its tuning."""
    doc = {"cases": [[c.name, c.scenario.to_dict()] for c in study.cases], "designs": [d.name for d in designs],
           "law": law, "sweep": DESIGN_SWEEP_STEP, "trials": trials, "objective": objective, "tuned": tuned}
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _read_journal(journal: Path | None, key: str) -> dict:
    """The comparisons a journal holds for this setup: ``(design, case) -> {row: metrics}``; a journal of
    another setup is refused (one line)."""
    done: dict = {}
    if journal is None or not journal.exists():
        return done
    for n, line in enumerate(journal.read_text(errors="replace").splitlines(), 1):
        if not line.strip():
            continue
        try:
            e = json.loads(line)
            k, d, c, rows = e["key"], e["design"], e["case"], e["rows"]
        except (ValueError, KeyError, TypeError):
            continue  # a line cut by a kill: that comparison runs again
        if k != key:
            raise DesignError(f"{journal} holds another design study (line {n}); use another --out or remove it")
        done[(d, c)] = rows | ({"_passive_ref": e["passive_ref"]} if "passive_ref" in e else {})
    return done


def _summarise(designs, study, rows, law, tuned) -> dict:
    per = []
    for d in designs:
        lawrows = [r for r in rows if r["design"] == d.name and r["row"] == law]
        ok = all(r["stop_hits"] <= r["ref_hits"] + 1e-9 for r in lawrows)
        ratio = {row: [r["aw_operator"] / r["ref_aw"] for r in rows if r["design"] == d.name and r["row"] == row]
                 for row in list(ROWS) + [law]}
        seat = [r["seat_factor_surface"] / r["ref_seat"] for r in lawrows]
        per.append({"design": d.name, "off": d.off, "range": d.spread, "spring": d.spring, "friction": d.friction,
                    "aw_vs_passive_ref": {row: {"mean": float(np.mean(v)), "worst": float(np.max(v))}
                                          for row, v in ratio.items()},
                    "seat_vs_passive_ref_worst": float(np.max(seat)),
                    "law_hits_within_passive_ref": ok, "law_params": tuned.get(d.name, {})})
    feasible = [p for p in per if p["law_hits_within_passive_ref"]] or per
    best = dict(min(feasible, key=lambda p: p["aw_vs_passive_ref"][law]["worst"]))
    # a design is worth recommending only if its law beats passive-ref in every case with no more hits
    best["beats_passive_ref"] = bool(best["law_hits_within_passive_ref"] and best["aw_vs_passive_ref"][law]["worst"] < 1)
    return {"law": law, "cases": [c.name for c in study.cases], "designs": per, "recommended": best,
            "base": {"damper": study.cases[0].scenario.damper, "seat": study.cases[0].scenario.seat},
            "tuning": {"sweep_step_A": DESIGN_SWEEP_STEP, "law_retuned": bool(tuned)}}


def _write(out: Path, rows, summary, law, cases) -> None:
    head = ["design", "off", "range", "spring", "friction", "case", "row", "aw_operator [m/s^2]",
            "vdv_operator [m/s^1.75]", "seat_factor_surface [1]", "travel_rms [mm]", "stop_hits [1]",
            "current_mean [A]", "passive-ref aw [m/s^2]", "aw vs passive-ref [1]", "passive-ref stop_hits [1]"]
    with (out / "design.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(head)
        for r in rows:
            w.writerow([r["design"], r["off"], r["range"], r["spring"], r["friction"], r["case"], r["row"],
                        f"{r['aw_operator']:.5g}", f"{r['vdv_operator']:.5g}", f"{r['seat_factor_surface']:.4g}",
                        f"{1e3 * r['travel_rms']:.4g}", f"{r['stop_hits']:.3g}", f"{r['current_mean']:.4g}",
                        f"{r['ref_aw']:.5g}", f"{r['aw_operator'] / r['ref_aw']:.4f}", f"{r['ref_hits']:.3g}"])
    best = summary["recommended"]["design"]
    dp = BoucWenParams.preset(str(out / "dampers" / f"{best}.json"))
    summary["recommended"]["damper_spec"] = damper_spec(dp.with_(tau=cases[best][0].scenario.damper_params().tau))
    (out / "recommended_damper.json").write_text((out / "dampers" / f"{best}.json").read_text())
    (out / "recommended_seat.json").write_text(Path(cases[best][0].scenario.seat).read_text())
    law_file = next((out / "tunes" / best).glob("*.json"), None) if (out / "tunes" / best).is_dir() else None
    for f in sorted((out / "tunes" / best).glob("*.json")) if law_file else []:
        if f.name != "tune.json":  # the law preset the tune wrote
            (out / "recommended_law.json").write_text(f.read_text())
    (out / "design.json").write_text(json.dumps(summary, indent=2) + "\n")
    _plot(out / "design.png", rows, summary, law)


def _plot(path: Path, rows, summary, law) -> None:
    # matplotlib only when a figure is drawn (about 0.5 s to import)
    import matplotlib

    matplotlib.use("Agg")
    # matplotlib only when a figure is drawn (about 0.5 s to import)
    import matplotlib.pyplot as plt

    designs = [d["design"] for d in summary["designs"]]
    cases = summary["cases"]
    fig, ax = plt.subplots(figsize=(max(6.0, 0.9 * len(designs) + 3), 4.2))
    x = np.arange(len(designs))
    for k, (row, col, mk) in enumerate((("passive-best", "tab:gray", "s"), (law, "tab:blue", "o"))):
        for j, c in enumerate(cases):
            ys = [next(r["aw_operator"] / r["ref_aw"] for r in rows if r["design"] == d and r["case"] == c
                       and r["row"] == row) for d in designs]
            ax.plot(x + (k - 0.5) * 0.25, ys, mk, color=col, ms=3, alpha=0.6,
                    label=row if j == 0 else None)
    ax.axhline(1.0, color="tab:brown", lw=1.0, ls="--", label="passive-ref")
    ax.axhline(0.8, color="k", lw=0.6, ls=":", label="goal: 0.8 x passive-ref")
    ax.set_xticks(x)
    ax.set_xticklabels(designs, rotation=30, ha="right", fontsize=7)
    ax.set_ylabel("operator a_w / passive-ref's [-], per case")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title(f"mrseat design: {law} and passive-best against passive-ref, every case", fontsize=10)
    save_figure(fig, path)
