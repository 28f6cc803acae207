"""``mrseat tune``: a law's parameters tuned on a study, with Optuna, evaluated on a Dask cluster.

    result = tune(study, "lqg", trials=60, workers=2, out=Path("tune-lqg"))

What is optimised. Every trial runs the law on every case of the study (scenarios x operators) on the
cases' **tuning seeds** (``Scenario.tuning_seeds``: 1000 above the first seed, never the seeds a report
shows) and scores it against the passive (0 A) seat on the same seeds:

- objective 1: the mean over the cases of a_w / a_w(passive) (``objective="aw"``) or VDV / VDV(passive)
  (``"vdv"``);
- objective 2: the mean over the cases of travel rms / travel rms(passive);
- constraints (feasible when all hold): no more end-stop hits than the passive seat in any case, and,
  when given, travel rms <= ``max_travel`` [m] and coil power <= ``max_power`` [W] in every case.

Optuna's multi-objective TPE sampler (seeded, with the constraints) proposes the trials; the **front** is
the set of feasible trials no other feasible trial beats on both objectives, and the **chosen**
parameters are the feasible trial of lowest objective 1. Optuna is used rather than a hand-written search
(docs/dependencies.md).

How it runs. Each (trial, case, seed) is one Dask task: a ``distributed.LocalCluster`` on 127.0.0.1
with one single-threaded worker process per core by default (BLAS threads pinned to 1), or an existing
cluster (``scheduler="tcp://host:8786"``). As many trials are in flight as there are workers; a trial is
told to Optuna when its last task is back. Trials are stored in a journal file
(``optuna.storages.JournalStorage``) in the output folder as they complete: an interrupted tune, run
again with the same command, resumes from the saved trials (the trials that were running are run again
with the same parameters) and loses none. A journal made by another law, study or objective is refused.

Writes ``trials.csv`` (every trial: parameters, objectives, constraints, state), ``front.csv`` and
``front.png`` (a_w against travel, coil power as colour), ``<law>.json`` (the chosen parameters as a law
preset, format ``mrseat-law/1``, which ``mrseat simulate`` and the firmware configuration take) and
``tune.json`` (what was run).
"""
from __future__ import annotations

import csv
import hashlib
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

from . import __version__
from .controllers import LAW_FORMAT, ControllerSpec, build
from .errors import InputError
from .models.plant import Plant
from .outputs import save_figure
from .scenario import Scenario
from .simulate import CasePlan, cached_excitation, evaluate_run, run_closed_loop, run_plans
from .study import Study
from .workers import Workers, check_address, dask_client

#: "aw" / "vdv": the mean over the cases of the law's operator a_w (VDV) against the reference's; "aw-worst": the
#: worst case's a_w ratio (a law that must beat the reference on every floor); "comfort" / "comfort-worst": the
#: mean (worst) over the cases of the largest of the operator's a_w ratio and 0.8 times the seat surface's a_w
#: and the operator's VDV ratios (what a person feels: the upper body, its shocks and the seat surface; the
#: surface and the VDV held to the reference's where the operator's a_w is at 0.8 of it: issue 26's goals)
OBJECTIVES = ("aw", "vdv", "aw-worst", "comfort", "comfort-worst")
#: the seat surface's and the VDV's weight in the comfort objectives (above)
SURFACE_WEIGHT = 0.8
#: what the law is read against: the same seat at 0 A; the best linear passive seat of the same stroke; or
#: "goals": both seats a user would pick instead, at once -- the ratio of a case is the largest of the law's a_w
#: over GOAL_RATIO x passive-ref's, over passive-best's (the same seat at its best constant current; on the tune's
#: seeds the better of it and the seat at 0 A when that meets passive-ref's end-stop hits within one hit over the
#: tuning runs: passive-best is chosen on seeds of its own, and one hit there on a floor the seat at 0 A rides best
#: made it a constant current twice as bad, a target the law met while losing to 0 A on the seeds a report shows), and (comfort)
#: its seat surface's a_w and VDV over passive-ref's: at most 1 where the case meets every goal of docs/seat.md
REFERENCES = ("passive", "passive-ref", "goals")
#: the goal against passive-ref on every floor (operator a_w): 0.8 of it
GOAL_RATIO = 0.8
SEEDS_DEFAULT = 2
DURATION_DEFAULT = 20.0  # s per tuning run

