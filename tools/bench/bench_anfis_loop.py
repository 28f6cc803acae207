"""Benchmark: ANFIS inverse structures compared by closed-loop a_w, with the training time to the best
checking error on one core (issue 17).

    python tools/bench/bench_anfis_loop.py [--rounds 2] [--duration 10] [--seeds 3] [--law lqg]

Each structure is trained as the shipped one is (:func:`mrseat.training.loop.dagger`: ``--rounds`` DAgger
rounds of ``--law``'s chain on every case of the ``anfis`` study, tuning seeds, ``--duration`` s each),
then run in that chain on the same cases with evaluation seeds 0.. ``--seeds``-1 (never a training
seed). Printed per structure: rules, training time of the last round on one thread and its epoch of the
best checking error, the checking force error on the loop set, and the operator a_w per case as mean over
seeds in % against the same chain with the analytic inverse (the issue's goal: within 3 %). Rows for
reference: the analytic inverse itself (a_w in m/s^2), the paper's network (``anfis_paper.npz``, the
paper's inputs) and the shipped loop network, float and lookup-compiled in the firmware chain
(``fw-lqg-anfis`` against ``fw-lqg``).
"""
from __future__ import annotations

import argparse
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core, as the goal says
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

STRUCTURES = [  # name, kind, n_mfs, clusters
    ("envelope grid 3x3", "envelope", (3, 3), None),
    ("envelope grid 5x4 (shipped)", "envelope", (5, 4), None),
    ("envelope grid 7x5", "envelope", (7, 5), None),
    ("envelope clusters 12", "envelope", None, 12),
    ("state grid 3x3x3", "state", (3, 3, 3), None),
    ("state clusters 20", "state", None, 20),
]


def _aw(cases, make_ctrl, seeds):
    from mrseat.simulate import evaluate_run, run_closed_loop

    return np.array([[evaluate_run(sc, run_closed_loop(sc, make_ctrl(), s))["aw_operator"] for s in seeds]
                     for sc in cases])


def _options(argv):
    """The command line ``argv``, parsed."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--duration", type=float, default=10.0, help="seconds per run [10]")
    ap.add_argument("--seeds", type=int, default=3, help="evaluation seeds [3]")
    ap.add_argument("--law", default="lqg")
    ap.add_argument("--only", default=None, help="comma-separated structure numbers (1-based) to run")
    return ap.parse_args(argv)


def main(argv=None) -> int:
    from mrseat.anfis.inverse import LoopInverse
    from mrseat.controllers import make
    from mrseat.study import build, load
    from mrseat.training.loop import dagger

    a = _options(argv)
    st = build(load("anfis"), "anfis", overrides={"duration": a.duration}, controllers=[a.law], references=False)
    cases = [c.scenario for c in st.cases]
    names = [c.name for c in st.cases]
    seeds = list(range(a.seeds))
    train_seeds = cases[0].tuning_seeds(1)
    print(f"{a.law} on {len(cases)} cases ({', '.join(names)}), {a.duration:g} s, evaluation seeds {seeds}, "
          f"training seed {train_seeds}")
    base = _aw(cases, lambda: make(a.law), seeds)
    print(f"{'analytic inverse: a_w [m/s^2]':44s}" + " ".join(f"{v:13.3f}" for v in base.mean(1)))

    def rel(aw):
        return 100.0 * (aw.mean(1) / base.mean(1) - 1.0)

    def row(label, r, extra=""):
        print(f"{label:44s}" + " ".join(f"{v:+12.1f}%" for v in r) + f"   worst {np.max(np.abs(r)):.1f} %{extra}")

    print(f"{'structure':44s}" + " ".join(f"{n[:13]:>13s}" for n in names))
    row("paper network (paper inputs, 32 rules)", rel(_aw(cases, lambda: make(f"{a.law}-anfis"), seeds)))
    only = {int(t) for t in a.only.split(",")} if a.only else None
    for k, (label, kind, mfs, clusters) in enumerate(STRUCTURES, 1):
        if only and k not in only:
            continue
        res = dagger(cases, a.law, rounds=a.rounds, n_mfs=mfs or (2, 2), seeds=train_seeds, kind=kind,
                     clusters=clusters)
        m = res.model
        last = res.rounds[-1]

        def ctrl(_m=m):
            c = make(a.law)
            c.inverse_factory = lambda d: LoopInverse(d, _m)
            return c

        best_t = m.meta["train_seconds"] * (m.meta["best_epoch"] + 1) / m.meta["epochs_run"]
        row(f"{label} ({m.n_rules} rules)", rel(_aw(cases, ctrl, seeds)),
            f"; check F err {last['check_force_error_pct']:.2f} %, best at {best_t:.2f} s of "
            f"{m.meta['train_seconds']:.2f} s")
    row("shipped loop network, float", rel(_aw(cases, lambda: make(f"{a.law}-anfis-loop"), seeds)))
    if a.law == "lqg":
        fw = _aw(cases, lambda: make("fw-lqg"), seeds)
        an = _aw(cases, lambda: make("fw-lqg-anfis"), seeds)
        row("fw-lqg-anfis (lookup) against fw-lqg", 100.0 * (an.mean(1) / fw.mean(1) - 1.0))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
