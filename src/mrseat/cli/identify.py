"""``mrseat identify``: Bouc-Wen parameters from constant-current test-rig records (paper Sect. 2).

    mrseat identify DATA.csv [DATA2.csv ...] [-o OUT] [--mode levels|joint|driven] [--model both]
                    [--x-col x --v-col v --i-col current --f-col force --t-col t]
                    [--x-scale 1 --v-scale 1 --i-scale 1 --f-scale 1] [--fs HZ] [--A A]

``levels`` / ``joint``: each CSV holds one or several constant-current levels (split where the
current changes). ``driven``: one record whose command (current, or the driver's voltage) varies; the
paper's Bouc-Wen and Spencer et al.'s modified Bouc-Wen are fitted with the driver's first-order lag,
on the first 70 % of the record, and checked on the rest (OUT/damper.json, OUT/spencer.json). The
columns are named by the options and scaled to mm, mm/s, A and N (e.g. ``--x-col D --x-scale 10``
for displacement in cm). Writes OUT/damper.json (a damper preset: ``mrseat simulate --damper
OUT/damper.json``), OUT/fit.json (parameters per level; per test the NRMSE (rms error over the rms of the
measured force), R^2 and the range NRMSE (rms error over max - min)) and OUT/fig4.png.

    mrseat identify evaluate PRESET [PRESET ...] DATA.csv [-o OUT] [--command-unit A|V] [column options]

scores damper presets on a record without fitting: each PRESET is a Bouc-Wen damper file or shipped
name (``table2``, a ``damper.json`` of this command) or a Spencer file or shipped name (``spencer.json``,
``spencer-1997``: the published values). Each runs along the record's displacement, velocity and
command; the table gives NRMSE, R^2, range NRMSE and rms error against the measured force, and
OUT/evaluate.json, OUT/evaluate.csv and OUT/evaluate.png (measured against predicted) are written. A
record literally named ``evaluate`` is given as ``./evaluate``.
See :mod:`mrseat.identify` for the model and its assumptions.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .options import count, one_line_record_warnings, real, window


class _Help(argparse.Action):
    """``-h``: the fit's help, or after ``evaluate`` the evaluation's (its own usage and options)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        data = getattr(namespace, "data", None) or []
        (_evaluate_parser(parser.prog) if data[:1] == ["evaluate"] else parser).print_help()
        parser.exit()


def _evaluate_parser(prog: str) -> argparse.ArgumentParser:
    """The evaluation's options, for its help (``identify evaluate --help``); the one parser parses both."""
    e = argparse.ArgumentParser(prog=f"{prog} evaluate", add_help=False,
                                description="Score Bouc-Wen or Spencer presets on a record without fitting: "
                                "OUT/evaluate.json, evaluate.csv (NRMSE = rms error / sd of the force, per "
                                "preset) and evaluate.png (docs/identification.md).")
    e.add_argument("preset", nargs="+", metavar="PRESET", help="damper preset names or JSON files")
    e.add_argument("record", metavar="DATA.csv", help="the record (the last positional)")
    e.add_argument("-o", "--out", type=Path, default=Path("mrseat-identify"), help="output folder [mrseat-identify]")
    _record_options(e)
    return e


def _record_options(p) -> None:
    """The options that read a record (columns, scales, rate, stride, settling, window, command unit, screening),
    for a fit and an evaluation alike."""
    for col, default, unit in (("x", "x", "mm"), ("v", "v", "mm/s"), ("i", "current", "A (V for a voltage-driven "
                                                                                  "record)"), ("f", "force", "N")):
        p.add_argument(f"--{col}-col", default=default, help=f"column name [{default}]")
        p.add_argument(f"--{col}-scale", type=real(nonzero=True), default=1.0, help=f"factor from the column's unit to {unit} [1]")
    p.add_argument("--t-col", default="t", help="time column, for the rate when --fs is not given [t]")
    p.add_argument("--fs", type=real(1, 1e7, unit="Hz"), default=None, help="sample rate [Hz] (default: from the time column)")
    p.add_argument("--settle", type=real(0, 1e4, unit="s"), default=None,
                   help="seconds at the start of each test left out of the fit [10 %% of the test]")
    p.add_argument("--window", type=window, default=None, metavar="T0:T1",
                   help="use only the samples from T0 to T1 seconds after the record's start")
    p.add_argument("--command-unit", choices=("A", "V"), default=None,
                   help="driven mode and evaluate: the record's command is a coil current (A) or the driver's "
                        "voltage (V); a voltage fit is labelled so in the preset, which the plant then refuses "
                        "[A; a warning when the command column's name or range says volts]")
    p.add_argument("--stride", type=count(1, 10**6), default=1,
                   help="driven mode and evaluate: use every N-th sample [1]")
    p.add_argument("--strict", action="store_true",
                   help="refuse a record with clipped, stuck or jumping samples (default: warn, naming them)")


