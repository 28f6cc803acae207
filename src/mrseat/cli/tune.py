"""``mrseat tune LAW``: tune a law's parameters on a study with Optuna, on a Dask cluster (mrseat.tune)."""
from __future__ import annotations

import os
import sys
from pathlib import Path

from ..errors import InputError, Interrupted
from .options import JOBS, SEED, count, real


def add_parser(sub) -> None:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from .simulate import add_scenario_options

    p = sub.add_parser("tune", help="tune a law's parameters on a study (Optuna on Dask)",
                       description="Tune a comfort law on the cases of a study: mean a_w (or VDV) against the "
                                   "passive seat and travel as a Pareto front, end-stop hits, travel and coil power "
                                   "as constraints. Writes trials.csv, front.csv, front.png, LAW.json (a law preset) "
                                   "and tune.json; run the same command again to resume.")
    p.add_argument("law", help="the law to tune: sky-adapt, lqg, skyhook-lc, hybrid-lc, adrc-sky, skyhook")
    add_scenario_options(p)
    p.add_argument("--config", type=Path, default=None, metavar="STUDY.toml",
                   help="the study whose cases are tuned on (a file or a shipped name: floors, realistic, paper)")
    p.add_argument("--trials", type=count(1, 100000), default=60, help="trials in all, resumed ones included [60]")
    p.add_argument("--tune-seeds", type=count(1, 100), default=2,
                   help="tuning seeds per case (1000 above the study's first seed) [2]")
    p.add_argument("--tune-duration", type=real(0, 3600, unit="s"), default=20.0,
                   help="each case shortened to this [s] (0: as the study has it) [20]")
    p.add_argument("--objective", default="aw", choices=("aw", "vdv", "aw-worst", "comfort", "comfort-worst"),
                   help="what the front minimises: the mean a_w (VDV) ratio over the cases, or the worst case's; "
                        "comfort: the largest of the operator's a_w and VDV ratios and 0.8 x the seat surface's a_w "
                        "ratio, mean (or worst) over the cases [aw]")
    p.add_argument("--reference", default="passive", choices=("passive", "passive-ref", "goals"),
                   help="what the law is read against: the same seat at 0 A; the best linear passive seat of the "
                        "same stroke, tuned per case; or goals: 0.8 x passive-ref and passive-best at once, "
                        "with the seat surface and VDV at most passive-ref's (1: every goal met) [passive]")
    p.add_argument("--max-travel", type=real(0, 1000, lo_open=True, unit="mm"), default=None, help="travel rms limit in every case [mm]")
    p.add_argument("--max-power", type=real(0, 1e5, lo_open=True, unit="W"), default=None, help="coil power limit in every case [W]")
    p.add_argument("--workers", type=JOBS, default=os.cpu_count() or 1,
                   help="local Dask workers, one single-threaded process each [number of cores]")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="an existing Dask scheduler (tcp://host:8786) instead of a local cluster")
    p.add_argument("--sampler-seed", type=SEED, default=0, help="seed of Optuna's sampler [0]")
    p.add_argument("--start", action="append", default=[], metavar="PRESET",
                   help="a law preset (name or file) whose parameters are tried first (repeatable; a new tune only)")
    p.add_argument("--out", type=Path, default=None, help="output folder [tune-LAW]")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(a) -> int:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..study import build, load
    from .simulate import prepare_out, scenario_overrides

    try:
        import distributed  # noqa: F401
        import optuna  # noqa: F401
    except ImportError:
        raise InputError("mrseat tune needs Optuna and Dask: pip install 'mrseat[tune]'") from None
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..tune import SPACES, TuneError, tune

    if a.law not in SPACES:
        raise TuneError(f"no search space for {a.law!r}; tunable laws: {', '.join(SPACES)}")
    start = _start_points(a.start, a.law)
    data, origin = ({}, "command line") if a.config is None else (load(a.config), str(a.config))
    study = build(data, origin, overrides=scenario_overrides(a), controllers=[a.law], references=False)
    out = a.out or Path(f"tune-{a.law}")
    prepare_out(out)
    dur = None if a.tune_duration == 0 else a.tune_duration
    bar = None
    if not a.no_progress and sys.stderr.isatty():
        # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
        from tqdm import tqdm

        bar = tqdm(total=a.trials, desc=f"tuning {a.law}", unit="trial")
    print(f"mrseat tune {a.law}: {len(study.cases)} case(s) x {a.tune_seeds} tuning seed(s), {a.trials} trials, "
          f"{'scheduler ' + a.scheduler if a.scheduler else f'{a.workers} local worker(s)'}; out {out}/", flush=True)
    try:
        s = tune(study, a.law, a.trials, out, workers=a.workers, scheduler=a.scheduler, seeds=a.tune_seeds,
                 reference=a.reference,
                 duration=dur, objective=a.objective,
                 max_travel=None if a.max_travel is None else a.max_travel * 1e-3,
                 max_power=a.max_power, sampler_seed=a.sampler_seed, start=start,
                 progress=(lambda k, n: bar.update()) if bar else None)
    except KeyboardInterrupt:
        if bar:
            bar.close()
        raise Interrupted(f"interrupted; the completed trials are saved in {out}/trials.journal: "
                          "run the same command to resume") from None
    if bar:
        bar.close()
    return _report(s, out, a.law)


def _start_points(files: list, law: str) -> list[dict]:
    """The parameters of the ``--start`` law presets ``files``, each checked to be a preset of ``law``."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..controllers import law_preset
    from ..presets import PresetError
    from ..tune import TuneError

    start = []
    for f in files:
        try:
            lp = law_preset(f)
        except PresetError as exc:
            raise TuneError(f"--start: {exc}") from None
        if lp["law"] != law:
            raise TuneError(f"--start {f}: a preset of {lp['law']}, not of {law}")
        start.append(lp["params"])
    return start


def _report(s: dict, out: Path, law: str) -> int:
    """Print the chosen trial of the tune's summary ``s`` (tune.json's content) of ``law`` written to ``out``;
    the exit status (1: no feasible trial)."""
    c = s["chosen"]
    if c is None:
        print(f"no feasible trial among {s['trials_complete']}; see {out}/trials.csv")
        return 1
    print(f"{s['trials_complete']} trials ({s['feasible']} feasible), {s['trials_per_minute']:.1f} trials/min now; "
          f"chosen trial {c['trial']}: {s['objective']} x {c[s['objective'] + '_ratio']:.3f} "
          f"({'the worst case' if s['objective'].endswith('-worst') else 'mean over the cases'}) and travel "
          f"x {c['travel_ratio']:.3f} (mean) against {s['reference']}")
    print("  " + ", ".join(f"{k} = {v:.6g}" for k, v in c["params"].items()))
    print(f"wrote {out}/: trials.csv, front.csv, front.png, {law}.json (law preset), tune.json")
    return 0