#: the search space per law: name -> (low, high, log, unit)
SPACES: dict[str, dict[str, tuple[float, float, bool, str]]] = {
    "lqg": {"r": (1e-8, 1e-4, True, "1/N^2"), "q_travel": (1.0, 1e7, True, "1/m^2"),
            "f_corner": (0.05, 1.0, True, "Hz"), "play": (0.0, 0.2e-3, False, "m")},
    "skyhook-lc": {"c_sky": (300.0, 20000.0, True, "N s/m"), "f_corner": (0.05, 1.0, True, "Hz"),
                   "play": (0.0, 0.2e-3, False, "m")},
    # the adaptive skyhook on the seat as built: three bands of the floor's severity (the deflection's running
    # rms), an end zone, gains for an 80 kg operator that follow the suspended mass (controllers.comfort.
    # Adaptation); sev_ratio makes sev_2 = sev_1 sev_ratio; the first band's gain from 0 (with the idle rule, the
    # seat at 0 A on the smoothest floors)
    "sky-adapt": {"c_sky": (0.0, 300.0, False, "N s/m"), "c_sky_2": (1.0, 5000.0, True, "N s/m"),
                   "c_sky_3": (1.0, 8000.0, True, "N s/m"), "c_rel": (0.0, 1500.0, False, "N s/m"),
                   "c_rel_2": (0.0, 2000.0, False, "N s/m"), "c_rel_3": (0.0, 3000.0, False, "N s/m"),
                   "sev_1": (0.002, 0.02, True, "m"),
                   "sev_ratio": (1.2, 4.0, False, "1"), "t_sev": (0.5, 5.0, True, "s"),
                   "x_stop": (0.025, 0.045, False, "m"), "a_end": (0.2, 20.0, True, "m/s^2"),
                   "g_end": (30.0, 20000.0, True, "kg/m"), "f_corner": (0.05, 1.0, True, "Hz"),
                   "play": (0.0, 0.2e-3, False, "m")},
    "hybrid-lc": {"c_sky": (300.0, 20000.0, True, "N s/m"), "c_gnd": (10.0, 10000.0, True, "N s/m"),
                  "a": (0.0, 1.0, False, "1"), "f_corner": (0.05, 1.0, True, "Hz"),
                  "play": (0.0, 0.2e-3, False, "m")},
    "adrc-sky": {"b0": (20.0, 400.0, True, "(m/s^2)/kN"), "w0": (30.0, 3000.0, True, "rad/s"),
                 "c_ref": (300.0, 20000.0, True, "N s/m"), "gamma": (0.0, 1.0, False, "1"),
                 "f_corner": (0.05, 1.0, True, "Hz"), "play": (0.0, 0.2e-3, False, "m")},
    "skyhook": {"c_sky": (300.0, 20000.0, True, "N s/m"), "f_corner": (0.05, 1.0, True, "Hz")},
}
METRICS = ("aw_operator", "vdv_operator", "aw_surface", "travel_rms", "stop_hits", "coil_power")


class TuneError(InputError):
    """A tune that cannot run as asked (one line)."""


def evaluate(case: dict, law: str, params: dict, seed: int) -> dict:
    """One run: ``law`` with ``params`` on the scenario ``case`` (a Scenario dict) and ``seed``; the metrics
    the tune scores. A Dask task: a plain function of plain data."""

    sc = Scenario.from_dict(case)
    ctrl = build(ControllerSpec(law, law, dict(params)), sensing=sc.sensing,
                 current_max=sc.damper_params().current_max)
    ctx = sc.context()
    plant = Plant(cached_excitation(sc, seed), ctx.seat, ctx.damper)
    m = evaluate_run(sc, run_closed_loop(sc, ctrl, seed, plant=plant))
    return {k: float(m[k]) for k in METRICS}