def add_parser(sub) -> None:
    p = sub.add_parser("identify", help="fit Bouc-Wen parameters to test-rig data (or score presets: identify evaluate)",
                       add_help=False, description=__doc__.splitlines()[0] + " Or: `mrseat identify evaluate PRESET [PRESET ...] "
                       "DATA.csv` scores Bouc-Wen or Spencer presets on a record without fitting (the column options "
                       "as for a fit; docs/identification.md).")
    p.add_argument("-h", "--help", action=_Help, help="show this help (after evaluate: the evaluation's) and exit")
    p.add_argument("data", nargs="+", metavar="DATA", help="CSV file(s) with displacement, velocity, current, force; "
                   "or: evaluate PRESET [PRESET ...] DATA.csv")
    p.add_argument("-o", "--out", type=Path, default=Path("mrseat-identify"), help="output folder [mrseat-identify]")
    p.add_argument("--mode", choices=("levels", "joint", "driven"), default="levels",
                   help="per level then quadratics in I (levels), all parameters over all tests (joint), or one "
                        "record with a varying command and the driver's lag (driven)")
    p.add_argument("--model", choices=("both", "bouc-wen", "spencer"), default="both",
                   help="driven mode: which model(s) to fit [both]")
    p.add_argument("--check-fraction", type=real(0.05, 0.95), default=0.3,
                   help="driven mode: the end of the record held out to check the fit [0.3]")
    _record_options(p)
    p.add_argument("--A", type=real(0, 1e6, lo_open=True), default=None,
                   help="Bouc-Wen A, held fixed (alpha and A are not separately identifiable for n = 1) "
                        "[Table 2's, mrseat.identify.FIXED_A]")
    p.add_argument("--name", default="identified", help="preset name written into damper.json")
    p.add_argument("--bound", type=_bound, action="append", default=[], metavar="NAME=LO:HI",
                   help="levels and joint modes: the search box of a level fit's parameter (c0, k0, x0, alpha, "
                        "beta, gamma; Table 1's units) instead of Table 1's (repeatable)")
    p.set_defaults(func=run)


def _note_uncompiled() -> None:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..jit import MISSING
    from ..models.damper_recursions import COMPILED

    if not COMPILED:
        sys.stderr.write(f"mrseat identify: {MISSING}\n")


class _fitting:
    """Around a fit: BLAS at one thread (threadpoolctl: the figures do not depend on what else runs),
    and Ctrl-C as one line (numba's compiled loops turn it into a SystemError whose context is the
    KeyboardInterrupt)."""

    def __enter__(self):
        # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
        from threadpoolctl import threadpool_limits

        self.limits = threadpool_limits(1)
        return self

    def __exit__(self, exc_type, exc, tb):
        # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
        from ..errors import Interrupted

        self.limits.unregister()
        if exc_type is KeyboardInterrupt or (exc_type is SystemError and isinstance(exc.__context__, KeyboardInterrupt)):
            raise Interrupted("interrupted during the fit; nothing written") from None
        return False


class _progress:
    """A bar of model evaluations on stderr (tqdm; hidden when stderr is not a terminal): a fit's
    length depends on the data, so it counts evaluations and their rate rather than a percentage."""

    def __enter__(self):
        # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
        from tqdm import tqdm

        self.bar = tqdm(desc="mrseat identify: fitting", unit=" evaluations", leave=False,
                        disable=not sys.stderr.isatty(), file=sys.stderr)
        return self.bar.update

    def __exit__(self, *exc):
        self.bar.close()
        return False


def run(a) -> int:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from .. import identify as idf

    one_line_record_warnings("mrseat identify")
    _note_uncompiled()
    with _fitting():
        return run_evaluate(a) if a.data[0] == "evaluate" else _run(a, idf)


