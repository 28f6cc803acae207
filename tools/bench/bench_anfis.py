"""Benchmark: this ANFIS trainer against ANFIS packages from PyPI, same data, same rule count, one run.

    pip install -e '.[bench-anfis]'      # anfis-toolbox, xanfis (xanfis pulls in torch: several GB)
    python tools/bench/bench_anfis.py [--epochs 30] [--seed 0]

Data: the paper's white-noise set (10 000 training, 10 000 checking points,
seed ``--seed``), inputs x, v, v(k-1), f, f(k-1) standardised with the training
statistics for every package; 32 rules (2 Gaussian MFs per input on a grid, or
32 rules for packages that take a rule count). Prints for each: train time on
one core, checking current RMSE, and the checking force error of the Fig. 7
flow (% of force rms). A package that is not installed is listed as such.
"""
from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core, as the goal says

import numpy as np  # noqa: E402

from mrseat.anfis.model import ANFIS  # noqa: E402
from mrseat.models.bouc_wen import BoucWenParams  # noqa: E402
from mrseat.training import validate  # noqa: E402
from mrseat.training.data import white_noise_set  # noqa: E402
from mrseat.training.train import train  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--epochs", type=int, default=30)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    p = BoucWenParams.preset()
    tr, ck = white_noise_set(p, seed=a.seed).split()
    mu, sd = tr.U.mean(0), tr.U.std(0)
    Xtr, Xck = (tr.U - mu) / sd, (ck.U - mu) / sd
    rows = []

    def report(name, seconds, i_pred, note=""):
        i_pred = np.clip(np.asarray(i_pred, float).ravel(), 0, p.current_max)
        f = validate.figures(p, ck, i_pred)
        rows.append((name, seconds, f["current_rmse"], f["force_error_pct"], note))

    t0 = time.perf_counter()
    m = ANFIS.grid(tr.U, 2, p.current_max, tr.names)
    r = train(m, tr.U, tr.y, epochs=a.epochs, U_check=ck.U, y_check=ck.y)
    best_t = r.seconds * (r.best_epoch + 1) / len(r.train_rmse)
    report("mrseat (hybrid, ridge)", time.perf_counter() - t0, m.predict(ck.U),
           f"{len(r.train_rmse)} epochs; best checking error at epoch {r.best_epoch} ({best_t:.1f} s)")
    try:
        from anfis_toolbox import ANFISRegressor

        t0 = time.perf_counter()
        est = ANFISRegressor(n_mfs=2, mf_type="gaussian", init="grid", optimizer="hybrid", epochs=a.epochs,
                             random_state=a.seed)
        est.fit(Xtr, tr.y)
        report("anfis-toolbox (hybrid)", time.perf_counter() - t0, est.predict(Xck), f"{a.epochs} epochs")
    except ImportError:
        rows.append(("anfis-toolbox", float("nan"), float("nan"), float("nan"), "not installed"))
    try:
        import xanfis

        t0 = time.perf_counter()
        est = xanfis.AnfisRegressor(num_rules=32, mf_class="Gaussian", epochs=a.epochs, batch_size=256,
                                    optim="Adam", early_stopping=False, seed=a.seed, verbose=False)
        est.fit(Xtr, tr.y)
        report("xanfis (Adam, 32 rules)", time.perf_counter() - t0, est.predict(Xck), f"{a.epochs} epochs")
    except ImportError:
        rows.append(("xanfis", float("nan"), float("nan"), float("nan"), "not installed"))
    print(f"white-noise set seed {a.seed}: {len(tr.y)} training / {len(ck.y)} checking points, 32 rules, one core")
    print(f"{'trainer':26s} {'time [s]':>9s} {'check I rmse [A]':>17s} {'check F err [%]':>16s}  note")
    for name, sec, irmse, ferr, note in rows:
        print(f"{name:26s} {sec:9.2f} {irmse:17.4f} {ferr:16.2f}  {note}")


if __name__ == "__main__":
    main()