@dataclass
class TuneSetup:
    """What a tune runs: the law, its space, the tuning cases and seeds, the objective and constraints."""

    law: str
    cases: list[tuple[str, dict]]
    seeds: list[int]
    objective: str = "aw"
    max_travel: float | None = None
    max_power: float | None = None
    space: dict = field(default_factory=dict)
    reference: str = "passive"

    def key(self) -> str:
        """A hash of everything that makes trials comparable (a journal from another setup is refused)."""
        d = {"law": self.law, "cases": self.cases, "seeds": self.seeds, "objective": self.objective,
             "max_travel": self.max_travel, "max_power": self.max_power,
             "space": {k: list(v) for k, v in self.space.items()}}
        if self.reference != "passive":
            d["reference"] = self.reference
        return hashlib.sha256(json.dumps(d, sort_keys=True, default=str).encode()).hexdigest()[:16]


def setup_from_study(study: Study, law: str, seeds: int = SEEDS_DEFAULT, duration: float | None = DURATION_DEFAULT,
                     objective: str = "aw", max_travel: float | None = None,
                     max_power: float | None = None, reference: str = "passive") -> TuneSetup:
    """The tune of ``law`` on ``study``'s cases: each case shortened to ``duration`` [s] (None: as it is),
    run on ``seeds`` tuning seeds."""
    if law not in SPACES:
        raise TuneError(f"no search space for {law!r}; tunable laws: {', '.join(SPACES)}")
    if objective not in OBJECTIVES:
        raise TuneError(f"objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    if reference not in REFERENCES:
        raise TuneError(f"reference must be one of {', '.join(REFERENCES)}, got {reference!r}")
    if not 1 <= seeds <= 100:
        raise TuneError(f"--seeds must be in [1, 100], got {seeds}")
    if duration is not None and not (math.isfinite(duration) and 1.0 <= duration <= 3600.0):
        raise TuneError(f"--duration must be in [1, 3600] s, got {duration:g}")
    for what, v in (("--max-travel", max_travel), ("--max-power", max_power)):
        if v is not None and not (math.isfinite(v) and v > 0):
            raise TuneError(f"{what} must be positive, got {v:g}")
    cases = []
    for c in study.cases:
        sc = c.scenario
        if duration is not None:
            sc = sc.replace(duration=min(duration, sc.run_duration), settle=None)
        cases.append((c.name, sc.replace(seeds=1).to_dict()))
    first = study.cases[0].scenario
    tune_seeds = first.tuning_seeds(seeds)
    return TuneSetup(law, cases, tune_seeds, objective, max_travel, max_power, dict(SPACES[law]), reference)


def _scores(setup: TuneSetup, runs: dict, refs: dict) -> tuple[list[float], list[float], dict]:
    """(objectives, constraints, per-case means) of one trial from its runs[(case, seed)]."""
    key = "vdv_operator" if setup.objective == "vdv" else "aw_operator"
    o1, o2, cons = [], [], []
    per = {}
    for name, _ in setup.cases:
        ms = [runs[(name, s)] for s in setup.seeds]
        mean = {k: sum(m[k] for m in ms) / len(ms) for k in METRICS}
        ref = refs[name]
        per[name] = mean
        if setup.reference == "goals":
            terms = [mean["aw_operator"] / (GOAL_RATIO * ref["aw_operator"]),
                     mean["aw_operator"] / ref["best_aw_operator"]]
            if setup.objective.startswith("comfort"):
                terms += [mean["aw_surface"] / ref["aw_surface"], mean["vdv_operator"] / ref["vdv_operator"]]
            o1.append(max(terms))
        elif setup.objective.startswith("comfort"):
            o1.append(max(mean["aw_operator"] / ref["aw_operator"],
                          SURFACE_WEIGHT * mean["vdv_operator"] / ref["vdv_operator"],
                          SURFACE_WEIGHT * mean["aw_surface"] / ref["aw_surface"]))
        else:
            o1.append(mean[key] / ref[key])
        o2.append(mean["travel_rms"] / ref["travel_rms"] if ref["travel_rms"] > 0 else mean["travel_rms"])
        cons.append(mean["stop_hits"] - ref["stop_hits"])
        if setup.max_travel is not None:
            cons.append(mean["travel_rms"] - setup.max_travel)
        if setup.max_power is not None:
            cons.append(mean["coil_power"] - setup.max_power)
    first = max(o1) if setup.objective.endswith("-worst") else sum(o1) / len(o1)
    return [first, sum(o2) / len(o2)], [max(cons)], per


def _client(workers: int, scheduler: str | None):
    """A Dask client and the cluster to close (:func:`mrseat.workers.dask_client`; errors as :class:`TuneError`)."""
    return dask_client(workers, scheduler, error=TuneError)


def start_point(space: dict, params: dict) -> dict:
    """A law's parameters as a point of its search space (``sev_ratio`` from ``sev_2 / sev_1``; a parameter the
    preset lacks at its default: the space's low end for a gain, clipped into the space)."""
    p = dict(params)
    if "sev_ratio" in space and p.get("sev_1", 0) > 0:
        p["sev_ratio"] = p.get("sev_2", 0.0) / p["sev_1"]
    out = {}
    for name, (lo, hi, _, _) in space.items():
        v = float(p.get(name, lo))
        out[name] = min(max(v, lo), hi)
    return out


def _suggest(trial, space: dict) -> dict:
    out = {}
    for name, (lo, hi, log, _) in space.items():
        out[name] = trial.suggest_float(name, lo, hi, log=log)
    if "sev_ratio" in out:  # the second severity edge above the first
        out["sev_2"] = out["sev_1"] * out.pop("sev_ratio")
    return out


def _passive_ref(setup: TuneSetup, client, memo=None) -> dict:
    """The reference of each case: the best linear passive seat of the same stroke (passive-ref, tuned on seeds
    of its own), on the tune's seeds: ``{case: {metric: mean}}``; for the "goals" reference also passive-best's
    operator a_w (``best_aw_operator``: the same seat at its best constant current, chosen on seeds of its own, or
    at 0 A where that is better and hits the stops as seldom: :data:`REFERENCES`). ``memo``: a
    :class:`mrseat.simulate.RunMemo` whose runs are not made again (a design study's, shared by its tunes)."""
    rows = ["passive-ref", "passive-best", "passive"] if setup.reference == "goals" else ["passive-ref"]
    plans = [CasePlan(Scenario.from_dict(case).replace(seed=setup.seeds[0], seeds=len(setup.seeds)),
                      rows, keep_history_seed=-1) for _, case in setup.cases]
    refs = {}
    with Workers(scheduler=client.scheduler.address) as pool:
        for idx, (res, _, _) in run_plans(plans, pool, memo=memo):
            r = {k: res["passive-ref"][k]["mean"] for k in METRICS}
            if "passive-best" in res:
                r["best_aw_operator"] = res["passive-best"]["aw_operator"]["mean"]
                off = {k: res["passive"][k]["mean"] for k in ("aw_operator", "stop_hits")}
                if off["stop_hits"] <= r["stop_hits"] + 1.0 / len(setup.seeds):  # 0 A, within one hit of passive-ref
                    r["best_aw_operator"] = min(r["best_aw_operator"], off["aw_operator"])
            refs[setup.cases[idx][0]] = r
    return refs


def tune(study: Study, law: str, trials: int, out: Path, workers: int = 2, scheduler: str | None = None,
         seeds: int = SEEDS_DEFAULT, duration: float | None = DURATION_DEFAULT, objective: str = "aw",
         max_travel: float | None = None, max_power: float | None = None, sampler_seed: int = 0,
         progress=None, reference: str = "passive", start: list[dict] | None = None, memo=None) -> dict:
    """Run (or resume) the tune; returns the summary written to ``tune.json``. See the module docstring.

    ``start``: law parameters (a preset's, :func:`mrseat.controllers.law_preset`) to try first, before the
    sampler's own (a new tune only: a resumed one has them). ``memo``: the references' runs already made
    (:class:`mrseat.simulate.RunMemo`: a design study's tunes share one)."""
    # optuna and Dask only when tuning: seconds to import
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    if not 1 <= trials <= 100000:
        raise TuneError(f"--trials must be in [1, 100000], got {trials}")
    if not 1 <= workers <= 256:
        raise TuneError(f"--workers must be in [1, 256], got {workers}")
    setup = setup_from_study(study, law, seeds, duration, objective, max_travel, max_power, reference)
    if scheduler:
        check_address(scheduler, TuneError)
    out.mkdir(parents=True, exist_ok=True)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    journal = out / "trials.journal"
    fresh = not journal.exists()
    try:
        return _tune(setup, law, out=out, storage=JournalStorage(JournalFileBackend(str(journal))), trials=trials,
                     workers=workers, scheduler=scheduler, sampler_seed=sampler_seed, start=start, progress=progress,
                     memo=memo)
    except BaseException:
        # a tune refused or stopped before any trial completed leaves no journal it made
        if fresh and journal.exists() and not _completed(journal):
            journal.unlink()
        raise


def _completed(journal: Path) -> int:
    """Trials completed in a journal (0 when it cannot be read)."""
    import optuna  # the tune's own import: only when tuning
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    try:
        storage = JournalStorage(JournalFileBackend(str(journal)))
        return sum(len(optuna.load_study(study_name=n, storage=storage).get_trials(
            deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))) for n in optuna.get_all_study_names(storage))
    except Exception:  # an unreadable journal holds nothing to keep  # noqa: BLE001
        return 0


