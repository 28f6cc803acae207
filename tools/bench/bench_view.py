"""Benchmark: what the HIL's live view (``mrseat hil run --view``) costs a real-time run, and how often it updates.

    python tools/bench/bench_view.py [--runs 3] [--duration 20] [--fs 1000] [--controller fw-sky-adapt]

Goal (issue 29): the page updates at >= 10 Hz and the view adds at most 0.05 points to the real-time miss rate.
Prints, in one invocation, for each way of running one row per run, then the median and the worst:

- ``no view``: ``mrseat hil run --realtime`` alone;
- ``view, no page``: with ``--view`` (the Bokeh server runs, nobody looks);
- ``view + Chromium here``: with a headless Chromium (Debian's, driven by Selenium) showing the page on the same
  machine; the page's update rate is the number of changes of its status line per second, counted in the page
  (a 10 ms check of the Bokeh document's status model) from the first change to the last;
- ``view + Chromium, nice 19``: the same browser started under ``nice -n 19`` (docs/hil.md recommends it when
  the page must be watched on the machine that runs the loop);
- ``view + Chromium, CPU split``: the run's loop on CPU 0 (``--cpu 0``: the view server then runs on the other
  CPUs) and the browser started under ``taskset -c 1-`` (the way a bench PC keeps a core for its loop);
- ``no view, CPU hog split``: the control for the row above: no view, the loop on CPU 0, and a busy loop (one
  process spinning) on the other CPUs; what it costs is the machine's (virtual CPUs that are not independent),
  not the view's.

Each row gives the load average at its start, the run's missed share, p99 command latency and the hypervisor's
steal (hil.json). A browser on the machine that runs the loop competes for its CPUs: on a 2-core VM that is the
case the figure is about, not the bench's fault. Needs the ``[view]`` extra, selenium, chromium and chromedriver
(tools/setup-system.sh); without them the browser rows say so and the others run.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: the modes by their --modes key
MODES = {"none": "no view", "served": "view, no page", "browser": "view + Chromium here",
         "browser-nice": "view + Chromium, nice 19", "browser-split": "view + Chromium, CPU split",
         "hog-split": "no view, CPU hog split"}
COUNT_JS = ("const d = window.Bokeh && Bokeh.documents[0]; const m = d && d.get_model_by_name('status');"
            "if (!m) return false; if (window.__n === undefined) { window.__n = 0; let last = m.text;"
            "setInterval(() => { if (m.text !== last) { last = m.text; const now = performance.now();"
            "if (window.__n === 0) window.__t0 = now; window.__t1 = now; window.__n++; } }, 10); } return true;")


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _browser(nice: int = 0, tmp: Path | None = None, cpus: str = ""):
    """A headless Chromium through Selenium (under ``nice -n NICE`` when given), or the reason there is none."""
    chromium, driver = shutil.which("chromium"), shutil.which("chromedriver")
    if not (chromium and driver):
        return None, "no chromium/chromedriver (tools/setup-system.sh installs them)"
    try:
        from selenium import webdriver  # selenium: only for the browser rows (an optional test dependency)
    except ImportError:
        return None, "no selenium (pip install -e '.[test]')"
    opts = webdriver.ChromeOptions()
    opts.binary_location = chromium
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1400,1600",
                "--disable-dev-shm-usage"):
        opts.add_argument(arg)
    if nice or cpus:  # chromedriver started through nice/taskset: the browser it starts inherits them
        wrap = tmp / "chromedriver-wrapped"
        pre = (f"nice -n {nice} " if nice else "") + (f"taskset -c {cpus} " if cpus else "")
        wrap.write_text(f'#!/bin/sh\nexec {pre}{driver} "$@"\n')
        wrap.chmod(0o755)
        driver = str(wrap)
    return webdriver.Chrome(service=webdriver.ChromeService(executable_path=driver), options=opts), ""


def _page_rate(drv, run, port: int) -> float | None:
    """The live page's update rate [Hz] in the browser ``drv`` while the ``run`` (its process) lasts, the view on
    ``port``; None when it updated once or never."""
    run.stdout.readline()  # "live view: URL" once the server listens
    drv.get(f"http://127.0.0.1:{port}/")
    # the page counts its own updates (a 10 ms check of the status line in the page, so a busy
    # browser's slow answers to Selenium do not hide updates); read once the run has ended
    while run.poll() is None and not drv.execute_script(COUNT_JS):
        time.sleep(0.05)
    n = t = 0
    while run.poll() is None:
        n, t = drv.execute_script("return [window.__n, window.__t1 - window.__t0];")
        time.sleep(0.2)
    return (n - 1) / (t * 1e-3) if n and n > 1 and t > 0 else None


def one_run(mode: str, args, out: Path) -> dict:
    """One real-time run in ``mode``; returns hil.json's figures, the load at the start and, with a page, its
    update rate [Hz]."""
    cmd = [sys.executable, "-m", "mrseat", "hil", "run", "--bus", "virtual", "--realtime", "--fs", str(args.fs),
           "--duration", str(args.duration), "--controller", args.controller, "--no-progress", "--no-plots",
           "--out", str(out)]
    port = _port()
    if mode != "no view":
        cmd += ["--view", "--view-port", str(port)]
    split = "split" in mode
    if split:
        cmd += ["--cpu", "0"]
    hog = None
    if "hog" in mode:  # a process that spins on the other CPUs for the run's length
        hog = subprocess.Popen([sys.executable, "-c", "while True: pass"])
        os.sched_setaffinity(hog.pid, os.sched_getaffinity(0) - {0})
    row = {"load": os.getloadavg()[0], "rate_hz": None}
    drv = None
    if mode.startswith("view + Chromium"):
        drv, why = _browser(19 if "nice" in mode else 0, out.parent, f"1-{os.cpu_count() - 1}" if split else "")
        if drv is None:
            return {**row, "skipped": why}
    run = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    mine = os.sched_getaffinity(0) if split else None
    if split:  # this process (Selenium's client) off the loop's CPU too, as a browser on another machine would be
        os.sched_setaffinity(0, mine - {0})
    try:
        if drv is not None:
            row["rate_hz"] = _page_rate(drv, run, port)
        _, err = run.communicate(timeout=args.duration + 120)
    finally:
        if hog is not None:
            hog.kill()
            hog.wait()
        if mine is not None:
            os.sched_setaffinity(0, mine)
        if drv is not None:
            drv.quit()
        if run.poll() is None:
            run.kill()
    if run.returncode != 0:
        return {**row, "skipped": f"run failed: {err.strip().splitlines()[-1] if err.strip() else run.returncode}"}
    st = json.loads((out / "hil.json").read_text())
    return {**row, "missed": st["missed_share"], "p99": st["latency_us"]["p99"], "steal": st.get("steal_share"),
            "per_second": st["late"].get("per_second", [])}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--duration", type=float, default=20.0, help="[s] per run")
    ap.add_argument("--fs", type=float, default=1000.0, help="[Hz] the control rate")
    ap.add_argument("--controller", default="fw-sky-adapt")
    ap.add_argument("--modes", default=",".join(MODES), help=f"which modes, comma-separated: {', '.join(MODES)} [all]")
    args = ap.parse_args(argv)
    if args.runs < 1 or not args.duration > 0:
        ap.error("--runs >= 1 and --duration > 0")
    keys = [m.strip() for m in args.modes.split(",")]
    if any(m not in MODES for m in keys):
        ap.error(f"--modes: each one of {', '.join(MODES)}")
    modes = [MODES[m] for m in keys]
    print(f"live view cost: {args.runs} runs x {args.duration:g} s at {args.fs:g} Hz, {args.controller}, "
          f"{os.cpu_count()} CPUs")
    print(f"{'mode':<24} {'run':>3} {'load':>5} {'missed':>8} {'p99 [us]':>9} {'steal':>6} {'page [Hz]':>9}  "
          f"late periods in each second")
    summary = {}
    with tempfile.TemporaryDirectory() as tmp:
        for mode in modes:  # interleaved would mix the modes' warm-up; a mode's runs back to back
            rows = []
            for k in range(args.runs):
                r = one_run(mode, args, Path(tmp) / f"{modes.index(mode)}-{k}")
                if "skipped" in r:
                    print(f"{mode:<24} {k:>3}  skipped: {r['skipped']}")
                    break
                rows.append(r)
                rate = f"{r['rate_hz']:.1f}" if r["rate_hz"] else "-"
                steal = f"{100 * r['steal']:.1f}%" if r["steal"] is not None else "-"
                print(f"{mode:<24} {k:>3} {r['load']:5.2f} {100 * r['missed']:7.3f}% {r['p99']:9.0f} {steal:>6} "
                      f"{rate:>9}  {' '.join(map(str, r['per_second']))}", flush=True)
            summary[mode] = rows
    print(f"\n{'mode':<24} missed: median (worst), added   page updates: median (slowest)")
    base = statistics.median(r["missed"] for r in summary["no view"]) if summary.get("no view") else None
    for mode, rows in summary.items():
        if not rows:
            continue
        missed = [r["missed"] for r in rows]
        rates = [r["rate_hz"] for r in rows if r["rate_hz"]]
        added = f", {100 * (statistics.median(missed) - base):+.3f} points" if base is not None and \
            mode != "no view" else ""
        page = f"{statistics.median(rates):.1f} Hz ({min(rates):.1f} Hz)" if rates else "-"
        print(f"{mode:<24} {100 * statistics.median(missed):.3f} % ({100 * max(missed):.3f} %){added:<18} {page}")
    print("goal: page >= 10 Hz, at most +0.05 points of missed deadlines")
    return 0


if __name__ == "__main__":
    sys.exit(main())
