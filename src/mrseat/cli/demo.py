"""``mrseat demo``: the main job.

1. The CAN HIL: ``mrseat hil run`` on the default bus (vcan0 if it is up, else
   the in-process bus), the demo's scenario (the realistic ``tractor`` preset
   by default: a medium tractor's cab floor, driver lag, real sensors, end
   stops, the seat as built with the person as measured), the shipped firmware
   chain (``fw-sky-adapt``: supervisor, estimators, the adaptive skyhook with
   the tuned preset, semi-active limiter, analytic inverse, the driver lag's
   inverse, in C), 10 s, lock-step, frame log.
2. The offline comparison on the same scenario (3 seeds x 60 s): the
   references (passive, the best constant current that keeps the seat a
   suspension, passive-ref: the best linear passive seat of the same stroke,
   the clipped and the active LQR, the active skyhook), the shipped
   fw-sky-adapt and its float twin, fw-lqg and lqg, the tuned hybrid, skyhook with the
   analytic and the exact inverse, PID and the tuned ADRC, and the paper's
   chains in C: fw-adrc and fw-adrc-anfis.

3. One report, ``report.md`` in the folder: links to both, the offline loop run on the HIL's seed and duration
   over the same frames (equal to the HIL bit for bit, or it says which figure is not), why the HIL's a_w and
   the comparison's differ, and every row name defined (mrseat.controllers.glossary).

Both runs' folders are inside the one it names (``hil/`` and ``comparison/``). ``--preset paper`` runs it on
the paper's scenario instead; ``--quick`` shortens it to about half a minute (5 s HIL, one 20 s seed: figures
to see it work, not to compare laws by).
"""
from __future__ import annotations

import json
import os
import sys
from pathlib import Path

from .options import count, real

#: the shipped chain first, then what it is read against and the paper's laws
DEMO_CONTROLLERS = "fw-sky-adapt,sky-adapt,fw-lqg,lqg,fw-hybrid,skyhook,skyhook-exact,pid,adrc-tuned,fw-adrc,fw-adrc-anfis"


#: what --quick sets
QUICK = {"hil_duration": 5.0, "duration": 20.0, "seeds": 1}


def add_parser(sub) -> None:
    from .simulate import add_worker_options  # a sibling subcommand's options: the same words everywhere

    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..scenario_presets import PRESETS

    p = sub.add_parser("demo", help="run the main demonstration (HIL run + offline comparison)",
                       description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("mrseat-demo"), help="report folder [mrseat-demo]")
    p.add_argument("--preset", default="tractor", help=f"scenario preset: {', '.join(PRESETS)} [tractor]")
    p.add_argument("--hil-duration", type=real(0.1, 3600, unit="s"), default=10.0, help="HIL run length [s] [10]")
    p.add_argument("--duration", type=real(1, 36000, unit="s"), default=60.0, help="offline run length per seed [s] [60]")
    p.add_argument("--seeds", type=count(1, 100), default=3, help="offline seeds [3]")
    add_worker_options(p)
    p.add_argument("--no-compare", action="store_true", help="only the HIL run")
    p.add_argument("--quick", action="store_true",
                   help=f"a short demo: {QUICK['hil_duration']:g} s HIL, {QUICK['seeds']} seed of "
                        f"{QUICK['duration']:g} s offline (overrides those options)")
    p.set_defaults(func=run)


def run(a) -> int:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..controllers import SHIPPED
    from ..study import build
    from . import hil
    from .simulate import parse_controllers, run_study

    if a.quick:
        a.hil_duration, a.duration, a.seeds = QUICK["hil_duration"], QUICK["duration"], QUICK["seeds"]
    # everything checked before anything runs
    build({}, "demo", overrides={"preset": a.preset, "duration": a.hil_duration}, controllers=[SHIPPED],
          references=False)
    study = build({}, "demo", overrides={"preset": a.preset, "duration": a.duration, "seeds": a.seeds},
                  controllers=parse_controllers(DEMO_CONTROLLERS))
    study.name = f"demo on the {a.preset} preset"
    study.source = {"demo": {"preset": a.preset, "duration": a.duration, "seeds": a.seeds},
                    "controllers": study.controllers}
    out = a.out.resolve()
    print(f"mrseat demo: report in {out}/", flush=True)
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from . import build_parser

    h = build_parser().parse_args(["hil", "run", "--preset", a.preset, "--controller", SHIPPED, "--duration",
                                   repr(a.hil_duration), "--out", str(a.out / "hil")])
    print(f"== 1. CAN HIL: mrseat hil run --preset {a.preset} --controller {SHIPPED} --duration {a.hil_duration:g}",
          flush=True)
    hil.run(h)
    if a.no_compare:
        return 0
    print(f"\n== 2. offline comparison, {a.seeds} seeds x {a.duration:g} s", flush=True)
    run_study(study, a.out / "comparison", a.jobs, 500.0, True, progress=sys.stderr.isatty(), title="mrseat demo",
              command=sys.argv, scheduler=a.scheduler)
    print("\n== 3. the offline loop on the HIL's seed and duration, and the report", flush=True)
    write_report(a, h)
    print(f"wrote {out / 'report.md'}")
    return 0