def _open_study(setup, law: str, out, storage, trials: int, sampler_seed: int, start):
    """The tune's Optuna study on its journal ``storage`` (refused when the journal in ``out`` holds another
    tune), its TPE sampler seeded from ``sampler_seed`` and the trials already there, the trials an interrupted
    tune left running enqueued again, the ``start`` points enqueued on a new study (``trials``: the tune's
    total). Returns the study, its completed trials and how many were resumed."""
    import optuna  # the tune's own import: only when tuning

    key = setup.key()
    names = optuna.get_all_study_names(storage)
    if names and names != [f"{law}-{key}"]:
        raise TuneError(f"{out}/trials.journal holds another tune ({', '.join(names)}); use another --out or "
                        f"remove it")
    # the sampler's seed moves on with the trials already in the journal: a resumed tune proposes new
    # parameter sets, not the first ones again (reproducible: the same journal gives the same seed)
    existing = 0
    if f"{law}-{key}" in names:
        existing = len(optuna.load_study(study_name=f"{law}-{key}", storage=storage).get_trials(deepcopy=False))
    sampler = optuna.samplers.TPESampler(seed=sampler_seed + existing, multivariate=True,
                                         n_startup_trials=min(10, trials))
    st = optuna.create_study(storage=storage, study_name=f"{law}-{key}", directions=["minimize", "minimize"],
                             sampler=sampler, load_if_exists=True)
    st.set_user_attr("setup", {"law": law, "cases": [n for n, _ in setup.cases], "seeds": setup.seeds,
                               "objective": setup.objective})
    # trials left running by an interrupted tune: run their parameters again, mark them failed
    resumed = 0
    for t in st.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        st.enqueue_trial(t.params, skip_if_exists=False)
        st.tell(t.number, state=optuna.trial.TrialState.FAIL)
        resumed += 1
    done = len(st.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,)))
    if start and not st.get_trials(deepcopy=False):
        for p in start:
            st.enqueue_trial(start_point(setup.space, p))
    return st, done, resumed


