"""Grid search behind the ``adrc-tuned`` preset.

    python -m tools.tune_adrc [--inverse analytic] [--seed 1] [--duration 10]

Runs the ADRC chain over a grid of b0 x w0 x wc on one seed of the paper's
scenario and prints, best first, the operator's unweighted rms acceleration,
a_w and the travel rms, next to the passive damper and the Table 3 PID on the
same seed. The preset in ``mrseat.controllers.laws.ADRC_PRESETS`` is the row
with the lowest acceleration among those that beat the PID in both operator
acceleration and travel (marked ``*``).
"""
from __future__ import annotations

import argparse
import itertools

from mrseat.controllers import make
from mrseat.controllers.chain import SemiActiveChain
from mrseat.controllers.laws import ADRCLaw
from mrseat.scenario import Scenario
from mrseat.simulate import evaluate_run, run_closed_loop


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--inverse", default="analytic", choices=("analytic", "exact"))
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--b0", default="40,60,100")
    ap.add_argument("--w0", default="150,250,400")
    ap.add_argument("--wc", default="30,45,60")
    a = ap.parse_args(argv)
    sc = Scenario.paper(duration=a.duration, seed=a.seed).validate()
    ref = evaluate_run(sc, run_closed_loop(sc, make("passive"), a.seed))
    pid_name = "pid" if a.inverse == "analytic" else "pid-exact"
    pid = evaluate_run(sc, run_closed_loop(sc, make(pid_name), a.seed))
    rows = []
    grid = itertools.product(*(map(float, s.split(",")) for s in (a.b0, a.w0, a.wc)))
    for b0, w0, wc in grid:
        ctrl = SemiActiveChain("adrc", ADRCLaw(b0=b0, w0=w0, wc=wc), inverse=a.inverse)
        m = evaluate_run(sc, run_closed_loop(sc, ctrl, a.seed))
        rows.append((m["a_rms_operator"], m["aw_operator"], m["travel_rms"], b0, w0, wc))
    for label, m in (("passive", ref), (pid_name, pid)):
        print(f"{label}: a_op rms {m['a_rms_operator']:.3f} m/s^2, travel rms {1e3 * m['travel_rms']:.2f} mm")
    print(f"{'b0':>6s} {'w0':>6s} {'wc':>6s} {'a_op rms':>9s} {'aw_op':>7s} {'travel mm':>10s}")
    for a_rms, aw, tr, b0, w0, wc in sorted(rows):
        flag = " *" if a_rms < pid["a_rms_operator"] and tr < pid["travel_rms"] else ""
        print(f"{b0:6g} {w0:6g} {wc:6g} {a_rms:9.3f} {aw:7.3f} {1e3 * tr:10.2f}{flag}")


if __name__ == "__main__":
    main()
