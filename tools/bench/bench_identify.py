"""Benchmark: fit time of the identification on the real Dyke record (goal: under 30 s here).

    python tools/bench/bench_identify.py [PATH/TO/ranran_50.csv]

One run, one process, side by side:

- the cost of one model evaluation over the record (best of several): the plant's pure-Python Bouc-Wen recursion
  (``mrseat.models.bouc_wen.simulate_force``) against the compiled one (``mrseat.models.damper_recursions``), and the
  Spencer model's compiled RK4 recursion;
- the wall time of each fit as ``mrseat identify --mode driven`` runs it (the numba compilation is
  timed apart; it is cached in ``__pycache__`` after the first run). Spencer's Jacobian columns run on
  one thread per core (2 here);
- the fit quality on the held-out 30 %.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

from mrseat import identify as idf
from mrseat.models import spencer
from mrseat.models.bouc_wen import BoucWenParams, simulate_force

DEFAULT = Path(__file__).resolve().parents[3] / "shared" / "data" / "dyke-mr-damper" / "ranran_50.csv"
GOAL_S = 30.0


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    path = Path(argv[0]) if argv else DEFAULT
    if not path.is_file():
        print(f"error: {path} not found (give the Dyke record's path)", file=sys.stderr)
        return 2
    rec = idf.read_record(path, "D", "V", "Y", "F", x_scale=10.0, v_scale=10.0)
    print(f"{path.name}: {len(rec.x)} samples at {rec.fs:g} Hz")
    t0 = time.perf_counter()
    p = BoucWenParams.preset("table2").with_(tau=0.005)
    idf.simulate_driven(p, rec)
    spencer.simulate(spencer.SPENCER_1997, rec.x[:100], rec.v[:100], rec.cmd[:100], rec.fs)
    print(f"numba compile / cache load: {time.perf_counter() - t0:.2f} s")

    print("\none evaluation of a model over the whole record:")
    t_py = float("inf")
    for _ in range(3):  # best of three
        t0 = time.perf_counter()
        simulate_force(p, rec.x, rec.v, 1.0)
        t_py = min(t_py, time.perf_counter() - t0)
    t_nb = t_sp = float("inf")
    for _ in range(10):
        t0 = time.perf_counter()
        idf.simulate_driven(p, rec)
        t_nb = min(t_nb, time.perf_counter() - t0)
    for _ in range(3):
        t0 = time.perf_counter()
        spencer.simulate(spencer.SPENCER_1997, rec.x, rec.v, rec.cmd, rec.fs)
        t_sp = min(t_sp, time.perf_counter() - t0)
    print(f"  Bouc-Wen, pure Python (plant)   {1e3 * t_py:8.1f} ms")
    print(f"  Bouc-Wen, compiled              {1e3 * t_nb:8.1f} ms   ({t_py / t_nb:.0f}x)")
    print(f"  Spencer, compiled (RK4)         {1e3 * t_sp:8.1f} ms")

    print("\nfits (driven mode, 70 % fitted, 30 % held out):")
    print(f"  {'model':10s} {'time [s]':>9s} {'evals':>6s} {'check NRMSE':>12s} {'check R2':>9s} {'NRMSE/range':>12s}")
    total = 0.0
    for fn in (idf.fit_bouc_wen_driven, idf.fit_spencer):
        r = fn(rec)
        total += r.seconds
        print(f"  {r.model:10s} {r.seconds:9.1f} {r.nfev:6d} {r.check['nrmse']:12.4f} {r.check['r2']:9.4f} "
              f"{r.check['nrmse_range']:12.4f}")
    print(f"  {'both':10s} {total:9.1f}   goal < {GOAL_S:g} s: {'met' if total < GOAL_S else 'NOT met'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
