"""``mrseat simulate``: compare controllers in the offline closed loop."""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

DEFAULT_CONTROLLERS = "passive,pid,adrc,adrc-tuned,skyhook,active-skyhook"


def add_scenario_options(p: argparse.ArgumentParser) -> None:
    """Options that define a Scenario (shared with other subcommands)."""
    g = p.add_argument_group("scenario (defaults: the paper's Sect. 5)")
    g.add_argument("--input", default="iso8608", metavar="KIND",
                   help="base input: iso8608 (road), iso5007 (tractor floor), sweep, bump [iso8608]")
    g.add_argument("--road", default="C", metavar="CLASS", help="ISO 8608 road class A-H [C]")
    g.add_argument("--speed", type=float, default=10.0, help="vehicle speed [m/s] [10]")
    g.add_argument("--floor-class", type=int, default=1, help="ISO 5007 floor class 1-3 [1]")
    g.add_argument("--duration", type=float, default=60.0, help="simulated time per run [s] [60]")
    g.add_argument("--fs", "--sample-rate", dest="fs", type=float, default=2000.0,
                   help="control and sample rate [Hz] [2000]")
    g.add_argument("--road-fs", type=float, default=None,
                   help="rate at which the road's white noise is generated and held [Hz] [= --fs]")
    g.add_argument("--mass", type=float, default=80.0, help="operator mass [kg]: 55, 80 or 98 are the presets [80]")
    g.add_argument("--seeds", type=int, default=1, help="number of random seeds [1]")
    g.add_argument("--seed", type=int, default=0, help="first seed [0]")
    g.add_argument("--delay", type=float, default=0.0,
                   help="actuation delay [s]: the command acts from t_k + delay (the HIL uses 270e-6 at 1 Mbit/s) [0]")
    g.add_argument("--sensing", default="measured", metavar="MODE",
                   help="measured (real sensors + estimators) or ideal (true absolute motion) [measured]")
    g.add_argument("--damper", default="table2", help="damper preset name or JSON file [table2]")
    g.add_argument("--tau", type=float, default=None, help="current-driver time constant [s] [preset: 0]")
    g.add_argument("--end-stops", action="store_true", help="enable the seat's end stops")
    g.add_argument("--frames", action="store_true",
                   help="firmware controllers see sensors and send commands at the HIL's CAN frame resolution")
    g.add_argument("--settle", type=float, default=None,
                   help="start-up time left out of the metrics [s] [min(1, duration/4)]")


def scenario_from_args(a):
    from ..simulate import Scenario

    return Scenario(input=a.input, road=a.road, speed=a.speed, floor_class=a.floor_class,
                    duration=a.duration, fs=a.fs, road_fs=a.road_fs, mass=a.mass, seeds=a.seeds,
                    seed=a.seed, delay=a.delay, sensing=a.sensing, damper=a.damper, tau=a.tau,
                    end_stops=a.end_stops, frames=a.frames, settle=a.settle).validate()


def add_parser(sub) -> None:
    p = sub.add_parser("simulate", help="compare controllers in the offline closed loop",
                       description="Run every controller on every seed and write a comparison.")
    add_scenario_options(p)
    p.add_argument("--controllers", default=DEFAULT_CONTROLLERS,
                   help=f"comma-separated controller names [{DEFAULT_CONTROLLERS}]; "
                        "see 'mrseat simulate --list-controllers'")
    p.add_argument("--list-controllers", action="store_true", help="print the controller names and exit")
    p.add_argument("--out", type=Path, default=Path("results"), help="output folder [results]")
    p.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1),
                   help="parallel processes [number of cores, at most 2]")
    p.add_argument("--csv-rate", type=float, default=500.0,
                   help="sample rate of the CSV time histories [Hz], anti-aliased [500]; "
                        "use the --fs value for raw samples")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def parse_controllers(text: str) -> list[str]:
    from ..controllers import make

    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise ValueError("no controllers given")
    if len(set(names)) != len(names):
        raise ValueError("a controller is named twice in --controllers")
    for n in names:
        if n != "passive-best":
            make(n)
    return names


def prepare_out(folder: Path) -> Path:
    """Create the output folder up front, so a long run never ends unable to write."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / ".mrseat-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise OSError(f"cannot write to output folder {folder}: {exc.strerror or exc}") from None
    return folder


def run_comparison(sc, names, out: Path, jobs: int, csv_rate: float, plots: bool, progress: bool,
                   title: str = "mrseat simulate") -> dict:
    from .. import report
    from ..simulate import compare

    prepare_out(out)
    results, hist, info = compare(sc, names, jobs=max(1, jobs), progress=progress)
    table = report.format_table(results)
    head = (f"{title}: {sc.input} {'class ' + sc.road + f' at {sc.speed:g} m/s' if sc.input == 'iso8608' else ''}, "
            f"{sc.duration:g} s at {sc.fs:g} Hz, {sc.mass:g} kg operator, "
            f"{sc.seeds} seed(s), sensing {sc.sensing}")
    if "passive-best" in info:
        head += f"\npassive-best: {info['passive-best']['current']:g} A (sweep on seed {sc.seed})"
    text = head + "\n\n" + table + "\n"
    print(text)
    (out / "table.txt").write_text(text)
    report.write_json(out / "results.json", sc.to_dict(), results, info)
    rate = report.write_csv(out / "timeseries.csv", hist, sc.fs, csv_rate)
    written = ["results.json", f"timeseries.csv ({rate:g} Hz)", "table.txt"]
    if plots:
        for p in report.write_plots(out / "plots", hist, sc.fs):
            written.append(str(p.relative_to(out)))
    print(f"wrote {out}/: " + ", ".join(written))
    return results


def run(a) -> int:
    from ..controllers import names as controller_names

    if a.list_controllers:
        print("\n".join(controller_names()))
        return 0
    sc = scenario_from_args(a)
    names = parse_controllers(a.controllers)
    if a.jobs < 1:
        raise ValueError("--jobs must be at least 1")
    run_comparison(sc, names, a.out, a.jobs, a.csv_rate, not a.no_plots,
                   progress=not a.no_progress and sys.stderr.isatty())
    return 0
