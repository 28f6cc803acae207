"""``mrseat design``: a damper and seat design study (mrseat.design)."""
from __future__ import annotations

import sys
from pathlib import Path

from .options import count, real


def add_parser(sub) -> None:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from .simulate import add_scenario_options, add_worker_options

    p = sub.add_parser("design", help="the MR seat designed for control: damper, spring and friction (a design study)",
                       description="Scale the damper's off-state force and force range, the seat spring and its "
                                   "friction; per design re-tune the law (--trials, on Dask as mrseat tune) and, per "
                                   "case of the study, show what it and passive-best reach against passive-ref, the "
                                   "best linear passive seat of the same stroke. Writes design.csv, design.json (with "
                                   "the recommended damper's specification), design.png and the recommended damper, "
                                   "seat and law presets.")
    add_scenario_options(p)
    p.add_argument("--config", type=Path, default=None, metavar="STUDY.toml",
                   help="the study whose cases are run (a file or a shipped name: floors, realistic, paper)")
    p.add_argument("--off", default="1,5", help="off-state force scales, comma-separated [1,5]")
    p.add_argument("--range", dest="spread", default="1", help="force-range scales [1]")
    p.add_argument("--spring", default="1,2", help="seat spring scales [1,2]")
    p.add_argument("--friction", default="1", help="seat friction scales [1]")
    p.add_argument("--law", default="fw-sky-adapt", help="the shipped law [fw-sky-adapt]")
    p.add_argument("--trials", type=count(0, 100000), default=30,
                   help="tuning trials per design (0: the law's shipped preset on every design) [30]")
    p.add_argument("--tune-objective", default="comfort-worst",
                   choices=("aw", "vdv", "aw-worst", "comfort", "comfort-worst"),
                   help="what each design's tune minimises (mrseat tune --objective) [comfort-worst]")
    p.add_argument("--design-duration", type=real(1, 3600, unit="s"), default=20.0,
                   help="each case shortened to this [s] (0: as the study has it) [20]")
    p.add_argument("--design-seeds", type=count(1, 100), default=2, help="seeds per case [2]")
    add_worker_options(p)
    p.add_argument("--out", type=Path, default=Path("design"), help="output folder [design]")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def _scales(text: str, what: str) -> list[float]:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..design import DesignError

    try:
        return [float(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise DesignError(f"--{what} takes comma-separated numbers, got {text!r}") from None


def _check_options(a) -> tuple:
    """The design axes (off, range, spring, friction scales) of the parsed options ``a``, with its seeds and
    duration checked: one :class:`~mrseat.design.DesignError` line for a value out of range."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..design import DesignError

    off, spread, spring = _scales(a.off, "off"), _scales(a.spread, "range"), _scales(a.spring, "spring")
    friction = _scales(a.friction, "friction")
    if not 1 <= a.design_seeds <= 100:
        raise DesignError(f"--design-seeds must be in [1, 100], got {a.design_seeds}")
    if not (a.design_duration == 0 or 1.0 <= a.design_duration <= 3600.0):
        raise DesignError(f"--design-duration must be 0 or in [1, 3600] s, got {a.design_duration:g}")
    return off, spread, spring, friction


def run(a) -> int:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..controllers import make
    from ..design import design_study
    from ..errors import Interrupted
    from ..study import build, load
    from .simulate import prepare_out, scenario_overrides

    off, spread, spring, friction = _check_options(a)
    make(a.law)  # an unknown law: one line before any work
    data, origin = ({}, "command line") if a.config is None else (load(a.config), str(a.config))
    over = scenario_overrides(a)
    over["seeds"] = a.design_seeds
    if a.design_duration:
        over.setdefault("duration", a.design_duration)
    study = build(data, origin, overrides=over, controllers=[a.law], references=False)
    prepare_out(a.out)
    n = len(off) * len(spread) * len(spring) * len(friction)
    how = f"re-tuned per design ({a.trials} trials, {a.tune_objective})" if a.trials else "its shipped preset"
    print(f"mrseat design: {n} design(s) x {len(study.cases)} case(s), {a.law} {how}; out {a.out}/", flush=True)
    bar = None
    if not a.no_progress and sys.stderr.isatty():
        # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
        from tqdm import tqdm

        bar = tqdm(total=n * len(study.cases) + len(study.cases), desc="designs", unit="case")
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..outputs import Staged

    # the comparisons finished so far, kept beside the folder until the study completes: the same command
    # run again after Ctrl-C or a kill resumes from them
    journal = a.out.parent / f"{a.out.name}.partial.journal"
    try:
        with Staged(a.out) as stage:  # Ctrl-C or a failure: a.out keeps the last study whole
            s = design_study(study, off, spread, spring, a.law, stage.root, jobs=a.jobs, scheduler=a.scheduler,
                             progress=(lambda k, t: bar.update()) if bar else None, journal=journal,
                             friction=friction, trials=a.trials, tune_objective=a.tune_objective,
                             say=lambda line: print(line, flush=True))
            stage.commit()
    except KeyboardInterrupt:
        raise Interrupted(f"interrupted: {a.out}/ keeps what it had; the finished comparisons are in {journal}, "
                          "the same command resumes from them") from None
    finally:
        if bar:
            bar.close()
    journal.unlink(missing_ok=True)
    return _report(s, a.law, a.out, a.trials)


def _report(s: dict, law: str, out: Path, trials: int) -> int:
    """Print the design study's summary ``s`` (design.json's content) of ``law`` written to ``out`` (``trials``:
    the law was re-tuned per design); the exit status."""
    if s["runs"]["from_journal"]:
        print(f"resumed: {s['runs']['from_journal']} of {s['runs']['comparisons']} comparisons from the journal")
    rows = ("passive-best", law)
    print(f"{'design':42s} " + " ".join(f"{r:>22s}" for r in rows) + "   (a_w / passive-ref's: mean, worst case)")
    for d in s["designs"]:
        v = d["aw_vs_passive_ref"]
        flag = "" if d["law_hits_within_passive_ref"] else "  (more end-stop hits than passive-ref)"
        print(f"{d['design']:42s} " + " ".join(f"{v[r]['mean']:10.2f} {v[r]['worst']:10.2f} " for r in rows) + flag)
    r = s["recommended"]
    if not r.get("beats_passive_ref", True):
        print(f"no design of this sweep beats passive-ref in every case with no more end-stop hits: the closest is "
              f"{r['design']}; its presets are written as recommended_*.json, not a recommendation")
    print(f"recommended: {r['design']} ({law} x {r['aw_vs_passive_ref'][law]['worst']:.2f} of passive-ref's a_w "
          f"in the worst case, x {r['aw_vs_passive_ref'][law]['mean']:.2f} on the mean); wrote {out}/: design.csv, "
          "design.json, design.png, recommended_damper.json, recommended_seat.json"
          + (", recommended_law.json" if trials else ""))
    return 0
