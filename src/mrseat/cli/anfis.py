"""``mrseat anfis``: data, training, validation and compilation of the ANFIS inverse.

    mrseat anfis data --out DIR [--seed 0] [--hysteresis-input]
    mrseat anfis train -o MODEL.npz [--mfs 2 | --clusters R] [--epochs 30] [--ridge 1e-4]
                       [--seeds 3] [--hysteresis-input] [--set white-noise|sweep]
    mrseat anfis train --loop -o MODEL.npz [--config STUDY] [--law lqg] [--rounds 3] [--mfs 5,4]
                       [--kind envelope|state]            # trained in the loop (mrseat.training.loop)
    mrseat anfis validate MODEL.npz [--seed 0] [--seeds 1] [--plots DIR]
    mrseat anfis compile MODEL.npz -o firmware/generated/ [--form rules|lookup] [--check]
"""
from __future__ import annotations

import sys
from pathlib import Path

from ..errors import InputError
from .options import SEED, count, one_line_record_warnings, real, window


def add_parser(sub) -> None:
    p = sub.add_parser("anfis", help="ANFIS inverse: data, training, validation, C tables",
                       description=__doc__.splitlines()[0])
    a = p.add_subparsers(dest="anfis_command", metavar="ACTION", parser_class=type(p))
    a.required = True
    _add_data(a)
    _add_train(a)
    _add_validate(a)
    _add_compile(a)


def _add_data(a) -> None:
    d = a.add_parser("data", help="write the paper's training and checking sets")
    d.add_argument("--out", type=Path, required=True, help="output folder")
    d.add_argument("--seed", type=SEED, default=0)
    d.add_argument("--hysteresis-input", action="store_true", help="third input: observed hysteresis z, not v(k-1)")
    d.add_argument("--damper", default="table2")
    d.set_defaults(func=run_data)


def _add_train(a) -> None:
    t = a.add_parser("train", help="train by hybrid learning; report over seeds")
    t.add_argument("-o", "--out", type=Path, required=True, help="model file to write (.npz)")
    t.add_argument("--set", default="white-noise", choices=("white-noise", "sweep"),
                   help="training data: white-noise (halves: train/check) or sweep (train) [white-noise]")
    g = t.add_mutually_exclusive_group()
    g.add_argument("--mfs", default=None,
                   help="grid partition: MFs per input, one count or one per input [2 -> 32 rules; --loop: 5,4]")
    g.add_argument("--clusters", type=count(1, 4096), default=None, help="scatter partition from k-means with R rules")
    t.add_argument("--epochs", type=count(1, 100000), default=30)
    t.add_argument("--ridge", type=real(0, 1e6), default=1e-4, help="relative ridge strength of the least squares [1e-4]")
    t.add_argument("--step", type=real(0, 10, lo_open=True), default=0.01, help="initial premise step [0.01]")
    t.add_argument("--error-goal", type=real(0, 1e6), default=0.0)
    t.add_argument("--seeds", type=count(1, 100), default=1, help="data seeds to report over; the model of the first is saved")
    t.add_argument("--seed", type=SEED, default=0)
    t.add_argument("--hysteresis-input", action="store_true")
    t.add_argument("--damper", default="table2")
    t.add_argument("--csv", type=Path, default=None,
                   help="train on measured data instead (first half trains, second half checks); "
                        "columns as the Dyke damper file by default")
    t.add_argument("--columns", default="D,V,F,Y", help="CSV columns x,v,f,command [D,V,F,Y]")
    t.add_argument("--scales", default="0.01,0.01,1", help="factors to SI for x,v,f [0.01,0.01,1: cm, cm/s, N]")
    t.add_argument("--stride", type=count(1, 10**6), default=1, help="use every n-th CSV row [1]")
    t.add_argument("--window", type=window, default=None, metavar="T0:T1",
                   help="with --csv: use only the samples from T0 to T1 seconds after the record's start")
    t.add_argument("--fs", type=real(1, 1e7, unit="Hz"), default=None,
                   help="with --csv: the sample rate [Hz] (default: the record's fs column, else its time column)")
    t.add_argument("--t-col", default=None, help="with --csv: the time column, for the rate [none: an fs column]")
    t.add_argument("--strict", action="store_true",
                   help="with --csv: refuse a record with clipped, stuck or jumping samples (default: warn, naming "
                        "them, as mrseat identify does)")
    t.add_argument("--loop", action="store_true",
                   help="train the inverse in the loop: DAgger rounds of the law's closed loop on the study's cases, "
                        "labelled by the exact inverse (mrseat.training.loop)")
    t.add_argument("--config", type=Path, default=None, help="with --loop: the study whose cases are run [floors]")
    t.add_argument("--law", default="lqg", help="with --loop: the law whose chain visits the states [lqg]")
    t.add_argument("--rounds", type=count(1, 20), default=3, help="with --loop: DAgger rounds [3]")
    t.add_argument("--kind", default="envelope", choices=("envelope", "state"),
                   help="with --loop: the inputs, (u, rho) of the envelope or (v, zeta, f_m) [envelope]")
    t.add_argument("--loop-duration", type=real(1, 600, unit="s"), default=20.0, help="with --loop: seconds per case run [20]")
    t.add_argument("--force", action="store_true", help="overwrite an -o file that is not a model")
    t.add_argument("--no-progress", action="store_true")
    t.set_defaults(func=run_train)


