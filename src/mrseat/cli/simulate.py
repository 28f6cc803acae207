"""``mrseat simulate``: compare controllers in the offline closed loop, on one scenario or a study file."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .. import interrupts
from ..errors import InputError
from .options import count, jobs_or_auto, ranged, real

DEFAULT_CONTROLLERS = "skyhook,adrc-tuned,fw-adrc"


def add_scenario_options(p: argparse.ArgumentParser) -> None:
    """Options that define a Scenario (shared with other subcommands); unset ones come from the preset."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..scenario_presets import IDEAL_CHOICES, PRESETS

    g = p.add_argument_group("scenario (defaults: the preset's; mrseat.scenario)")
    g.add_argument("--preset", default=None, metavar="NAME",
                   help=f"scenario preset: {', '.join(PRESETS)} [tractor]")
    g.add_argument("--input", default=None, metavar="KIND|FILE.csv",
                   help="base input: tractor (road through a tractor), iso8608 (road straight to the seat base), "
                        "iso5007 (test-bench floor), sweep, bump, or a measured floor record FILE.csv "
                        "(time [s], floor acceleration [m/s^2], optionally displacement [m])")
    g.add_argument("--road", default=None, metavar="CLASS", help="ISO 8608 road class A-H")
    g.add_argument("--speed", type=ranged("speed"), default=None, help="vehicle speed [m/s]")
    g.add_argument("--tractor", default=None, metavar="NAME", help="tractor preset: light, medium, heavy, or a file")
    g.add_argument("--floor-class", type=count(1, 3), default=None, help="ISO 5007 floor class 1-3")
    g.add_argument("--duration", type=ranged("duration"), default=None, help="simulated time per run [s] [60; a record: its length]")
    g.add_argument("--fs", "--sample-rate", dest="fs", type=ranged("fs"), default=None,
                   help="control and sample rate [Hz] [2000]")
    g.add_argument("--road-fs", type=ranged("road_fs"), default=None,
                   help="rate at which a synthetic input is generated [Hz] [= --fs]")
    g.add_argument("--mass", type=ranged("mass"), default=None, help="operator mass [kg]: 55, 80 or 98 are the presets [80]")
    g.add_argument("--seeds", type=ranged("seeds"), default=None, help="number of random seeds [1]")
    g.add_argument("--seed", type=ranged("seed"), default=None, help="first seed [0]")
    g.add_argument("--delay", type=ranged("delay"), default=None,
                   help="actuation delay [s]: the command acts from t_k + delay (the HIL uses 270e-6 at 1 Mbit/s) [0]")
    g.add_argument("--sensing", default=None, metavar="MODE",
                   help="measured (estimators on the sensors) or ideal (true absolute motion) [measured]")
    g.add_argument("--damper", default=None, help="damper preset name or JSON file [realistic: mr; paper: table2]")
    g.add_argument("--seat", default=None, help="seat preset name or JSON file [realistic: mr; paper: table4]")
    g.add_argument("--person", default=None, metavar="NAME",
                   help="the seated person: a person preset or file, or 'seat' (the seat file's own body) "
                        "[realistic: seated; paper: seat]")
    g.add_argument("--spring-rate", type=ranged("spring_rate"), default=None,
                   help="the suspension spring [N/m] instead of the seat file's")
    g.add_argument("--tau", type=ranged("tau"), default=None, help="current-driver time constant [s] [realistic: 0.010]")
    g.add_argument("--end-stops", default=None, action=argparse.BooleanOptionalAction,
                   help="the seat's end stops [realistic: on]")
    g.add_argument("--ideal", default=None, metavar="PARTS",
                   help=f"make ideal, comma-separated: {', '.join(IDEAL_CHOICES)}")
    g.add_argument("--frames", default=None, action="store_true",
                   help="firmware controllers see sensors and send commands at the HIL's CAN frame resolution")
    g.add_argument("--settle", type=ranged("settle"), default=None,
                   help="start-up time left out of the metrics [s] [min(1, duration/4)]")


_SCENARIO_ARGS = ("input", "road", "speed", "tractor", "floor_class", "duration", "fs", "road_fs", "mass", "seeds",
                  "seed", "delay", "sensing", "damper", "seat", "person", "spring_rate", "tau", "end_stops", "ideal",
                  "frames", "settle")


def scenario_overrides(a) -> dict:
    """The scenario options given on the command line (unset ones left out), ``preset`` included."""
    d = {k: getattr(a, k) for k in _SCENARIO_ARGS if getattr(a, k, None) is not None}
    if getattr(a, "preset", None):
        d["preset"] = a.preset
    return d