def _references(setup, client, memo=None) -> dict:
    """Per case of ``setup``, the reference's mean metrics over the tuning seeds: passive-ref (and the goals')
    from :func:`_passive_ref`, else the seat at 0 A, run on ``client``'s workers."""
    # the tune's own import: only when tuning
    from distributed import as_completed

    refs = {}
    if setup.reference in ("passive-ref", "goals"):
        refs = _passive_ref(setup, client, memo)
    else:
        ref_futs = {client.submit(evaluate, case, "passive", {}, s, pure=False): (name, s)
                    for name, case in setup.cases for s in setup.seeds}
        ref_runs = {}
        for fut in as_completed(list(ref_futs)):
            ref_runs[ref_futs[fut]] = fut.result()
        for name, _ in setup.cases:
            ms = [ref_runs[(name, s)] for s in setup.seeds]
            refs[name] = {k: sum(m[k] for m in ms) / len(ms) for k in METRICS}
    return refs


def _tune(setup, law, out, storage, trials, workers, scheduler, sampler_seed, start, progress, memo=None):
    """The tune proper (:func:`tune`), on an open journal."""
    from distributed import as_completed  # the tune's own import: only when tuning

    st, done, resumed = _open_study(setup, law, out, storage, trials, sampler_seed, start)
    client, cluster = _client(workers, scheduler)
    t0 = time.perf_counter()
    completed_now = 0
    try:
        nworkers = max(1, len(client.scheduler_info().get("workers", {})) or workers)
        refs = _references(setup, client, memo)
        pending: dict = {}  # future -> (trial, case, seed)
        runs: dict[int, dict] = {}
        trial_of: dict[int, object] = {}
        todo = trials - done
        asked = 0
        ac = as_completed()

        def ask_one():
            nonlocal asked
            tr = _ask(st, setup, law, client, ac, pending)
            trial_of[tr.number], runs[tr.number] = tr, {}
            asked += 1

        while asked < todo and len(trial_of) < nworkers:
            ask_one()
        for fut in ac:
            num, name, s = pending.pop(fut)
            try:
                runs[num][(name, s)] = fut.result()
            except Exception as exc:  # a bug in a run is a bug: stop and show it
                raise RuntimeError(f"trial {num} failed on {name}, seed {s}: {exc}") from exc
            if len(runs[num]) == len(setup.cases) * len(setup.seeds):
                _tell(st, trial_of.pop(num), setup, runs.pop(num), refs)
                completed_now += 1
                if progress:
                    progress(completed_now, todo)
                while asked < todo and len(trial_of) < nworkers:
                    ask_one()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    wall = time.perf_counter() - t0
    return write_outputs(st, setup, refs, out, {"wall_s": wall, "trials_run_now": completed_now,
                                                "resumed_running": resumed, "workers": workers,
                                                "scheduler": scheduler or "LocalCluster 127.0.0.1",
                                                "trials_per_minute": 60.0 * completed_now / wall if wall else 0.0})