def _add_validate(a) -> None:
    v = a.add_parser("validate", help="the paper's Fig. 7 flow, next to the analytic inverse")
    v.add_argument("model", type=Path)
    v.add_argument("--seed", type=SEED, default=0, help="first data seed [0]")
    v.add_argument("--seeds", type=count(1, 100), default=1, help="data seeds to report over, mean and sd [1]")
    v.add_argument("--plots", type=Path, default=None, help="folder for Fig. 8/9-style plots")
    v.add_argument("--damper", default="table2")
    v.set_defaults(func=run_validate)


def _add_compile(a) -> None:
    c = a.add_parser("compile", help="generate the fixed-point C tables")
    c.add_argument("model", type=Path)
    c.add_argument("-o", "--out", type=Path, required=True, help="output folder (firmware/generated/)")
    c.add_argument("--form", default=None, choices=("rules", "lookup"),
                   help="rules: the rule base with table exponentials (the paper's 5-input model); lookup: the loop "
                        "model sampled on a grid, bilinear [the model's: lookup for a loop model]")
    c.add_argument("--grid", default=None, help="lookup grid points along u and rho [49,31]")
    c.add_argument("--check", action="store_true", help="fail if the files there are stale")
    c.add_argument("--damper", default="table2")
    c.set_defaults(func=run_compile)


def _sets(p, seed, hz, kind="white-noise"):
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..training import data

    if kind == "sweep":
        tr = data.sweep_set(p, seed=seed, hysteresis_input=hz)
        ck = data.white_noise_set(p, seed=seed, hysteresis_input=hz).split()[1]
        return tr, ck
    return data.white_noise_set(p, seed=seed, hysteresis_input=hz).split()


def run_data(a) -> int:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..models.bouc_wen import BoucWenParams
    from ..training import data

    p = BoucWenParams.preset(a.damper)
    a.out.mkdir(parents=True, exist_ok=True)
    tr, ck = _sets(p, a.seed, a.hysteresis_input)
    sw = data.sweep_set(p, seed=a.seed, hysteresis_input=a.hysteresis_input)
    for name, d in (("white_noise_train", tr), ("white_noise_check", ck), ("sweep", sw)):
        d.save(a.out / f"{name}.npz")
    print(f"wrote {a.out}/: white_noise_train.npz ({len(tr.y)}), white_noise_check.npz ({len(ck.y)}), "
          f"sweep.npz ({len(sw.y)}); inputs: {', '.join(tr.names)}")
    for k, v in data.outside_training_range(tr, ck).items():
        print(f"  checking set outside the training range, {k}: {v}")
    return 0


