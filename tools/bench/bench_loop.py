"""Benchmark: the closed loop's paths side by side, the commands users wait for, and Dask's scale-out.

    python tools/bench/bench_loop.py [--repeat 5] [--skip-long] [--doc]

Prints, in one run, on the machine it runs on (its load and hypervisor steal beside the figures):

1. **per step**: the CPU time of one control period (0.5 ms at 2 kHz) of a 60 s run of the realistic default,
   for ``passive``, ``fw-lqg`` (the C firmware), float ``lqg`` and the ``bound``:
   - the Python reference loop (:func:`mrseat.simulate.run_closed_loop` with ``path="reference"``, one run),
   - the compiled loop alone (:func:`mrseat.kernel.loop.run_loop`), and the whole compiled run (sensor noise,
     arrays, controller reset, loop, history; the floor synthesised once beforehand),
   - for passive, the independent C reference (``tools/bench/ref_passive.c``, gcc -O2), the compiled loop's
     ratio to it, and the largest difference of their deflection histories;
   median and range over ``--repeat`` runs;
2. **compile**: the first call in a process that finds no cached machine code (a fresh ``NUMBA_CACHE_DIR``),
   and the next process with that cache;
3. **commands** (wall time, one run each; ``--skip-long`` leaves them out): ``mrseat demo``, ``mrseat simulate
   --config realistic`` (every shipped chain and the references, 3 seeds x 60 s) and ``mrseat design --config
   floors``;
4. **Dask**: the floors study's runs (13 cases x 3 seeds x 4 rows, 60 s each, as the study makes them) here, on 1
   and on 2 local workers, throughput after the workers are up, and the ratio.

``--doc`` writes the tables into docs/benchmarks.md (between its ``bench_loop`` markers). Goals (issue 25):
passive <= 1.0 us, fw-lqg and lqg <= 2.0 us a step, passive within 3x of the C reference, demo <= 60 s, the
floors design <= 3 min, 2 workers >= 1.8x the throughput of 1.
"""
from __future__ import annotations

import argparse
import ctypes
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
DOC = REPO / "docs" / "benchmarks.md"
MARK = ("<!-- bench_loop:begin -->", "<!-- bench_loop:end -->")
ROWS = ("passive", "fw-lqg", "lqg", "clipped-lqr")


def _cpu_times():
    with open("/proc/stat") as fh:
        v = [int(x) for x in fh.readline().split()[1:]]
    return sum(v), (v[7] if len(v) > 7 else 0)


def machine() -> dict:
    """Cores, load average and hypervisor steal over one second."""
    t0, s0 = _cpu_times()
    time.sleep(1.0)
    t1, s1 = _cpu_times()
    return {"cores": os.cpu_count(), "load": os.getloadavg()[0], "steal_pct": 100.0 * (s1 - s0) / max(1, t1 - t0)}


def _stat(xs):
    return statistics.median(xs), min(xs), max(xs)


def build_ref() -> ctypes.CDLL:
    """The C reference, built for this machine."""
    out = Path(tempfile.mkdtemp(prefix="mrs-ref-")) / "libref.so"
    subprocess.run(["gcc", "-O2", "-ffp-contract=off", "-shared", "-fPIC", str(REPO / "tools/bench/ref_passive.c"),
                    "-o", str(out), "-lm"], check=True)
    lib = ctypes.CDLL(str(out))
    lib.ref_passive_run.restype = ctypes.c_longlong
    return lib