def _ask(st, setup, law: str, client, ac, pending: dict):
    """A new trial of the Optuna study ``st``, its runs (every case of ``setup`` on every seed, ``law`` with the
    trial's parameters) submitted to the Dask ``client`` and added to ``as_completed`` ``ac`` and to ``pending``
    (future -> (trial, case, seed))."""
    tr = st.ask()
    params = _suggest(tr, setup.space)
    for name, case in setup.cases:
        for s in setup.seeds:
            f = client.submit(evaluate, case, law, params, s, pure=False)
            pending[f] = (tr.number, name, s)
            ac.add(f)
    return tr


def _tell(st, tr, setup, runs: dict, refs: dict) -> None:
    """Tell the study ``st`` trial ``tr``'s objectives from its ``runs`` ((case, seed) -> metrics) against the
    references ``refs``, with its constraints and per-case figures as user attributes."""
    objs, cons, per = _scores(setup, runs, refs)
    tr.set_constraint("hits_travel_power", cons[0])  # feasible when <= 0 (Optuna's convention)
    tr.set_user_attr("constraints", cons)
    tr.set_user_attr("per_case", per)
    st.tell(tr, objs)


def _front(rows):
    feas = [r for r in rows if r["feasible"]]
    return [r for r in feas if not any(o["aw"] <= r["aw"] and o["travel"] <= r["travel"] and
                                       (o["aw"] < r["aw"] or o["travel"] < r["travel"]) for o in feas)]