def run_train(a) -> int:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    import numpy as np

    from ..anfis.model import ANFIS, is_model_file, save
    from ..models.bouc_wen import BoucWenParams
    from ..training import validate
    from ..training.train import TrainingDataError, check_size, train

    if a.epochs < 1 or a.seeds < 1 or a.ridge < 0 or not (a.step > 0):
        raise TrainingDataError("--epochs and --seeds must be >= 1, --ridge >= 0 and --step > 0")
    if a.out.exists() and not a.force and not is_model_file(a.out):
        raise TrainingDataError(f"{a.out} exists and is not an ANFIS model: refusing to overwrite it (use --force)")
    mfs = _mfs(a.mfs, 3 if a.loop and a.kind == "state" else 2 if a.loop else 5, (5, 4) if a.loop else (2,) * 5)
    n_rules = a.clusters or int(np.prod(mfs))
    if n_rules > 4096:
        raise TrainingDataError(f"{n_rules} rules: at most 4096 (use fewer --mfs or --clusters)")
    p = BoucWenParams.preset(a.damper)
    a.out.parent.mkdir(parents=True, exist_ok=True)
    if a.loop:
        return _train_loop(a, p, mfs)
    if a.csv is not None:
        return _train_csv(a, mfs)
    check_size(10000, n_rules, 5)
    rows = []
    first = None
    for s in range(a.seed, a.seed + a.seeds):
        tr, ck = _sets(p, s, a.hysteresis_input, a.set)
        if a.clusters:
            m = ANFIS.clusters(tr.U, a.clusters, p.current_max, tr.names, seed=s)
        else:
            m = ANFIS.grid(tr.U, list(mfs), p.current_max, tr.names)
        m.meta["data"] = {"set": a.set, "seed": s, "hysteresis_input": a.hysteresis_input}
        r = train(m, tr.U, tr.y, epochs=a.epochs, U_check=ck.U, y_check=ck.y, ridge=a.ridge, step=a.step,
                  error_goal=a.error_goal, progress=not a.no_progress and sys.stderr.isatty())
        ft, fc = validate.anfis_figures(p, m, tr), validate.anfis_figures(p, m, ck)
        rows.append((s, r.seconds, ft["current_rmse"], ft["force_error_pct"], fc["current_rmse"],
                     fc["force_error_pct"], r.best_epoch))
        if first is None:
            first = m
    save(first, a.out)
    _print_seeds(first, rows)
    print(f"wrote {a.out} (the model of seed {a.seed})")
    return 0