def offline_twin(h, delay: float) -> dict:
    """The offline loop on the HIL run ``h``'s scenario, seed and duration, over the same frames and the command
    ``delay`` [s] the HIL had (hil.json's ``tx_delay_s``; ``simulate --frames --delay``): its metrics, as the
    HIL's results.json holds them."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..controllers import SHIPPED
    from ..simulate import compare
    from .simulate import scenario_from_args

    sc = scenario_from_args(h)
    sc.frames, sc.delay = True, delay
    results, _, _ = compare(sc, [SHIPPED], jobs=1, progress=False)
    return {k: v["mean"] for k, v in results[SHIPPED].items()}


def _equality_rows(hm: dict, twin: dict, differ: list[str]) -> list[str]:
    """The HIL-against-offline table's rows and its verdict: the HIL's figures ``hm`` beside the offline twin's
    ``twin`` (results.json's names and units), ``differ`` the names that are not equal."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..report import MARKDOWN_COLUMNS

    L = []
    for k, label, scale, nd in MARKDOWN_COLUMNS:
        cells = [f"{v * scale:.{nd}f}" if isinstance(v, (int, float)) else "–" for v in (hm.get(k), twin.get(k))]
        L.append(f"| {label} | {cells[0]} | {cells[1]} | {'**no**' if k in differ else 'bit for bit'} |")
    L += ["", (f"All {len(hm)} figures of results.json are equal bit for bit: the HIL is the offline loop run over "
               "CAN." if not differ else f"**{len(differ)} of {len(hm)} figures differ** "
               f"({', '.join(differ)}): the HIL and the offline loop are not the same run; "
               "report it."), ""]
    return L


def report_text(a, h, hil_res: dict, hil_stats: dict, comp: dict, twin: dict, command: list[str]) -> str:
    """report.md from the two runs' results.json (``hil_res``, ``comp``), the HIL's hil.json (``hil_stats``) and
    the offline twin's metrics (``twin``)."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from .. import __version__
    from ..controllers import SHIPPED
    from ..controllers.glossary import describe
    from ..report import markdown_table

    hcase = hil_res["cases"][0]
    hm = {k: v["mean"] for k, v in hcase["results"][SHIPPED].items()}
    differ = sorted(k for k in hm if not _same(hm[k], twin.get(k)))
    L = [f"# mrseat demo on the `{a.preset}` preset", "",
         f"`{' '.join(['mrseat', *command])}` (mrseat {__version__}). Two runs of the shipped chain `{SHIPPED}` "
         f"({describe(SHIPPED)}), then what they are read against.", "",
         "## 1. CAN HIL, lock-step", "",
         f"The C firmware as the ECU node, the plant as the damper driver's node, over python-can's "
         f"`{hil_stats['bus']['interface']}` bus at {hil_stats['bus']['bitrate'] / 1e3:g} kbit/s: "
         f"{h.duration:g} s, seed {h.seed if h.seed is not None else 0}, {hil_stats['frames_total']} frames "
         f"(log `hil/frames.blf`). E2E outcomes at the ECU: "
         + ", ".join(f"{f} {dict(o)}" for f, o in hil_stats["e2e_ecu"].items() if f != "other" and o)
         + f"; at the damper driver: {dict(hil_stats['e2e_plant'])}.", "",
         "Table: [hil/table.txt](hil/table.txt); results: [hil/results.json](hil/results.json); bus statistics: "
         "[hil/hil.json](hil/hil.json); plots in [hil/plots/](hil/plots/).", "",
         "### The offline loop on the HIL's seed and duration", "",
         f"`mrseat simulate --controllers {SHIPPED} --frames --delay {hil_stats['tx_delay_s'] * 1e6:.0f}e-6 --duration "
         f"{h.duration:g} --seed {h.seed if h.seed is not None else 0}` in this process: the same scenario, its "
         "frames' limits and the command delay of one CURRENT frame on the bus.", "",
         "| figure | HIL | offline | equal |", "|---|---:|---:|---|"]
    L += _equality_rows(hm, twin, differ)
    ccase = comp["cases"][0]
    L += ["## 2. Offline comparison", "",
          f"Every row on {a.seeds} seed(s) × {a.duration:g} s of the same scenario (mean ± sd over the seeds; "
          "references tuned on seeds 1000 and 1001, never on these). Table: [comparison/table.txt]"
          "(comparison/table.txt); results: [comparison/results.json](comparison/results.json); plots in "
          "[comparison/plots/](comparison/plots/).", "",
          f"Why the HIL's a_w ({hm['aw_operator']:.3f} m/s²) is not the comparison's "
          f"`{SHIPPED}` row: the HIL is one seed of {h.duration:g} s, the comparison the mean of {a.seeds} "
          f"seed(s) of {a.duration:g} s, each after its settling time; a floor's a_w itself varies from seed to "
          "seed and over a short run. The HIL equals the offline loop where both run the same seed and duration "
          "(above)." + (" `--quick` runs are too short to rank laws by." if a.quick else ""), "",
          markdown_table(ccase["results"])]
    L += ["", "SEAT = a_w at the seat surface / a_w of the floor (ISO 10326-1's pad, on the cushion; below 1 the seat "
          "isolates, above 1 it amplifies the floor); SEAT frame: the same on the suspended frame.", "",
          "## Row names", ""]
    for name in dict.fromkeys([*hcase["results"], *ccase["results"]]):
        L.append(f"- `{name}`: {describe(name)}")
    return "\n".join(L) + "\n"


def _same(a, b) -> bool:
    """Equal bit for bit, NaN equal to NaN (a figure a short run cannot give is NaN in both)."""
    return a == b or (isinstance(a, float) and isinstance(b, float) and a != a and b != b)


def write_report(a, h) -> None:
    """OUT/report.md (module docstring), written whole or not at all."""
    out = Path(a.out)
    hil_res = json.loads((out / "hil" / "results.json").read_text())
    hil_stats = json.loads((out / "hil" / "hil.json").read_text())
    comp = json.loads((out / "comparison" / "results.json").read_text())
    text = report_text(a, h, hil_res, hil_stats, comp, offline_twin(h, hil_stats["tx_delay_s"]), sys.argv[1:])
    tmp = out / f".partial-{os.getpid()}-report.md"
    tmp.write_text(text)
    os.replace(tmp, out / "report.md")
