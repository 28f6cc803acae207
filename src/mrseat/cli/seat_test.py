"""``mrseat seat-test``: the ISO 5007 seat test, simulated, for a damper preset and a controller (mrseat.seat_test).

    mrseat seat-test [--controller fw-sky-adapt] [--damper mr] [--seat mr] [--person seated] [--class 1 2 3] [--runs 3]
                     [--duration 60] [--amplitude 0.02] [--seat-limit X] [--transmissibility-limit Y] [-o OUT]

Writes OUT/report.md (the report to file, with its figures), OUT/results.json, OUT/seat_test.csv,
OUT/input_psd.png, OUT/seat_factor.png and OUT/transmissibility.png. What of the standard is followed and what is assumed:
:mod:`mrseat.seat_test` and docs/seat-test.md.
"""
from __future__ import annotations

import sys
from pathlib import Path

from .options import count, real


def add_parser(sub) -> None:
    from .simulate import add_worker_options  # a sibling subcommand's options: the same words everywhere

    p = sub.add_parser("seat-test", help="the ISO 5007 seat test, simulated: SEAT factor and damping test, one report",
                       description=__doc__.splitlines()[0])
    p.add_argument("--controller", default="fw-sky-adapt",
                   help="the controller under test [fw-sky-adapt, the shipped chain]")
    p.add_argument("--damper", default="mr", help="damper preset name or file [mr, the MR damper as designed]")
    p.add_argument("--seat", default="mr", help="seat preset name or file [mr, the MR seat as designed]")
    p.add_argument("--person", default="seated",
                   help="the test persons' model: a person preset or file, or 'seat' (the seat file's own body, "
                        "Table 4's) [seated]")
    p.add_argument("--class", dest="classes", type=count(1, 3), nargs="+", default=[1, 2, 3],
                   help="ISO 5007 input classes (tractor mass: 1 up to 3.6 t, 2 3.6-6.5 t, 3 over 6.5 t) [1 2 3]")
    p.add_argument("--runs", type=count(1, 100), default=3, help="runs (floor realisations) per class and person [3]")
    p.add_argument("--duration", type=real(2, 3600, unit="s"), default=60.0, help="length of each run [s] [60]")
    p.add_argument("--fs", type=real(500, 20000, unit="Hz"), default=2000.0, help="control and sample rate [Hz] [2000]")
    p.add_argument("--tau", type=real(0, 1, unit="s"), default=None, help="current-driver lag [s] [the scenario's]")
    p.add_argument("--amplitude", type=real(0, 0.1, lo_open=True, unit="m"), default=0.02,
                   help="damping test: sine displacement amplitude [m] [0.02]")
    p.add_argument("--freqs", default=None, metavar="F1,F2,...",
                   help="damping test: frequencies [Hz] [22 from 0.5 to 4 Hz, log-spaced]")
    p.add_argument("--seat-limit", type=real(0, 10, lo_open=True), default=None,
                   help="acceptance: the largest SEAT factor (none: reported, not judged)")
    p.add_argument("--transmissibility-limit", type=real(0, 100, lo_open=True), default=None,
                   help="acceptance: the largest transmissibility at resonance (none: reported, not judged)")
    add_worker_options(p)
    p.add_argument("-o", "--out", type=Path, default=Path("seat-test"), help="output folder [seat-test]")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def _freqs(text: str | None) -> tuple[float, ...] | None:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..seat_test import SeatTestError

    if text is None:
        return None
    try:
        return tuple(float(t) for t in text.split(",") if t.strip())
    except ValueError:
        raise SeatTestError(f"--freqs takes comma-separated frequencies in Hz, got {text!r}") from None


def run(a) -> int:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..controllers import make
    from ..models.bouc_wen import BoucWenParams
    from ..models.seat import SeatParams
    from ..outputs import Staged
    from ..seat_test import SeatTestSpec, steps, write_report
    from ..seat_test import run as run_test

    spec = SeatTestSpec(controller=a.controller, damper=a.damper, seat=a.seat, person=a.person,
                        classes=tuple(dict.fromkeys(a.classes)), runs=a.runs, duration=a.duration, fs=a.fs,
                        tau=a.tau, amplitude=a.amplitude,
                        seat_limit=a.seat_limit, transmissibility_limit=a.transmissibility_limit,
                        **({"freqs": _freqs(a.freqs)} if a.freqs is not None else {}))
    spec.check()
    make(a.controller)  # an unknown controller, damper or seat: one line before any work
    BoucWenParams.preset(a.damper)
    SeatParams.preset(a.seat)
    spec.scenario(input="iso5007", floor_class=spec.classes[0])
    print(f"mrseat seat-test: {a.controller} on {a.damper}/{a.seat}, classes {', '.join(map(str, spec.classes))}, "
          f"{spec.runs} x {spec.duration:g} s per class and person, damping test at {len(spec.freqs)} frequencies; "
          f"out {a.out}/", flush=True)
    bar = None
    if not a.no_progress and sys.stderr.isatty():
        # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
        from tqdm import tqdm

        bar = tqdm(total=steps(spec), desc="seat test", unit="step")
    with Staged(a.out) as stage:  # Ctrl-C or a failure: OUT keeps the last report whole
        res = run_test(spec, jobs=a.jobs, on_step=bar.update if bar else None, scheduler=a.scheduler)
        if bar:
            bar.close()
        written = write_report(res, stage.root, ["mrseat", *sys.argv[1:]] if sys.argv[1:2] == ["seat-test"] else None)
        stage.commit()
    print(f"{'class':5s} {'person':14s} {'seat':16s} {'SEAT surface':>15s} {'a_w operator':>15s}")
    for (c, op), by_row in res.random.items():
        for row, v in by_row.items():
            print(f"{c:<5d} {op:14s} {row:16s} {v['seat_factor_surface']['mean']:7.3f} ± {v['seat_factor_surface']['sd']:5.3f} "
                  f"{v['aw_operator']['mean']:7.3f} ± {v['aw_operator']['sd']:5.3f}")
    for row, d in res.damping.items():
        what = " (no resonance peak)" if d["no_peak"] else ""
        print(f"damping test, {row}: largest transmissibility {d['t_res']:.3f} at {d['f_res']:g} Hz{what}")
    print(f"wrote {a.out}/" + ", ".join(p.name for p in written))
    return 0