def per_step(repeat: int) -> list[dict]:
    """Section 1 (module docstring)."""
    from mrseat.controllers import make
    from mrseat.kernel import loop as kloop
    from mrseat.kernel.laws import compiled_form, fw_step
    from mrseat.kernel.plant import disc_array, plant_arrays, state_array
    from mrseat.kernel.sensors import sensor_arrays
    from mrseat.models.plant import Plant
    from mrseat.scenario import Scenario
    from mrseat.simulate import run_closed_loop

    sc = Scenario.from_preset("tractor", duration=60.0).validate()
    ctx = sc.context()
    exc = sc.excitation(0)
    n = int(round(60.0 * sc.fs))
    run_closed_loop(sc.replace(duration=1.0), make("fw-lqg"), 0)  # load the machine code
    rows = []
    for name in ROWS:
        loops, whole = [], []
        for _ in range(repeat):
            plant = Plant(exc, ctx.seat, ctx.damper)
            form = compiled_form(make(name), ctx)
            prm, elem, masses, zl = plant_arrays(plant)
            d = disc_array(plant, ctx.dt)
            sp, ss, noise = sensor_arrays(sc.sensor_chain(0), n)
            hist = np.empty((len(kloop.HISTORY), n))
            t0 = time.process_time()
            kloop.run_loop(n, ctx.dt, 0, 0.0, state_array(plant), prm, elem, masses, d, d, d, zl, sp, ss, noise,
                           form.cp, form.cs, fw_step(), form.fw_ctrl, hist)
            loops.append((time.process_time() - t0) / n * 1e6)
            t0 = time.process_time()
            run_closed_loop(sc, make(name), 0, plant=Plant(exc, ctx.seat, ctx.damper))
            whole.append((time.process_time() - t0) / n * 1e6)
        ref = None
        if name != "clipped-lqr":
            t0 = time.process_time()
            run_closed_loop(sc, make(name), 0, plant=Plant(exc, ctx.seat, ctx.damper), path="reference")
            ref = (time.process_time() - t0) / n * 1e6
        rows.append({"row": name, "reference": ref, "loop": _stat(loops), "run": _stat(whole)})
    rows[0].update(_c_reference(n, repeat))
    return rows


def _c_reference(n: int, repeat: int) -> dict:
    """The C reference kernel's time a step [us] over ``n`` steps (``repeat`` runs: the same passive physics, no
    sensors, no controller, on the seat it is written for: Table 4's two nodes, linear stops, no friction, cushion
    or person, the paper's damper, n = 1), the compiled passive loop's on that same seat, and the largest
    deflection difference between the two [m]."""
    # the tool's imports: numba and the package only when the benchmark runs
    from mrseat.controllers import make
    from mrseat.kernel import loop as kloop
    from mrseat.kernel.laws import compiled_form, fw_step
    from mrseat.kernel.plant import disc_array, plant_arrays, state_array
    from mrseat.kernel.sensors import sensor_arrays
    from mrseat.models.plant import Plant
    from mrseat.scenario import Scenario
    from mrseat.simulate import run_closed_loop

    sc = Scenario.from_preset("tractor", duration=60.0, seat="table4", damper="table2", person="seat").validate()
    ctx, exc = sc.context(), sc.excitation(0)
    lib = build_ref()
    plant = Plant(exc, ctx.seat, ctx.damper)
    form = compiled_form(make("passive"), ctx)
    prm, elem, masses, zl = plant_arrays(plant)
    d = disc_array(plant, ctx.dt)
    sp, ss, noise = sensor_arrays(sc.sensor_chain(0), n)
    hist = np.empty((len(kloop.HISTORY), n))
    loops = []
    for _ in range(repeat):
        st = state_array(Plant(exc, ctx.seat, ctx.damper))
        t0 = time.process_time()
        kloop.run_loop(n, ctx.dt, 0, 0.0, st, prm, elem, masses, d, d, d, zl, sp, ss, noise, form.cp, form.cs,
                       fw_step(), form.fw_ctrl, hist)
        loops.append((time.process_time() - t0) / n * 1e6)
    out = {"loop_table4": _stat(loops)}
    d = np.ascontiguousarray(disc_array(plant, ctx.dt)[:, :7])  # Phi | G_z0 | G_v0 | G_F
    dp, seat = ctx.damper, ctx.seat
    bw = np.array([*dp.c0_poly, *dp.alpha_poly, dp.k0, dp.x0, dp.beta, dp.gamma, dp.A])
    stops = np.array([1.0 if seat.end_stops else 0.0, seat.travel_limit, seat.stop_stiffness])
    z0, x_ref = np.ascontiguousarray(exc.z0), np.empty(n)
    nsub = max(1, int(np.ceil(ctx.dt / plant.max_substep - 1e-9)))
    c_times = []
    ptr = lambda a: a.ctypes.data_as(ctypes.c_void_p)  # noqa: E731
    for _ in range(repeat):
        ns = lib.ref_passive_run(ctypes.c_int(n), ctypes.c_double(ctx.dt), ctypes.c_int(nsub), ptr(d), ptr(bw),
                                 ctypes.c_double(0.0), ctypes.c_double(dp.tau), ptr(stops), ptr(z0),
                                 ctypes.c_int(len(z0)), ctypes.c_double(exc.fs),
                                 ctypes.c_double(exc.start_velocity()), ptr(x_ref))
        c_times.append(ns / n / 1e3)
    h = run_closed_loop(sc.replace(ideal=("sensors",)), make("passive"), 0, plant=Plant(exc, ctx.seat, ctx.damper))
    out["c"] = _stat(c_times)
    out["c_diff"] = float(np.max(np.abs(h["x_rel"] - x_ref)))
    return out


