"""``mrseat demo``: the main job -- the paper's scenario, every reference controller.

Until the CAN HIL exists this is the offline comparison: ISO 8608 class C at
10 m/s, 60 s at 2 kHz, 3 seeds, the passive, PID, ADRC (Table 3 and tuned),
skyhook and ideal active-skyhook controllers, each semi-active law with the
analytic and with the perfect inverse, and the C firmware's fw-adrc and fw-pid.
The report goes to the folder it names.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

DEMO_CONTROLLERS = ("passive,passive-best,pid,pid-perfect,adrc,adrc-perfect,adrc-tuned,adrc-tuned-perfect,"
                    "skyhook,skyhook-perfect,active-skyhook,fw-adrc,fw-pid,fw-adrc-anfis")


def add_parser(sub) -> None:
    p = sub.add_parser("demo", help="run the main demonstration (the paper's scenario)",
                       description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("mrseat-demo"), help="report folder [mrseat-demo]")
    p.add_argument("--duration", type=float, default=60.0, help="simulated time per run [s] [60]")
    p.add_argument("--seeds", type=int, default=3, help="number of seeds [3]")
    p.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1), help="parallel processes")
    p.set_defaults(func=run)


def run(a) -> int:
    from ..simulate import Scenario
    from .simulate import parse_controllers, run_comparison

    sc = Scenario(duration=a.duration, seeds=a.seeds).validate()
    names = parse_controllers(DEMO_CONTROLLERS)
    print(f"mrseat demo: the paper's scenario, report in {a.out.resolve()}/", flush=True)
    run_comparison(sc, names, a.out, a.jobs, 500.0, True, progress=sys.stderr.isatty(), title="mrseat demo")
    return 0
