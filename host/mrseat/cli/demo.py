"""``mrseat demo``: the main job.

1. The CAN HIL: ``mrseat hil run`` on the default bus (vcan0 if it is up, else
   the in-process bus), the paper's scenario (ISO 8608 class C at 10 m/s,
   2 kHz), the full firmware chain (``fw-adrc``: supervisor, estimators, ADRC,
   semi-active limiter, analytic inverse, in C), 10 s, lock-step, frame log.
2. The offline comparison of every reference controller on the same scenario
   (3 seeds x 60 s): passive, best constant current, PID, ADRC (Table 3 and
   tuned), skyhook, each with the analytic and the perfect inverse, the ideal
   active skyhook, and the C firmware's fw-adrc, fw-pid and fw-adrc-anfis.

Both reports go to the folder it names (``hil/`` and ``comparison/`` inside).
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

DEMO_CONTROLLERS = ("passive,passive-best,pid,pid-perfect,adrc,adrc-perfect,adrc-tuned,adrc-tuned-perfect,"
                    "skyhook,skyhook-perfect,active-skyhook,fw-adrc,fw-pid,fw-adrc-anfis")


def add_parser(sub) -> None:
    p = sub.add_parser("demo", help="run the main demonstration (HIL run + offline comparison)",
                       description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("mrseat-demo"), help="report folder [mrseat-demo]")
    p.add_argument("--hil-duration", type=float, default=10.0, help="HIL run length [s] [10]")
    p.add_argument("--duration", type=float, default=60.0, help="offline run length per seed [s] [60]")
    p.add_argument("--seeds", type=int, default=3, help="offline seeds [3]")
    p.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1), help="parallel processes")
    p.add_argument("--no-compare", action="store_true", help="only the HIL run")
    p.set_defaults(func=run)


def run(a) -> int:
    from ..simulate import Scenario
    from . import hil
    from .simulate import parse_controllers, run_comparison

    out = a.out.resolve()
    print(f"mrseat demo: report in {out}/", flush=True)
    h = argparse.Namespace(input="iso8608", road="C", speed=10.0, floor_class=1, duration=a.hil_duration, fs=2000.0,
                           road_fs=None, mass=80.0, seeds=1, seed=0, delay=0.0, sensing="measured", damper="table2",
                           tau=None, end_stops=False, frames=False, settle=None, controller="fw-adrc", bus="auto",
                           interface=None, channel=None, bitrate=1e6, status_rate=10.0, log_format="blf",
                           out=a.out / "hil", fault=[], fault_seed=0, realtime=False)
    print("== 1. CAN HIL: mrseat hil run --controller fw-adrc --duration %g" % a.hil_duration, flush=True)
    hil.run(h)
    if a.no_compare:
        return 0
    print("\n== 2. offline comparison, %d seeds x %g s" % (a.seeds, a.duration), flush=True)
    sc = Scenario(duration=a.duration, seeds=a.seeds).validate()
    run_comparison(sc, parse_controllers(DEMO_CONTROLLERS), a.out / "comparison", a.jobs, 500.0, True,
                   progress=sys.stderr.isatty(), title="mrseat demo")
    return 0