def _run(a, idf) -> int:
    a.data = [Path(d) for d in a.data]
    try:  # before the fit, so an unwritable folder costs no fitting time
        a.out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise idf.IdentifyError(f"cannot create the output folder {a.out}: {e.strerror}") from None
    if a.mode == "driven":
        return run_driven(a)
    tests = []
    for path in a.data:
        tests += idf.read_csv(path, a.x_col, a.v_col, a.i_col, a.f_col, a.t_col, a.x_scale, a.v_scale,
                              a.i_scale, a.f_scale, fs=a.fs, window=a.window, strict=a.strict)
    with _progress() as tick:
        fixed_a = idf.FIXED_A if a.A is None else a.A  # Table 2's A unless --A gives one
        res = idf.identify(tests, mode=a.mode, A=fixed_a, name=a.name, settle=a.settle, progress=tick,
                           bounds=dict(a.bound))
    written = idf.write_results(res, tests, a.out, ", ".join(str(p) for p in a.data))
    p = res.params
    print(f"Bouc-Wen ({res.mode}), n = 1, A = {p.A:g} (held):")
    print(f"  c0(I)    = {p.c0_poly[0]:.4f} + {p.c0_poly[1]:.4f} I + {p.c0_poly[2]:.4f} I^2  N s/mm")
    print(f"  alpha(I) = {p.alpha_poly[0]:.3f} + {p.alpha_poly[1]:.3f} I + {p.alpha_poly[2]:.3f} I^2  N/mm")
    print(f"  k0 = {p.k0:.4f} N/mm, x0 = {p.x0:.4f} mm, beta = {p.beta:.4f}, gamma = {p.gamma:.4f} 1/mm")
    print(f"{'test':24s} {'I [A]':>6s} {'NRMSE':>7s} {'R2':>7s} {'NRMSE/range':>11s}   (NRMSE: rms error / sd of F, = sqrt(1 - R2))")
    for q in res.quality:
        print(f"{q['test']:24s} {q['current']:6.3f} {q['nrmse']:7.4f} {q['r2']:7.4f} {q['nrmse_range']:11.4f}")
    for lf in res.levels:
        if lf.at_bound:
            box = dict(idf.TABLE1_BOUNDS, **dict(a.bound))
            names = ", ".join(f"{k} = {lf.params[k]:.4g} (bounds {box[k][0]:g}:{box[k][1]:g})" for k in lf.at_bound)
            sys.stderr.write(f"mrseat identify: warning: {lf.test} ({lf.current:g} A): {names} left on the search "
                             "box's bound: constrained there, not identified (--bound NAME=LO:HI widens it; fit.json "
                             "has every level's standard errors)\n")
    for w in written:
        print(f"wrote {w}")
    return 0


