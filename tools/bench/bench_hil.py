"""Benchmark: lock-step HIL speed over python-can's in-process bus, next to the offline loop.

    python tools/bench/bench_hil.py

Goal (issue 4): 10 s of a 1 kHz loop in under 2 s. Prints the wall time of the
lock-step HIL (plant node + ECU node + frames + E2E + the C controller) and of
the offline loop with the same controller, for 1 kHz and 2 kHz.
"""
from __future__ import annotations

import time

from mrseat.controllers import make
from mrseat.hil.bus import tx_delay
from mrseat.hil.runner import run_lockstep
from mrseat.simulate import Scenario, run_closed_loop


def main():
    print(f"{'loop':28s} {'wall [s]':>9s} {'goal':>8s}")
    for fs in (1000.0, 2000.0):
        sc = Scenario(duration=10.0, fs=fs).validate()
        t0 = time.perf_counter()
        run_lockstep(sc, "fw-adrc", bus="virtual")
        w = time.perf_counter() - t0
        goal = ("met" if w < 2.0 else "missed") if fs == 1000.0 else ""
        print(f"{'HIL lock-step, %g Hz, 10 s' % fs:28s} {w:9.2f} {goal:>8s}")
        t0 = time.perf_counter()
        run_closed_loop(Scenario(duration=10.0, fs=fs, frames=True, delay=tx_delay(1e6)).validate(), make("fw-adrc"), 0)
        print(f"{'offline, same, %g Hz' % fs:28s} {time.perf_counter() - t0:9.2f}")


if __name__ == "__main__":
    main()