def _print_seeds(first, rows) -> None:
    """The training report: the saved model ``first`` and one row per data seed (``rows``: seed, seconds,
    train and check current rmse [A] and force error [%], best epoch), with the mean over seeds."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    import numpy as np

    print(f"{first.n_rules} rules ({first.meta.get('partition')}), inputs: {', '.join(first.input_names)}")
    print(f"{'seed':>4s} {'time [s]':>8s} {'train I rmse':>12s} {'train F err':>11s} {'check I rmse':>12s} "
          f"{'check F err':>11s} {'best epoch':>10s}")
    for s, sec, ti, tf, ci, cf, be in rows:
        print(f"{s:4d} {sec:8.2f} {ti:10.3f} A {tf:9.2f} % {ci:10.3f} A {cf:9.2f} % {be:10d}")
    if len(rows) > 1:
        r = np.array(rows)
        print(f"mean {r[:, 1].mean():8.2f} {r[:, 2].mean():10.3f} A {r[:, 3].mean():9.2f} % "
              f"{r[:, 4].mean():10.3f} A {r[:, 5].mean():9.2f} %   (sd of check F err {r[:, 5].std(ddof=1):.2f} %)")


def _mfs(text, n_inputs: int, default) -> tuple:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..training.train import TrainingDataError

    if text is None:
        return tuple(default) if len(default) == n_inputs else (default[0],) * n_inputs
    try:
        vals = [int(t) for t in str(text).split(",") if t.strip()]
    except ValueError:
        raise TrainingDataError(f"--mfs takes a count or one count per input, got {text!r}") from None
    if len(vals) == 1:
        vals = vals * n_inputs
    if len(vals) != n_inputs or min(vals) < 1 or max(vals) > 64:
        raise TrainingDataError(f"--mfs needs {n_inputs} counts in 1..64 (or one for all), got {text!r}")
    return tuple(vals)


def _train_loop(a, p, mfs) -> int:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..anfis.model import save
    from ..study import build, load
    from ..training.loop import dagger
    from ..training.train import TrainingDataError

    if not 1 <= a.rounds <= 20:
        raise TrainingDataError(f"--rounds must be in [1, 20], got {a.rounds}")
    if not 1.0 <= a.loop_duration <= 600.0:
        raise TrainingDataError(f"--loop-duration must be in [1, 600] s, got {a.loop_duration:g}")
    data = load(a.config or "floors")
    st = build(data, str(a.config or "floors"), overrides={"duration": a.loop_duration}, controllers=[a.law],
               references=False)
    cases = [c.scenario for c in st.cases]
    seeds = cases[0].tuning_seeds(1)
    print(f"mrseat anfis train --loop: {a.law} on {len(cases)} case(s), {a.rounds} round(s), seed {seeds[0]}, "
          f"{a.kind} inputs", flush=True)
    res = dagger(cases, a.law, rounds=a.rounds, n_mfs=mfs, epochs=a.epochs, seeds=seeds, kind=a.kind,
                 clusters=a.clusters, ridge=min(a.ridge, 1e-6) if a.ridge == 1e-4 else a.ridge)
    save(res.model, a.out)
    print(f"{'round':>5s} {'samples':>8s} {'train [s]':>9s} {'check F err':>11s} {'in-loop F err':>13s} "
          f"{'analytic':>9s} {'next: covered':>14s}")
    for r in res.rounds:
        cov = r["coverage_of_next"].get("all inputs", float("nan"))
        print(f"{r['round']:5d} {r['samples']:8d} {r['train_seconds']:9.2f} {r['check_force_error_pct']:10.2f}% "
              f"{r['in_loop_force_error_pct']:12.2f}% {r['analytic_in_loop_force_error_pct']:8.2f}% {100 * cov:13.2f}%")
    print(f"{res.model.n_rules} rules on {', '.join(res.model.input_names)}; {res.seconds:.1f} s in all; wrote {a.out}")
    return 0


def _train_csv(a, mfs=(2,) * 5) -> int:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    import numpy as np

    from ..anfis.model import ANFIS, save
    from ..training import validate
    from ..training.data import active_span, from_csv, take
    from ..training.train import TrainingDataError, train

    cols = a.columns.split(",")
    scales = a.scales.split(",")
    if len(cols) != 4 or len(scales) != 3:
        raise InputError("--columns needs 4 names (x,v,f,command) and --scales 3 factors (x,v,f)")
    try:
        sx, sv, sf = (float(v) for v in scales)
    except ValueError:
        raise InputError(f"--scales must be numbers, got {a.scales!r}") from None
    if a.stride < 1:
        raise InputError("--stride must be at least 1")
    one_line_record_warnings("mrseat anfis train")
    d = from_csv(a.csv, *cols, x_scale=sx, v_scale=sv, f_scale=sf, stride=a.stride, t_col=a.t_col, fs=a.fs,
                 window=a.window, strict=a.strict)
    act = active_span(d)
    tr, ck = take(d, act).split()
    if len(tr.y) < 50 or len(ck.y) < 50:
        raise TrainingDataError(f"{a.csv}: only {act.stop - act.start} active samples; need at least 100")
    y_max = float(tr.y.max())
    m = (ANFIS.clusters(tr.U, a.clusters, y_max, tr.names, seed=a.seed) if a.clusters
         else ANFIS.grid(tr.U, list(mfs), y_max, tr.names))
    m.meta["data"] = {"set": "csv", "file": a.csv.name, "columns": cols,
                      "active_rows": [act.start, act.stop], "rows": len(d.y)}
    r = train(m, tr.U, tr.y, epochs=a.epochs, U_check=ck.U, y_check=ck.y, ridge=a.ridge, step=a.step,
              progress=not a.no_progress and sys.stderr.isatty())
    ref = float(np.std(ck.y))
    rows = {**validate.baselines(tr, ck), f"ANFIS ({m.n_rules} rules)": float(np.sqrt(np.mean((m.predict(ck.U) - ck.y) ** 2)))}
    save(m, a.out)
    fs = d.fs if d.fs > 0 else float("nan")
    print(f"{a.csv.name}: active part rows {act.start}..{act.stop} of {len(d.y)} "
          f"({act.start / fs:.2f}-{act.stop / fs:.2f} s; the quiet ends are left out); "
          f"{len(tr.y)} training, {len(ck.y)} checking samples; {r.seconds:.1f} s training")
    print(f"checking command RMSE on the active part (command sd {ref:.4f}):")
    for name, v in rows.items():
        print(f"  {name:22s} {v:8.4f}  ({100 * v / ref:5.1f} % of the sd)")
    print(f"wrote {a.out}")
    return 0


def run_validate(a) -> int:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    import numpy as np

    from ..anfis.model import load
    from ..models.bouc_wen import BoucWenParams
    from ..training import validate
    from ..training.train import TrainingDataError

    if not 1 <= a.seeds <= 100:
        raise TrainingDataError(f"--seeds must be in [1, 100], got {a.seeds}")
    p = BoucWenParams.preset(a.damper)
    m = load(a.model)
    loop = validate.is_loop_model(m)
    hz = loop or m.input_names[2].startswith("z")
    seeds = range(a.seed, a.seed + a.seeds)
    how = ("its envelope inputs at the true state, the envelope's ends before the network" if loop
           else "the paper's inputs" + (" with the observed hysteresis state" if hz else ""))
    print(f"Fig. 7 flow on the paper's data sets, seed(s) {seeds.start}..{seeds.stop - 1}; {a.model.name}: {how}")
    print(f"{'inverse':10s} {'data':22s} {'current rmse [A]':>17s} {'force err rms [N]':>18s} {'of force rms':>13s}")
    labels = ("white noise, training", "white noise, checking", "sweep")
    per = {(lab, inv): [] for lab in labels for inv in ("ANFIS", "analytic")}
    for s in seeds:
        for lab, d in zip(labels, validate_sets(p, s, hz)):
            per[lab, "ANFIS"].append(validate.model_figures(p, m, d))
            per[lab, "analytic"].append(validate.analytic_figures(p, d))
    for (lab, name), fs in per.items():
        arr = np.array([[f["current_rmse"], f["force_error_rms"], f["force_error_pct"]] for f in fs])
        sd = f" +- {arr[:, 2].std(ddof=1):.2f}" if len(arr) > 1 else ""
        print(f"{name:10s} {lab:22s} {arr[:, 0].mean():17.4f} {arr[:, 1].mean():18.2f} {arr[:, 2].mean():12.2f}%{sd}")
    if loop and m.meta.get("dagger"):
        last = m.meta["dagger"][-1]
        print(f"loop-covering set (training's checking part, round {last['round']}): ANFIS "
              f"{last['check_force_error_pct']:.2f} %, in the loop on measured inputs "
              f"{last['in_loop_force_error_pct']:.2f} % (analytic {last['analytic_in_loop_force_error_pct']:.2f} %)")
    if a.plots:
        tr, ck, _ = validate_sets(p, a.seed, hz)
        a.plots.mkdir(parents=True, exist_ok=True)
        validate.plot(p, m, tr, a.plots / "fig8_training.png", "training data (paper Fig. 8)")
        validate.plot(p, m, ck, a.plots / "fig9_checking.png", "checking data (paper Fig. 9)")
        print(f"wrote {a.plots}/fig8_training.png, fig9_checking.png")
    return 0


def validate_sets(p, seed, hz):
    """The paper's white-noise training and checking halves and its sweep set for one seed."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..training import data

    tr, ck = data.white_noise_set(p, seed=seed, hysteresis_input=hz).split()
    return tr, ck, data.sweep_set(p, seed=seed, hysteresis_input=hz)