def _bound(text: str) -> tuple[str, tuple[float, float]]:
    try:
        name, rng = text.split("=", 1)
        lo, hi = (float(x) for x in rng.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not NAME=LO:HI (e.g. x0=0:20)") from None
    return name.strip(), (lo, hi)


#: above this a command column is not a coil current of a seat damper (they run at 0-2 A) [A]
CURRENT_PLAUSIBLE = 3.0


def _command_unit(a, rec) -> str:
    """The record's command unit: ``--command-unit``, else A, with a warning (stderr, one line) when the command
    column's name or its range says it is the driver's voltage."""
    if a.command_unit:
        return a.command_unit
    name = str(a.i_col)
    says_volts = any(k in name.lower() for k in ("volt", "[v]", "(v)")) or name.endswith(("_V", " V"))
    top = float(max(abs(rec.cmd).max(), 0.0))
    if says_volts or top > CURRENT_PLAUSIBLE:
        why = f"its name {name!r} says volts" if says_volts else f"it reaches {top:g}, above {CURRENT_PLAUSIBLE:g} A"
        print(f"mrseat identify: warning: the command column is read as a coil current (A), but {why}; give "
              "--command-unit V for a voltage-driven record (or --command-unit A to say it is a current)",
              file=sys.stderr, flush=True)
    return "A"


def run_driven(a) -> int:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from .. import identify as idf

    if len(a.data) != 1:
        raise idf.IdentifyError("driven mode takes one record")
    rec = idf.read_record(a.data[0], a.x_col, a.v_col, a.i_col, a.f_col, a.t_col, a.x_scale, a.v_scale, a.i_scale,
                          a.f_scale, fs=a.fs, stride=a.stride, window=a.window, strict=a.strict)
    fits = []
    with _progress() as tick:
        if a.model in ("both", "bouc-wen"):
            fixed_a = idf.FIXED_A if a.A is None else a.A  # Table 2's A unless --A gives one
            fits.append(idf.fit_bouc_wen_driven(rec, A=fixed_a, settle=a.settle, check_fraction=a.check_fraction,
                                                name=a.name, progress=tick))
        if a.model in ("both", "spencer"):
            fits.append(idf.fit_spencer(rec, settle=a.settle, check_fraction=a.check_fraction, progress=tick))
    written = idf.write_driven(rec, fits, a.out, str(a.data[0]), _command_unit(a, rec))
    print(f"{rec.name}: {len(rec.x)} samples at {rec.fs:g} Hz; fit on the first {1 - a.check_fraction:.0%}, "
          f"checked on the rest")
    _print_fits(fits)
    if len(fits) > 1:
        best = min(fits, key=lambda ft: ft.check.get("nrmse", ft.fit["nrmse"]))
        print(f"better on the held-out part: {best.model}")
    for w in written:
        print(f"wrote {w}")
    return 0


def _print_fits(fits) -> None:
    """The driven fits' scores (fit and check NRMSE and R², time), their published starts, their parameters, and a
    warning line for a lag out of range or a search stopped at its cap (``fits``: :class:`mrseat.identify.DrivenFit`)."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from .. import identify as idf

    print(f"{'model':10s} {'fit NRMSE':>10s} {'fit R2':>7s} {'check NRMSE':>12s} {'check R2':>9s} {'time [s]':>9s}")
    for ft in fits:
        c = ft.check or {"nrmse": float("nan"), "r2": float("nan")}
        print(f"{ft.model:10s} {ft.fit['nrmse']:10.4f} {ft.fit['r2']:7.4f} {c['nrmse']:12.4f} {c['r2']:9.4f} "
              f"{ft.seconds:9.1f}")
    for ft in fits:
        if ft.start:
            c = ft.start["check"] or {"nrmse": float("nan"), "r2": float("nan")}
            print(f"{'(start)':10s} {ft.start['fit']['nrmse']:10.4f} {ft.start['fit']['r2']:7.4f} {c['nrmse']:12.4f} "
                  f"{c['r2']:9.4f}   {ft.model} at its start (Spencer et al. 1997's published values)")
    for ft in fits:
        if ft.model == "bouc-wen":
            p = ft.params
            print(f"bouc-wen: c0(u) = {p.c0_poly[0]:.4f} + {p.c0_poly[1]:.4f} u + {p.c0_poly[2]:.4f} u^2 N s/mm; "
                  f"alpha(u) = {p.alpha_poly[0]:.3f} + {p.alpha_poly[1]:.3f} u + {p.alpha_poly[2]:.3f} u^2 N/mm;")
            print(f"          k0 = {p.k0:.4f} N/mm, x0 = {p.x0:.3f} mm, beta = {p.beta:.4g}, gamma = {p.gamma:.4f} "
                  f"1/mm, A = {p.A:g} (held), driver lag tau = {1e3 * p.tau:.2f} ms")
        else:
            p = ft.params
            print("spencer:  " + ", ".join(f"{k} = {getattr(p, k):.4g}" for k in idf.SPENCER_FREE)
                  + f" (A = {p.A:g}, n = {p.n:g} held)")
    for ft in fits:
        lag = idf.lag_warning(ft.params) if ft.model == "bouc-wen" else None
        if lag:
            sys.stderr.write(f"mrseat identify: warning: {lag}\n")
        if ft.capped:
            sys.stderr.write(f"mrseat identify: warning: {ft.model} stopped at its evaluation cap ({ft.nfev} "
                             "evaluations) before it converged: its parameters are where the search was, not an "
                             "optimum (fit.json says so)\n")


def run_evaluate(a) -> int:
    """``mrseat identify evaluate PRESET [PRESET ...] DATA.csv``: score presets on a record, no fit."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from .. import identify as idf
    from ..outputs import Staged

    args = a.data[1:]
    if len(args) < 2:
        raise idf.IdentifyError("evaluate takes one or more presets and then one record: "
                                "mrseat identify evaluate PRESET [PRESET ...] DATA.csv")
    presets, data = args[:-1], Path(args[-1])
    rec = idf.read_record(data, a.x_col, a.v_col, a.i_col, a.f_col, a.t_col, a.x_scale, a.v_scale, a.i_scale,
                          a.f_scale, fs=a.fs, stride=a.stride, window=a.window, strict=a.strict)
    unit = _command_unit(a, rec)
    evals = [idf.evaluate(rec, p, command_unit=unit, settle=a.settle) for p in presets]  # all checked first
    with Staged(a.out) as st:
        idf.write_evaluation(rec, evals, st.root, str(data))
        written = st.commit()
    print(f"{rec.name}: {len(rec.x)} samples at {rec.fs:g} Hz, command in {unit}; every sample after "
          f"the settle time scored (NRMSE: rms error / sd of F, = sqrt(1 - R2))")
    print(f"{'preset':28s} {'model':9s} {'NRMSE':>7s} {'R2':>7s} {'NRMSE/range':>11s} {'rms err [N]':>11s}")
    for e in evals:
        q = e.quality
        print(f"{e.preset:28s} {e.model:9s} {q['nrmse']:7.4f} {q['r2']:7.4f} {q['nrmse_range']:11.4f} "
              f"{q['rmse_N']:11.2f}")
    for w in written:
        print(f"wrote {a.out / w}")
    return 0