def scenario_from_args(a):
    """One validated Scenario from the command line (the commands that run one case: hil, firmware)."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..study import build

    st = build({}, "command line", overrides=scenario_overrides(a), controllers=["passive"], references=False)
    return st.cases[0].scenario


def add_parser(sub) -> None:
    p = sub.add_parser("simulate", help="compare controllers in the offline closed loop",
                       description="Run every controller on every seed of every case and write a comparison. "
                                   "The references (passive, passive-best, passive-ref: the best linear passive "
                                   "seat of the same stroke, the clipped and the active LQR, the active skyhook) "
                                   "are added unless --no-references.")
    add_scenario_options(p)
    p.add_argument("--config", type=Path, default=None, metavar="STUDY.toml",
                   help="a study file: scenarios, operators, seeds, named controllers (mrseat.study); "
                        "options given here override its scenario values")
    p.add_argument("--controllers", default=None,
                   help=f"comma-separated controller names [{DEFAULT_CONTROLLERS}, or the study's]; "
                        "see --list-controllers")
    p.add_argument("--param", action="append", default=[], metavar="NAME.KEY=VALUE",
                   help="a controller parameter (repeatable), e.g. skyhook.c_sky=8000; NAME.law=LAW defines a "
                        "new named controller, e.g. --param sky8k.law=skyhook --param sky8k.c_sky=8000")
    p.add_argument("--no-references", action="store_true", help="do not add the reference rows")
    p.add_argument("--list-controllers", action="store_true", help="print the controller names and exit")
    p.add_argument("--out", type=Path, default=Path("results"), help="output folder [results]")
    add_worker_options(p)
    p.add_argument("--csv-rate", type=real(1, 1e6, unit="Hz"), default=500.0,
                   help="sample rate of the CSV time histories [Hz], anti-aliased [500]; "
                        "use the --fs value for raw samples")
    p.add_argument("--mat", action="store_true", help="also write timeseries.mat (MATLAB, scipy.io)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--plot-controllers", default=None, metavar="NAMES",
                   help="comma-separated rows the plots draw; the tables, CSV and JSON keep every row [all]")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def add_worker_options(p: argparse.ArgumentParser) -> None:
    """``--jobs`` and ``--scheduler``: where the runs run (:class:`mrseat.workers.Workers`)."""
    p.add_argument("--jobs", type=jobs_or_auto, default=0,
                   help="local Dask workers on 127.0.0.1, one single-threaded process each; 1 runs everything in "
                        "this process; auto: 1 for less than 20 s of work, else one per core, at most 2 [auto]")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="an existing Dask scheduler (tcp://host:8786) and its workers instead of local ones")


def parse_controllers(text: str) -> list[str]:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..study import StudyError

    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise StudyError("no controllers given")
    return names


def prepare_out(folder: Path) -> Path:
    """Create the output folder up front, so a long run never ends unable to write."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..outputs import Staged

    Staged(folder).abort()
    return folder


