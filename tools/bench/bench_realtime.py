"""Benchmark: the HIL in real time (wall-clock periods) over python-can's in-process bus, repeated.

    python tools/bench/bench_realtime.py [--duration 60] [--runs 5] [--rates 1000,2000]
                                         [--loops one-thread,two-threads] [--bus virtual] [--machine 10]

Goal (issues 18 and 31): over 60 s, at most 0.1 % missed deadlines at 1 kHz and 0.5 % at 2 kHz, p99 command
latency at most 500 us, in 5 of 5 runs. Prints, in one invocation, for each rate and each loop one row per
run, then the median and the worst over the runs and how many met the goal, then the stage timing of the
median run (mrseat.hil.realtime: where a period's time goes, and what the late periods had in common).

Loops: ``one-thread`` (the default loop: both nodes in one thread), ``two-threads`` (the ECU in a thread of its
own), ``defaults`` (two threads as CPython runs them: GC on, 5 ms GIL switch interval, logs written in the loop,
a sleep to 0.3 ms before each period, then a spin), ``one-thread-fifo`` (the default loop under SCHED_FIFO,
where the OS allows: it sleeps to 50 us before each period, since the kernel throttles a FIFO thread that never
sleeps).

A timing is a distribution, not one run: the figures depend on the machine and on what else runs on it, so
each row gives the load average at its start and the share of CPU time the hypervisor took from this virtual
machine during it (steal, /proc/stat), and before each rate the machine is measured without the loop: how
long a busy-looping thread is kept off its CPU (rt-tests' ``oslat``, max and the count of gaps >= 100 us) and
how late a thread sleeping to an absolute deadline at the rate wakes up (rt-tests' ``cyclictest``, normal
policy, as the loop runs). rt-tests is installed by tools/setup-system.sh; without it those lines say so.
The goal and the verdict are the ones every ``mrseat hil run --realtime`` writes into hil.json
(mrseat.hil.realtime.realtime_verdict).
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from mrseat.hil.realtime import run_realtime
from mrseat.simulate import Scenario

#: the loops the bench runs: name -> run_realtime's (loop, tuned, priority)
VARIANTS = {"one-thread": ("one-thread", True, False), "two-threads": ("two-threads", True, False),
            "defaults": ("two-threads", False, False), "one-thread-fifo": ("one-thread", True, True)}

HEAD = (f"{'rate':>6s}  {'loop':16s} {'run':>6s} {'load':>5s} {'missed':>7s} {'missed %':>9s} {'goal %':>7s} "
        f"{'p50 us':>7s} {'p99 us':>7s} {'max us':>8s} {'jit p99':>8s} {'work p99':>9s} {'off-cpu':>8s} "
        f"{'steal %':>8s} {'verdict':>8s}")


def _row(fs, label, run, load, st) -> str:
    goal = st["verdict"]["goal"]
    return (f"{fs:6.0f}  {label:16s} {run:>6s} {load:5.2f} {st['missed_deadlines']:7d} {100 * st['missed_share']:9.3f} "
            f"{100 * goal['missed_share']:7.1f} {st['latency_us']['p50']:7.0f} {st['latency_us']['p99']:7.0f} "
            f"{st['latency_us']['max']:8.0f} {st['jitter_us']['p99']:8.0f} {st['stages_us']['work']['p99']:9.0f} "
            f"{st['late']['off_cpu']:8d} {100 * st['steal_share']:8.1f} {'met' if st['verdict']['met'] else 'missed':>8s}")


def machine(fs: float, seconds: float) -> str:
    """The machine without the loop (the module docstring), one line."""
    if seconds <= 0:
        return "machine: not measured (--machine 0)"
    if not (shutil.which("oslat") and shutil.which("cyclictest")):
        return "machine: rt-tests (oslat, cyclictest) not installed: bash tools/setup-system.sh"
    with tempfile.TemporaryDirectory() as td:
        cpu = str((os.cpu_count() or 1) - 1)
        o, c = Path(td) / "oslat.json", Path(td) / "cyclictest.json"
        # 1024 buckets of 1 us: the last holds every gap of 1 ms and more (the default 32 would hide the long ones)
        r1 = subprocess.run(["oslat", "-q", "-b", "1024", "-D", f"{seconds:g}", "-c", cpu, f"--json={o}"],
                            capture_output=True, text=True)
        r2 = subprocess.run(["cyclictest", "-q", "-t1", "--policy=other", "-i", str(int(round(1e6 / fs))), "-D",
                             f"{seconds:g}", f"--json={c}"], capture_output=True, text=True)
        if r1.returncode or r2.returncode or not (o.exists() and c.exists()):
            return f"machine: rt-tests failed: {(r1.stderr or r2.stderr).strip().splitlines()[-1:]}"
        ot = json.loads(o.read_text())["thread"]["0"]
        ct = json.loads(c.read_text())["thread"]["0"]
    gaps = sum(v for k, v in ot.get("histogram", {}).items() if int(k) >= 100)
    return (f"machine, {seconds:g} s without the loop: a busy thread kept off CPU {cpu} up to {ot['max']} us "
            f"({gaps} gaps >= 100 us; oslat); a sleep to an absolute deadline every {1e6 / fs:.0f} us woke "
            f"{ct['avg']:.0f} us late on average, {ct['max']} us at most (cyclictest, normal policy)")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=60.0, help="seconds per run [60]")
    ap.add_argument("--runs", type=int, default=5, help="runs per rate and loop [5]")
    ap.add_argument("--rates", default="1000,2000", help="control rates [Hz] [1000,2000]")
    ap.add_argument("--loops", default="one-thread,two-threads",
                    help=f"loops to run, of {', '.join(VARIANTS)} [one-thread,two-threads]")
    ap.add_argument("--bus", default="virtual", help="virtual, or socketcan (vcan0, in the guest) [virtual]")
    ap.add_argument("--controller", default="fw-sky-adapt")
    ap.add_argument("--machine", type=float, default=10.0, help="seconds of oslat and of cyclictest per rate [10]")
    a = ap.parse_args(argv)
    loops = a.loops.split(",")
    bad = [x for x in loops if x not in VARIANTS]
    if bad:
        sys.exit(f"bench_realtime: unknown loop {bad[0]!r}; use {', '.join(VARIANTS)}")
    if "one-thread-fifo" in loops and (os.cpu_count() or 1) < 2:
        sys.exit("bench_realtime: one-thread-fifo needs two cores")
    print(f"real-time HIL, {a.controller} over {a.bus}, {a.runs} x {a.duration:g} s per rate and loop; "
          f"{os.cpu_count()} cores; load average {os.getloadavg()[0]:.2f} at the start")
    with tempfile.TemporaryDirectory() as td:
        for fs in (float(r) for r in a.rates.split(",")):
            print(machine(fs, a.machine), flush=True)
            print(HEAD)
            for label in loops:
                loop, tuned, prio = VARIANTS[label]
                runs = []
                for k in range(a.runs):
                    load = os.getloadavg()[0]
                    sc = Scenario(duration=a.duration, fs=fs, seed=1).validate()
                    res = run_realtime(sc, a.controller, bus=a.bus, logs=[Path(td) / "frames.blf"], tuned=tuned,
                                       priority=prio, loop=loop)
                    runs.append(res.stats)
                    print(_row(fs, label, str(k + 1), load, res.stats), flush=True)
                met = sum(s["verdict"]["met"] for s in runs)
                for what, pick in (("median", statistics.median), ("worst", max)):
                    m = {"missed_deadlines": int(pick(s["missed_deadlines"] for s in runs)),
                         "missed_share": pick(s["missed_share"] for s in runs),
                         "latency_us": {q: pick(s["latency_us"][q] for s in runs) for q in ("p50", "p99", "max")},
                         "jitter_us": {"p99": pick(s["jitter_us"]["p99"] for s in runs)},
                         "stages_us": {"work": {"p99": pick(s["stages_us"]["work"]["p99"] for s in runs)}},
                         "late": {"off_cpu": int(pick(s["late"]["off_cpu"] for s in runs))},
                         "steal_share": pick(s["steal_share"] for s in runs), "verdict": dict(runs[0]["verdict"])}
                    m["verdict"]["met"] = met == len(runs)
                    print(_row(fs, label, what, float("nan"), m) + f"  ({met} of {len(runs)} met)", flush=True)
                mid = sorted(runs, key=lambda s: s["missed_share"])[len(runs) // 2]
                print(f"{'':8s}stages of the median run, p50/p99/max us: "
                      + ", ".join(f"{n} {v['p50']:.0f}/{v['p99']:.0f}/{v['max']:.0f}" for n, v in mid["stages_us"].items())
                      + f"; late {mid['late']['periods']} (missed {mid['late']['missed']}, off the CPU "
                      f"{mid['late']['off_cpu']}), by stage {mid['late']['by_stage']}", flush=True)


if __name__ == "__main__":
    main()