def run_compile(a) -> int:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..anfis.inverse import INPUT_KINDS
    from ..anfis.model import load
    from ..gen import anfis as anfis_gen
    from ..gen.contract import sync
    from ..models.bouc_wen import BoucWenParams

    m = load(a.model)
    p = BoucWenParams.preset(a.damper)
    loop_model = tuple(m.input_names) in INPUT_KINDS.values()
    form = a.form or ("lookup" if loop_model else "rules")
    if form == "lookup":
        grid = anfis_gen.LOOKUP_GRID
        if a.grid:
            try:
                grid = tuple(int(t) for t in a.grid.split(","))
            except ValueError:
                raise anfis_gen.CompileError(f"--grid takes two counts, e.g. 49,31, got {a.grid!r}") from None
            if len(grid) != 2:
                raise anfis_gen.CompileError(f"--grid takes two counts, e.g. 49,31, got {a.grid!r}")
        files = anfis_gen.compile_lookup(m, p.current_max, a.model.name, *grid)
    else:
        files = anfis_gen.compile_model(m, p.z_sat, a.model.name)
    stale = sync(files, a.out, check=a.check)
    if a.check:
        if stale:
            print("error: stale ANFIS tables (regenerate with mrseat anfis compile): " + ", ".join(stale),
                  file=sys.stderr)
            return 1
        print(f"{a.out}: up to date")
        return 0
    print(f"wrote {a.out}/{', '.join(files)} ({m.n_rules} rules, {form} form); rebuild the firmware "
          "(pip install -e . rebuilds the extension)")
    return 0
