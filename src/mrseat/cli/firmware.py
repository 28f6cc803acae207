"""``mrseat firmware``: fixed-point design and headroom of the C controller.

    mrseat firmware design [--law adrc] [--preset tuned] [--fs 2000]
    mrseat firmware headroom [--controller fw-adrc] [scenario options]

``design`` prints every coefficient of ``mrs_controller_cfg_t`` (mantissa,
shift, value, relative rounding error). ``headroom`` runs the closed loop with
the C controller and prints, for every fixed-point state, its peak on the run,
the fraction of its full scale and the headroom in bits.
"""
from __future__ import annotations

import sys

from ..errors import InputError
from .options import real


def add_parser(sub) -> None:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from .simulate import add_scenario_options

    p = sub.add_parser("firmware", help="fixed-point design and headroom of the C controller",
                       description=__doc__.splitlines()[0])
    fsub = p.add_subparsers(dest="fw_command", metavar="ACTION", parser_class=type(p))
    fsub.required = True
    d = fsub.add_parser("design", help="print the controller's fixed-point coefficients")
    d.add_argument("--law", default="adrc", help="adrc, pid or passive [adrc]")
    d.add_argument("--preset", default="tuned", help="ADRC preset: tuned or table3 [tuned]")
    d.add_argument("--fs", type=real(100, 100000, unit="Hz"), default=2000.0, help="control rate [Hz] [2000]")
    d.add_argument("--damper", default="table2", help="damper preset [table2]")
    d.set_defaults(func=run_design)
    h = fsub.add_parser("headroom", help="peak of every fixed-point state on a closed-loop run")
    add_scenario_options(h)
    h.add_argument("--controller", default="fw-adrc", help="fw-adrc, fw-adrc-table3, fw-pid [fw-adrc]")
    h.set_defaults(func=run_headroom)


def run_design(a) -> int:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..controllers.laws import ADRC_PRESETS
    from ..fw import coefficients
    from ..models.bouc_wen import BoucWenParams

    if a.preset not in ADRC_PRESETS:
        raise InputError(f"unknown ADRC preset {a.preset!r}; use one of {', '.join(ADRC_PRESETS)}")
    if not a.fs > 0:
        raise InputError("--fs must be positive")
    cfg = coefficients.controller_config(a.law, BoucWenParams.preset(a.damper), 1.0 / a.fs, adrc=ADRC_PRESETS[a.preset])
    print(f"mrs_controller_cfg_t for law {a.law}, ADRC preset {a.preset}, {a.fs:g} Hz, damper {a.damper}")
    print(coefficients.format_design(cfg))
    return 0


class _PeakTracker:
    """Wraps a FirmwareController and records the peak of every C state after each step."""

    FIELDS = (("adrc.xi1", "adrc", "xi1", 2**31), ("adrc.xi2", "adrc", "xi2", 2**31),
              ("adrc.xi3", "adrc", "xi3", 2**31), ("pid.f_i", "pid", "f_i", 2**31),
              ("pid.dq", "pid", "dq", 2**31), ("est.v0", "est", "v0", 2**31), ("est.vs", "est", "vs", 2**31),
              ("est.zs", "est", "zs", 2**31), ("hyst.zeta", "hyst", "zeta", 2**31))

    def __init__(self, inner):
        self.inner = inner
        self.name = inner.name
        self.peaks = {f[0]: 0 for f in self.FIELDS}
        self.peaks["out.f_demand"] = 0
        self.peaks["out.current"] = 0

    def reset(self, ctx):
        self.inner.reset(ctx)
        self.cfg = self.inner.fw._cfg

    def step(self, s):
        cmd = self.inner.step(s)
        c = self.inner.fw._c
        for name, blk, fld, _ in self.FIELDS:
            v = abs(getattr(getattr(c, blk), fld))
            if v > self.peaks[name]:
                self.peaks[name] = v
        o = self.inner.fw._out
        self.peaks["out.f_demand"] = max(self.peaks["out.f_demand"], abs(o.f_demand))
        self.peaks["out.current"] = max(self.peaks["out.current"], abs(o.current))
        return cmd

    def table(self):
        full = {f[0]: f[3] for f in self.FIELDS}
        law = self.inner.law
        keep = {k: v for k, v in self.peaks.items()
                if not ((k.startswith("adrc") and law != "adrc") or (k.startswith("pid") and law != "pid"))}
        full["out.f_demand"] = int(self.cfg.adrc.f_max if law == "adrc" else self.cfg.pid.f_max)
        full["out.current"] = int(self.cfg.sup.i_max)
        return {k: (v, full[k]) for k, v in keep.items()}


def run_headroom(a) -> int:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..controllers.c_chain import FW_NAMES, FirmwareController
    from ..fw import coefficients
    from ..simulate import run_closed_loop
    from .simulate import scenario_from_args

    if a.controller not in FW_NAMES or a.controller == "fw-passive":
        raise InputError(f"--controller must be one of fw-adrc, fw-adrc-table3, fw-pid, got {a.controller!r}")
    sc = scenario_from_args(a)
    tracker = _PeakTracker(FirmwareController(a.controller))
    run_closed_loop(sc, tracker, sc.seed)
    print(f"headroom of {a.controller} on {sc.input} {sc.road} at {sc.speed:g} m/s, {sc.run_duration:g} s, seed {sc.seed}"
          " (out.* against their configured limits)")
    print(coefficients.format_headroom(coefficients.headroom_report(tracker.table())))
    sys.stdout.flush()
    return 0