def compile_times() -> dict:
    """Section 2: the first call with an empty cache, then with the cache it left."""
    cache = tempfile.mkdtemp(prefix="mrs-numba-")
    code = ("import time; t=time.perf_counter(); from mrseat.scenario import Scenario; "
            "from mrseat.simulate import run_closed_loop; from mrseat.controllers import make; "
            "sc=Scenario.from_preset('tractor', duration=1.0).validate(); "
            "[run_closed_loop(sc, make(c), 0) for c in ('passive', 'fw-lqg')]; print(time.perf_counter()-t)")
    env = dict(os.environ, NUMBA_CACHE_DIR=cache)
    out = []
    for _ in range(2):
        r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
        out.append(float(r.stdout.strip().splitlines()[-1]))
    shutil.rmtree(cache, ignore_errors=True)
    return {"first": out[0], "cached": out[1]}


def commands() -> list[tuple[str, float]]:
    """Section 3: the commands a user waits for, wall time."""
    mrseat = str(Path(sys.executable).with_name("mrseat"))
    work = Path(tempfile.mkdtemp(prefix="mrs-bench-"))
    out = []
    for label, argv in (("mrseat demo", [mrseat, "demo", "--out", str(work / "demo")]),
                        ("mrseat simulate --config realistic", [mrseat, "simulate", "--config", "realistic", "--out",
                                                                str(work / "sim"), "--no-progress"]),
                        ("mrseat design --config floors", [mrseat, "design", "--config", "floors", "--out",
                                                           str(work / "design"), "--no-progress"])):
        t0 = time.perf_counter()
        subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, cwd=work)
        out.append((label, time.perf_counter() - t0))
    shutil.rmtree(work, ignore_errors=True)
    return out


def _warm() -> None:
    """On a worker: import mrseat and load the compiled loop (what the first task of a study pays)."""
    from mrseat.controllers import make
    from mrseat.scenario import Scenario
    from mrseat.simulate import run_closed_loop

    run_closed_loop(Scenario.from_preset("tractor", duration=0.2).validate(), make("fw-lqg"), 0)


def dask_scaling() -> dict:
    """Section 4: a batch of comparisons (the floors study's runs as it makes them: its 13 cases, 3 seeds of 60 s,
    the firmware over frames; four rows) in this process and on a Dask LocalCluster of 1 and of 2 workers (each
    worker warmed up first: imports and the compiled loop)."""
    from distributed import Client, LocalCluster
    from mrseat.simulate import CasePlan, run_plans
    from mrseat.study import build, load
    from mrseat.workers import Workers, pin_threads

    pin_threads()
    study = build(load("floors"), "floors", controllers=["passive", "fw-sky-adapt", "lqg", "skyhook"],
                  references=False)
    res = {}
    for label in ("here", 1, 2):
        cluster = None
        if label != "here":
            cluster = LocalCluster(n_workers=label, threads_per_worker=1, processes=True, host="127.0.0.1",
                                   dashboard_address="127.0.0.1:0", silence_logs=50)
            with Client(cluster) as c:
                c.run(_warm)
        try:
            with Workers(1, None if cluster is None else cluster.scheduler_address) as pool:
                plans = [CasePlan(c.scenario, study.controllers, keep_history_seed=-1) for c in study.cases]
                runs = sum(p.total for p in plans)
                t1 = time.perf_counter()
                for _ in run_plans(plans, pool):
                    pass
                t2 = time.perf_counter()
        finally:
            if cluster is not None:
                cluster.close()
        res[label] = {"runs": runs, "batch": t2 - t1, "per_min": 60.0 * runs / (t2 - t1)}
    res["ratio"] = res[2]["per_min"] / res[1]["per_min"]
    return res