def write_outputs(st, setup: TuneSetup, refs: dict, out: Path, run_info: dict) -> dict:
    """trials.csv, front.csv, front.png, <law>.json and tune.json from the study's trials."""
    # optuna and Dask only when tuning: seconds to import
    import optuna

    complete = st.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    rows = []
    for t in complete:
        per = t.user_attrs.get("per_case", {})
        power = max((v["coil_power"] for v in per.values()), default=float("nan"))
        rows.append({"trial": t.number, **t.params, "aw": t.values[0], "travel": t.values[1],
                     "constraint": t.user_attrs["constraints"][0], "feasible": t.user_attrs["constraints"][0] <= 0,
                     "coil_power_max": power})
    pnames = list(setup.space)
    head = ["trial"] + [f"{p} [{setup.space[p][3]}]" for p in pnames] + [
        f"{setup.objective}_ratio [1]", "travel_ratio [1]", "constraint [1]", "feasible", "coil_power_max [W]"]

    def write(path, rs):
        tmp = path.with_name(path.name + ".part")
        with tmp.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(head)
            for r in rs:
                w.writerow([r["trial"]] + [f"{r[p]:.6g}" for p in pnames] + [
                    f"{r['aw']:.6f}", f"{r['travel']:.6f}", f"{r['constraint']:.6g}", int(r["feasible"]),
                    f"{r['coil_power_max']:.4g}"])
        tmp.replace(path)

    write(out / "trials.csv", rows)
    front = sorted(_front(rows), key=lambda r: r["aw"])
    write(out / "front.csv", front)
    summary = {"law": setup.law, "setup_key": setup.key(), "objective": setup.objective,
               "cases": [n for n, _ in setup.cases], "tuning_seeds": setup.seeds,
               "trials_complete": len(rows), "feasible": sum(r["feasible"] for r in rows),
               "reference": setup.reference, "references": refs, **run_info}
    summary["chosen"] = _write_chosen(front[0], setup, len(rows), out) if front else None
    _plot_front(out / "front.png", rows, front, setup)
    (out / "tune.json").write_text(json.dumps(summary, indent=2, default=str) + "\n")
    return summary


def _write_chosen(best: dict, setup: TuneSetup, trials: int, out: Path) -> dict:
    """Write ``<law>.json`` (a law preset) in ``out`` from the chosen trial ``best`` (a trials.csv row) of a tune
    of ``trials`` complete trials; returns tune.json's ``chosen``."""
    pnames = list(setup.space)
    params = {p: best[p] for p in pnames}
    if "sev_ratio" in params:  # the law takes the second edge itself
        params["sev_2"] = params["sev_1"] * params.pop("sev_ratio")
    units = {p: setup.space[p][3] for p in pnames} | {"sev_2": "m"}
    how = "worst case's" if setup.objective.endswith("-worst") else "mean"
    preset = {"format": LAW_FORMAT, "name": setup.law, "law": setup.law,
              "parameters": {p: {"value": v, "unit": units[p]} for p, v in params.items()},
              "tuned": {"by": f"mrseat tune {__version__}", "cases": [n for n, _ in setup.cases],
                        "tuning_seeds": setup.seeds,
                        "objective": f"{how} {setup.objective.split('-')[0]} / {setup.reference}",
                        "trial": best["trial"], f"{setup.objective}_ratio": round(best["aw"], 5),
                        "travel_ratio": round(best["travel"], 5), "trials": trials}}
    tmp = out / f"{setup.law}.json.part"
    tmp.write_text(json.dumps(preset, indent=2) + "\n")
    tmp.replace(out / f"{setup.law}.json")
    return {"trial": best["trial"], "params": params, f"{setup.objective}_ratio": best["aw"],
            "travel_ratio": best["travel"]}


def _plot_front(path: Path, rows, front, setup: TuneSetup) -> None:
    # matplotlib only when a figure is drawn (about 0.5 s to import)
    import matplotlib

    matplotlib.use("Agg")
    # matplotlib only when a figure is drawn (about 0.5 s to import)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    if rows:
        feas = [r for r in rows if r["feasible"]]
        inf = [r for r in rows if not r["feasible"]]
        if inf:
            ax.scatter([r["travel"] for r in inf], [r["aw"] for r in inf], c="0.8", s=12, label="infeasible")
        if feas:
            sc = ax.scatter([r["travel"] for r in feas], [r["aw"] for r in feas], c=[r["coil_power_max"] for r in feas],
                            cmap="viridis", s=16, label="feasible")
            fig.colorbar(sc, ax=ax, label="largest coil power over the cases [W]")
        if front:
            ax.plot([r["travel"] for r in front], [r["aw"] for r in front], "r.-", lw=1, label="front")
    ax.axhline(1.0, color="k", lw=0.6, ls=":")
    ax.axvline(1.0, color="k", lw=0.6, ls=":")
    ax.set_xlabel("travel rms / passive [-]")
    ax.set_ylabel(f"{setup.objective} / passive [-]")
    ax.set_title(f"mrseat tune {setup.law}: {len(rows)} trials, {len(setup.cases)} cases x {len(setup.seeds)} seeds",
                 fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    save_figure(fig, path)