def write_outputs(root: Path, cases: list[dict], source: dict | None, command: list[str] | None, csv_rate: float,
                  plots: bool, mat: bool = False, plot_rows: list[str] | None = None) -> list[str]:
    """What a run leaves, written under ``root`` (a :class:`mrseat.outputs.Staged` folder): results.json,
    summary.csv, table text is the caller's; per case the time series (``csv_rate`` [Hz]), the
    transmissibility and the plots (of the rows ``plot_rows`` only, when given; ``mat`` also writes the
    time series as MATLAB). Returns the names written."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from .. import report

    report.write_json(root / "results.json", cases, source, command)
    report.write_summary_csv(root / "summary.csv", cases)
    written = ["results.json", "summary.csv"]
    many = len(cases) > 1
    for c in cases:
        folder = root / "cases" / c["name"] if many else root
        folder.mkdir(parents=True, exist_ok=True)
        sc = c["scenario"]
        rate = report.write_csv(folder / "timeseries.csv", c["histories"], sc.fs, csv_rate)
        report.write_transmissibility_csv(folder / "transmissibility.csv", c["histories"], sc.fs)
        prefix = f"cases/{c['name']}/" if many else ""
        written += [f"{prefix}timeseries.csv ({rate:g} Hz)", f"{prefix}transmissibility.csv"]
        if mat:
            report.write_mat(folder / "timeseries.mat", c["histories"], sc.fs, csv_rate,
                             info={"scenario": sc.to_dict(), "controllers": c.get("info", {})})
            written.append(f"{prefix}timeseries.mat")
        if plots:
            keep = (lambda d: d) if plot_rows is None else (lambda d: {k: v for k, v in d.items() if k in plot_rows})
            for p in report.write_plots(folder / "plots", keep(c["histories"]), sc.fs, results=keep(c["results"]),
                                        title=c["name"]):
                written.append(str(p.relative_to(root)))
    return written


def run_study(study, out: Path, jobs: int, csv_rate: float, plots: bool, progress: bool,
              title: str = "mrseat simulate", command: list[str] | None = None, mat: bool = False,
              scheduler: str | None = None, plot_rows: list[str] | None = None) -> list[dict]:
    """Run every case of ``study`` on one pool of workers (``jobs`` local Dask workers, or ``scheduler``; every
    case's runs at once, split by case, seed and row), print the tables, write results.json, summary.csv,
    table.txt, time series and plots (``plot_rows``: only these rows in the plots), staged and moved into ``out``
    at the end (:mod:`mrseat.outputs`). Ctrl-C keeps the cases finished so far (written, marked partial, and
    :class:`Interrupted` raised). Returns the cases."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from .. import report
    from ..errors import Interrupted
    from ..outputs import Staged
    from ..simulate import CasePlan
    from ..workers import auto_jobs

    plans = [CasePlan(case.scenario, study.controllers, study.specs) for case in study.cases]
    jobs = jobs or auto_jobs(sum(p.work() for p in plans))
    for case in study.cases:
        print(f"== {case.name}: {case.scenario.describe()}", flush=True)
    with Staged(out) as st:
        cases, stopped = _run_cases(study, plans, jobs, scheduler, progress)
        if stopped and not cases:
            raise Interrupted(f"interrupted before the first case finished; nothing written, {out}/ keeps what it had")
        text = title + (f": {study.name}" if study.name not in ("command line",) else "") + "\n\n"
        if stopped:
            text += f"PARTIAL: interrupted after {len(cases)} of {len(study.cases)} cases\n\n"
        text += "\n\n".join(report.case_text(c) for c in cases) + "\n"
        print(text)
        (st.root / "table.txt").write_text(text)
        source = dict(study.source or {}, partial=stopped) if stopped else study.source
        written = ["table.txt"] + write_outputs(st.root, cases, source, command, csv_rate, plots, mat, plot_rows)
        st.commit()
    print(f"wrote {out}/: " + ", ".join(written))
    if stopped:
        raise Interrupted(f"interrupted: the {len(cases)} finished case(s) of {len(study.cases)} are in {out}/")
    return cases


def _run_cases(study, plans: list, jobs: int, scheduler: str | None, progress: bool) -> tuple[list[dict], bool]:
    """The cases of ``study`` that finished (in the study's order) and whether Ctrl-C stopped the run: ``plans``
    (one :class:`~mrseat.simulate.CasePlan` a case) on ``jobs`` local workers or ``scheduler``, a bar with
    ``progress``."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from tqdm import tqdm

    from ..simulate import run_plans
    from ..workers import Workers

    done, stopped = {}, False
    bar = tqdm(total=sum(p.total for p in plans), desc="simulating", unit="run", disable=not progress or None)
    try:
        with Workers(jobs, scheduler) as pool:
            for idx, (results, hist, info) in run_plans(plans, pool, on_done=bar.update):
                case = study.cases[idx]
                done[idx] = {"name": case.name, "scenario": case.scenario, "results": results, "info": info,
                             "histories": hist}
    except KeyboardInterrupt:
        stopped = True
        interrupts.handled()  # the finished cases are written, marked partial
    finally:
        bar.close()
    return [done[k] for k in sorted(done)], stopped


def run(a) -> int:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..controllers import names as controller_names
    from ..study import build, load

    if a.list_controllers:
        print("\n".join(controller_names()))
        return 0
    if not (a.csv_rate > 0 and a.csv_rate < 1e6):
        raise InputError(f"--csv-rate must be a positive rate below 1 MHz, got {a.csv_rate:g}")
    data, origin = ({}, "command line") if a.config is None else (load(a.config), str(a.config))
    ctrls = parse_controllers(a.controllers) if a.controllers else (
        None if a.config is not None else parse_controllers(DEFAULT_CONTROLLERS))
    study = build(data, origin, overrides=scenario_overrides(a), controllers=ctrls, params=a.param,
                  references=False if a.no_references else None)
    study.source = {"file": str(a.config) if a.config else None, "study": data,
                    "command_line": scenario_overrides(a), "controllers": study.controllers,
                    "params": list(a.param)}
    plot_rows = None
    if a.plot_controllers is not None:
        if a.no_plots:
            raise InputError("--plot-controllers with --no-plots: there are no plots to choose rows for")
        plot_rows = parse_controllers(a.plot_controllers)
        unknown = [n for n in plot_rows if n not in study.controllers]
        if unknown:
            raise InputError(f"--plot-controllers: {', '.join(unknown)} not among this run's rows "
                             f"({', '.join(study.controllers)})")
    run_study(study, a.out, a.jobs, a.csv_rate, not a.no_plots,
              progress=not a.no_progress and sys.stderr.isatty(), command=sys.argv, mat=a.mat, scheduler=a.scheduler,
              plot_rows=plot_rows)
    return 0
