"""Benchmark: host cost of the C firmware controller, side by side.

    python tools/bench/bench_firmware.py [--samples 200000]

Prints nanoseconds per mrs_controller_step for each law (ADRC tuned, ADRC
Table 3, PID, passive), measured three ways in one run: one C call over a
whole recorded sensor sequence (mrs_controller_run, the C cost itself), one
Python call per sample through cffi (what the closed loop pays), and the
bit-exact Python twin (for scale). Then the closed loop: wall time per
simulated second for fw-adrc against the float adrc-tuned.
The sensor sequence is a passive run of the paper's scenario, quantised to the
firmware formats.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from mrseat.controllers import make
from mrseat.controllers.laws import ADRC_PRESETS
from mrseat.fw import coefficients, binding, twins
from mrseat.models.bouc_wen import BoucWenParams
from mrseat.simulate import Scenario, run_closed_loop


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=200000)
    a = ap.parse_args(argv)
    T = 5e-4
    dur = a.samples * T
    h = run_closed_loop(Scenario(duration=dur).validate(), make("passive"), 0)
    q = lambda x, b: np.clip(np.round(np.asarray(x) * 2.0**b), -(2**31), 2**31 - 1).astype(np.int64)  # noqa: E731
    cols = [q(h["x_rel"], 24), q(h["v_rel"], 20), q(h["a_seat"], 16), q(h["a_floor"], 16), q(h["force"], 16)]
    n = len(cols[0])
    dp = BoucWenParams.preset()
    print(f"host firmware cost, {n} samples of the paper's scenario (2 kHz)")
    print(f"{'law':16s} {'C batch [ns/step]':>18s} {'cffi per step [ns]':>19s} {'Python twin [ns]':>17s}")
    for label, law, preset in (("adrc (tuned)", "adrc", "tuned"), ("adrc (table3)", "adrc", "table3"),
                               ("pid", "pid", None), ("passive", "passive", None)):
        cfg = coefficients.controller_config(law, dp, T, adrc=ADRC_PRESETS[preset] if preset else None)
        c = binding.Controller(cfg)
        ins = binding.ffi.new("mrs_sensors_t[]", n)
        for k in range(n):
            s = ins[k]
            s.x_rel, s.v_rel, s.a_seat, s.a_floor, s.force = (int(col[k]) for col in cols)
            s.enable = True
        outs = binding.ffi.new("mrs_output_t[]", n)
        t0 = time.perf_counter()
        binding.lib.mrs_controller_run(c._c, ins, n, outs)
        t_batch = (time.perf_counter() - t0) / n
        c.reset()
        lists = [col.tolist() for col in cols]
        m = min(n, 50000)
        t0 = time.perf_counter()
        step = c.step
        for k in range(m):
            step(lists[0][k], lists[1][k], lists[2][k], lists[3][k], lists[4][k])
        t_cffi = (time.perf_counter() - t0) / m
        tw = twins.FxController(cfg)
        mt = min(n, 5000)
        t0 = time.perf_counter()
        for k in range(mt):
            tw.step(lists[0][k], lists[1][k], lists[2][k], lists[3][k], lists[4][k])
        t_twin = (time.perf_counter() - t0) / mt
        print(f"{label:16s} {1e9 * t_batch:18.0f} {1e9 * t_cffi:19.0f} {1e9 * t_twin:17.0f}")
    sc = Scenario(duration=20.0).validate()
    print("\nclosed loop, wall time per simulated second (20 s at 2 kHz):")
    for name in ("adrc-tuned", "fw-adrc", "fw-pid"):
        t0 = time.perf_counter()
        run_closed_loop(sc, make(name), 0)
        print(f"  {name:12s} {1e3 * (time.perf_counter() - t0) / sc.duration:7.1f} ms")


if __name__ == "__main__":
    main()