def report(m0: dict, steps, comp, cmds, dsk, m1: dict) -> str:
    """The markdown tables."""
    f = lambda s: f"{s[0]:.2f} ({s[1]:.2f}-{s[2]:.2f})"  # noqa: E731
    lines = [f"Machine: {m0['cores']} cores; load average {m0['load']:.2f} at the start and {m1['load']:.2f} at the "
             f"end; hypervisor steal {m0['steal_pct']:.1f} % and {m1['steal_pct']:.1f} % (one-second samples).", "",
             "| per step (0.5 ms), CPU [µs] | Python reference | compiled loop | compiled run | goal |",
             "|---|---:|---:|---:|---|"]
    goal = {"passive": "≤ 1.0", "fw-lqg": "≤ 2.0", "lqg": "≤ 2.0", "clipped-lqr": ""}
    for r in steps:
        ref = f"{r['reference']:.1f}" if r["reference"] else "-"
        lines.append(f"| `{r['row']}` | {ref} | {f(r['loop'])} | {f(r['run'])} | {goal[r['row']]} |")
    p = steps[0]
    lines += ["", f"C reference, passive (`tools/bench/ref_passive.c`, gcc -O2, written for the Table 4 seat and the "
              f"paper's damper: the tractor floor on that seat): {f(p['c'])} µs a step; the compiled passive loop on "
              f"the same seat {f(p['loop_table4'])} µs, {p['loop_table4'][0] / p['c'][0]:.2f}× it (goal ≤ 3×); their "
              f"deflection histories differ by at most {p['c_diff']:.1e} m. (The seat as built above has more "
              "nodes, friction, progressive stops and the person: more work a step than the C reference does.)", "",
              f"Compile: the first process with an empty cache {comp['first']:.1f} s (imports, compiling the loop, "
              f"two 1 s runs), the next {comp['cached']:.1f} s (the cache in `__pycache__`, or numba's user cache).", ""]
    if cmds:
        lines += ["| command | wall time [s] | goal |", "|---|---:|---|"]
        goals = {"mrseat demo": "≤ 60", "mrseat design --config floors": "≤ 180"}
        lines += [f"| `{c}` | {w:.1f} | {goals.get(c, '')} |" for c, w in cmds]
        lines.append("")
    lines += ["| the floors study's runs: 13 cases × 3 seeds × 4 rows, 60 s each | runs | wall [s] | runs a minute |",
              "|---|---:|---:|---:|"]
    for j, label in (("here", "this process (`--jobs 1`)"), (1, "Dask LocalCluster, 1 worker"),
                     (2, "Dask LocalCluster, 2 workers")):
        lines.append(f"| {label} | {dsk[j]['runs']} | {dsk[j]['batch']:.1f} | {dsk[j]['per_min']:.0f} |")
    lines += ["", f"Throughput of 2 Dask workers: {dsk['ratio']:.2f}× that of 1 (goal ≥ 1.8×), the workers warmed up "
              "first (imports and the compiled loop: about 3 s each, which a study pays once per worker)."]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="runs per figure [5]")
    ap.add_argument("--skip-long", action="store_true", help="leave out the commands (demo, simulate, design)")
    ap.add_argument("--doc", action="store_true", help="write the tables into docs/benchmarks.md")
    a = ap.parse_args(argv)
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1):  # one BLAS thread: the figures are the loop's, not BLAS's spinning
        m0 = machine()
        steps = per_step(max(1, a.repeat))
        comp = compile_times()
        cmds = [] if a.skip_long else commands()
        dsk = dask_scaling()
        m1 = machine()
    text = report(m0, steps, comp, cmds, dsk, m1)
    print(text)
    if a.doc:
        doc = DOC.read_text()
        i, j = doc.find(MARK[0]), doc.find(MARK[1])
        if i < 0 or j < 0:
            sys.exit(f"{DOC} has no {MARK[0]} ... {MARK[1]} block")
        DOC.write_text(doc[:i + len(MARK[0])] + "\n" + text + "\n" + doc[j:])
        print(f"wrote {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
