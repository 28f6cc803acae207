"""``mrseat hil``: the CAN hardware-in-the-loop.

    mrseat hil run   [scenario options] [--controller fw-lqg] [-i auto|virtual|socketcan|NAME] [-c CH]
                     [-b 1000000] [--bus-kwargs KEY=VALUE ...] [--log FILE.blf ...] [--out DIR]
    mrseat hil plant [scenario options] -i socketcan -c vcan0 [--log FILE ...] [--out DIR]
    mrseat hil ecu   [scenario options] -i socketcan -c vcan0 [--controller fw-lqg]

``run``: plant and ECU nodes over one bus, lock-step in simulated time (mrseat.hil.runner), or
``--realtime`` in wall-clock periods (latency, missed deadlines, jitter). ``plant`` and ``ecu``: the
nodes as separate processes on a bus that crosses processes (SocketCAN, python-can-remote on
127.0.0.1, a real adapter). The bus options are python-can's (``-i/-c/-b``, ``--bus-kwargs``); a frame
log's format is its extension (.blf, .asc, .log, .csv, .trc, ...: can.Logger), its time stamps the
run's wall-clock time.

A run leaves what ``mrseat simulate`` leaves (results.json, summary.csv, table.txt, timeseries.csv,
transmissibility.csv, plots/) plus hil.json (bus, frame counts, E2E outcomes, bus load, timing) and
the frame logs; every option is checked before anything is opened, the files are staged and moved
into place at the end (mrseat.outputs), so a failed run leaves the previous results whole. Ctrl-C
keeps the periods run so far, marked partial, and exits 130.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

from ..errors import InputError, Interrupted
from .options import SEED, count, real


def add_parser(sub) -> None:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from .simulate import add_scenario_options

    p = sub.add_parser("hil", help="CAN hardware-in-the-loop", description=__doc__.splitlines()[0])
    h = p.add_subparsers(dest="hil_command", metavar="ACTION", parser_class=type(p))
    h.required = True
    _add_run(h, add_scenario_options)
    _add_nodes(h, add_scenario_options)
    md = h.add_parser("mdf", help="a frame log's decoded signals as an ASAM MDF 4 file (CANape, CANoe, asammdf)")
    md.add_argument("log", type=Path, help="the frame log (.blf .asc .log .trc .csv .mf4, as python-can reads it)")
    md.add_argument("-o", "--out", type=Path, default=None, help="the MDF 4 file [the log's name with .signals.mf4]")
    md.set_defaults(func=run_mdf)


def _add_run(h, add_scenario_options) -> None:
    """``hil run`` on the subparsers ``h``; ``add_scenario_options``: the scenario's options (cli.simulate's)."""
    r = h.add_parser("run", help="plant and ECU nodes over one bus (lock-step, or --realtime)")
    add_scenario_options(r)
    r.add_argument("--controller", default="fw-sky-adapt", help="the ECU's firmware controller [fw-sky-adapt, the shipped chain]")
    r.add_argument("--ecu", default="host", choices=("host", "stm32g4-emu"),
                   help="the ECU node: host (the C ECU of the host build) or stm32g4-emu (the STM32G474 image on an "
                        "emulated part, processor in the loop; lock-step only) [host]")
    r.add_argument("--image", default=None, metavar="ELF",
                   help="with --ecu stm32g4-emu: the image [build-stm32g474/firmware/mrseat_stm32g474.elf, "
                        "cmake --preset stm32g474's]")
    _bus_options(r, "auto (vcan0 if it is up, else the in-process virtual bus)")
    r.add_argument("--status-rate", type=real(0.1, 1000, unit="Hz"), default=10.0, help="STATUS frame rate [Hz] [10]")
    r.add_argument("--fault", action="append", default=[], metavar="KIND:FRAME[+FRAME]:T_FROM[:T_TO[:P]]",
                   help="inject a fault (repeatable): drop, delay, duplicate, corrupt, stuck, wrong_id, silence, "
                        "replay, short, remote, extended; e.g. silence:SENSOR:5 or drop:CURRENT:2:4:0.1")
    r.add_argument("--fault-seed", type=SEED, default=0, help="seed of the fault probabilities [0]")
    r.add_argument("--realtime", action="store_true",
                   help="wall-clock periods: latency, missed deadlines, jitter, stage timing")
    r.add_argument("--priority", action="store_true",
                   help="with --realtime: ask the OS for SCHED_FIFO for the loop's threads (root or CAP_SYS_NICE; "
                        "two cores or more)")
    r.add_argument("--loop", default="one-thread", metavar="LOOP",
                   help="with --realtime: one-thread (both nodes in one thread) or two-threads (the ECU in a thread "
                        "of its own) [one-thread]")
    r.add_argument("--cpu", type=count(0, 4095), default=None, metavar="N",
                   help="with --realtime: run the loop on CPU N, the live view on the others (Linux)")
    _view_options(r)
    _output_options(r, "hil-results")
    r.set_defaults(func=run)


def _add_nodes(h, add_scenario_options) -> None:
    """``hil plant`` and ``hil ecu`` (the nodes alone) on the subparsers ``h``; ``add_scenario_options``: the
    scenario's options."""
    pl = h.add_parser("plant", help="the plant node alone (lock-step with an ECU on the same bus)")
    add_scenario_options(pl)
    _bus_options(pl, "auto (vcan0 if it is up)")
    pl.add_argument("--reply-timeout", type=real(0.001, 60, unit="s"), default=2.0,
                    help="wait this long for the ECU's first reply; later silences end the run sooner [s] [2]")
    _view_options(pl)
    _output_options(pl, "hil-plant")
    pl.set_defaults(func=run_plant_cmd)
    ec = h.add_parser("ecu", help="the ECU node alone (answers until the bus is silent)")
    add_scenario_options(ec)
    _bus_options(ec, "auto (vcan0 if it is up)", logs=False)
    ec.add_argument("--controller", default="fw-sky-adapt", help="the firmware controller [fw-sky-adapt, the shipped chain]")
    ec.add_argument("--status-rate", type=real(0.1, 1000, unit="Hz"), default=10.0, help="STATUS frame rate [Hz] [10]")
    _view_options(ec)
    ec.add_argument("--idle-timeout", type=real(0.01, 3600, unit="s"), default=3.0,
                    help="stop after this long without frames [s] [3]")
    ec.add_argument("--first-timeout", type=real(0.01, 86400, unit="s"), default=600.0,
                    help="wait this long for the plant's first frame [s] [600]")
    ec.set_defaults(func=run_ecu_cmd)


def _bus_options(p, auto: str, logs: bool = True):
    g = p.add_argument_group("bus (python-can's conventions)")
    g.add_argument("-i", "--interface", "--bus", dest="interface", default="auto",
                   help=f"python-can interface: {auto}, virtual, socketcan, remote, pcan, kvaser, ... [auto]")
    g.add_argument("-c", "--channel", default=None, help="its channel (vcan0, PCAN_USBBUS1, ws://127.0.0.1:PORT/, ...)")
    g.add_argument("-b", "--bitrate", type=real(10e3, 8e6, unit="bit/s"), default=1e6, help="bit rate [bit/s] [1000000]")
    g.add_argument("--bus-kwargs", nargs="+", action="extend", default=[], metavar="KEY=VALUE",
                   help="more arguments for can.Bus, e.g. --bus-kwargs fd=True data_bitrate=2000000")
    g.add_argument("--allow-lan", action="store_true",
                   help="allow -i udp_multicast, which binds every interface and sends each frame to the local network "
                        "(refused without it)")
    if logs:
        g.add_argument("--log", action="append", default=None, type=Path, metavar="FILE",
                       help="frame log (repeatable); the format from the extension: .blf .asc .log (candump) .csv "
                            ".trc .txt .db .mf4 [OUT/frames.blf]")
        g.add_argument("--no-log", action="store_true", help="write no frame log")


def _view_options(p):
    v = p.add_argument_group("live view (a local web page while the run goes: docs/hil.md)")
    v.add_argument("--view", action="store_true", help="serve the run's live view on 127.0.0.1 (Bokeh)")
    v.add_argument("--view-port", type=count(1024, 65535), default=5006, help="its port on 127.0.0.1 [5006]")
    v.add_argument("--view-hold", type=real(0, 86400, unit="s"), default=0.0,
                   help="keep serving it this long after the run [s] [0]")


def _node_view(a, fs: float):
    """The live view of a node on its own (a context yielding its feed), or one that yields None."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from contextlib import nullcontext

    from mrseat.hil.feed import live_view

    if not a.view and a.view_hold:
        raise InputError("--view-hold keeps the live view up: give --view too")
    return live_view(fs, a.view_port, None, a.view_hold) if a.view else nullcontext()


def _output_options(p, default: str):
    p.add_argument("--out", type=Path, default=Path(default), help=f"output folder [{default}]")
    p.add_argument("--csv-rate", type=real(1, 1e6, unit="Hz"), default=500.0,
                   help="sample rate of timeseries.csv [Hz], anti-aliased [500]")
    p.add_argument("--mat", action="store_true", help="also write timeseries.mat (MATLAB, scipy.io)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def _bus(a, alone: bool):
    """(interface, channel, bus kwargs), checked; a node on its own needs a bus that crosses processes."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from mrseat.hil.bus import parse_bus_kwargs, resolve_bus, vcan0_up

    kwargs = parse_bus_kwargs(a.bus_kwargs)
    if alone and a.interface == "auto" and not vcan0_up():
        raise InputError("no vcan0 here: name the bus that crosses processes with -i socketcan -c CHANNEL, "
                         "-i remote -c ws://127.0.0.1:PORT/ (python-can-remote), or a real adapter")
    iface, chan = resolve_bus(a.interface, None, a.channel, allow_lan=a.allow_lan)
    if alone and iface == "virtual":
        raise InputError("a node on its own needs a bus that crosses processes: -i socketcan -c vcan0, or -i remote "
                         "-c ws://127.0.0.1:PORT/ with a python-can-remote server (python -m can_remote -i virtual "
                         "-H 127.0.0.1 -p PORT); the in-process virtual bus only works for 'mrseat hil run'")
    return iface, chan, kwargs


def _logs(a, stage) -> tuple[list[Path], list[Path]]:
    """(the logs asked for, where the run writes them: staged, moved into place at the end)."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from mrseat.hil.bus import check_log_paths

    if a.no_log:
        if a.log:
            raise InputError("--log and --no-log together")
        return [], []
    asked = check_log_paths(a.log or [a.out / "frames.blf"])
    if len({p.resolve() for p in asked}) != len(asked):
        raise InputError("the same --log file named twice")
    return asked, [stage.file(p) for p in asked]


def _shows_progress(a) -> bool:
    """A progress bar (and the status line) only on a terminal, unless --no-progress."""
    return not a.no_progress and sys.stderr.isatty()


def _bar(a, total: int, desc: str):
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="period", unit_scale=True, leave=False,
                disable=not _shows_progress(a))


def _write(a, stage, sc, name: str, res, header: str, info: dict) -> list[str]:
    """The run's report into the stage: what simulate writes (when the run is long enough to be measured)
    and hil.json; returns the names written."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from .. import report
    from ..simulate import evaluate_run
    from .simulate import write_outputs
    from mrseat.hil.plots import write_hil_plots

    (stage.root / "hil.json").write_text(json.dumps(res.stats, indent=2) + "\n")
    written = ["hil.json"]
    n = len(res.history["t"])
    if n == 0 or (res.interrupted and n / sc.fs < sc.settle_time + 0.5):
        text = header + f"too short to measure comfort: {n / sc.fs:.2f} s run, {sc.settle_time:g} s settling\n"
    else:
        m = evaluate_run(sc, res.history)
        results = {name: {k: {"mean": v, "sd": 0.0, "values": [v]} for k, v in m.items()}}
        case = {"name": "hil", "scenario": sc, "results": results, "info": {name: info},
                "histories": {name: res.history}}
        source = {"hil": vars(a).get("hil_command"), "command_line": sys.argv[1:], "partial": res.interrupted}
        written += write_outputs(stage.root, [case], source, sys.argv, a.csv_rate, not a.no_plots, a.mat)
        if not a.no_plots:  # the bus's own figure beside the comfort plots
            written += [p.relative_to(stage.root).as_posix() for p in
                        write_hil_plots(stage.root / "plots", res.history, res.stats, sc.fs, title=name)]
        text = header + "\n" + report.format_table(results) + "\n"
    print(text)
    (stage.root / "table.txt").write_text(text)
    return written + ["table.txt"]


def _finish(a, stage, res, written, logs):
    stage.commit()
    names = written + [str(p) for p in logs]
    print(f"wrote {a.out}/: " + ", ".join(names))
    sys.stdout.flush()
    if res.interrupted:
        raise Interrupted(f"interrupted after {res.stats['periods']} periods: the partial run is in {a.out}/")
    return 0


def run_mdf(a) -> int:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from mrseat.hil.mdf import convert

    out = a.out or a.log.with_name(a.log.stem + ".signals.mf4")
    counts = convert(a.log, out)
    per = ", ".join(f"{k} {counts[k]}" for k in ("SENSOR", "FORCE", "CURRENT", "STATUS"))
    print(f"wrote {out}: {per} frames decoded; {counts['other']} other, {counts['refused']} too short for their message")
    return 0


def _run_options(a):
    """``hil run``'s options checked together, before anything is opened or written: the scenario, the faults
    and the CPUs the live view may use (:func:`mrseat.hil.realtime.check_cpu`)."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from mrseat.hil.faults import Fault
    from mrseat.hil.realtime import LOOPS, check_cpu

    from .simulate import scenario_from_args

    sc = scenario_from_args(a)
    if sc.seeds != 1:
        raise InputError("the HIL runs one seed at a time (--seeds 1); use --seed to choose it")
    faults = [Fault.parse(f) for f in a.fault]
    if a.realtime and faults:
        raise InputError("--fault works in lock-step only (drop --realtime)")
    if not a.realtime and (a.priority or a.loop != "one-thread" or a.cpu is not None):
        raise InputError("--priority, --loop and --cpu set up the real-time loop: give --realtime too")
    others = check_cpu(a.cpu)
    if a.cpu is not None and a.view and not others:
        raise InputError(f"--cpu {a.cpu} leaves no CPU for the live view: this process may use only that one")
    if a.loop not in LOOPS:
        raise InputError(f"--loop is one of {', '.join(LOOPS)}, got {a.loop!r}")
    if not a.view and a.view_hold:
        raise InputError("--view-hold keeps the live view up: give --view too")
    if a.ecu != "host" and a.realtime:
        raise InputError("--ecu stm32g4-emu runs in lock-step (the emulator keeps emulated time): drop --realtime")
    if a.image is not None and a.ecu == "host":
        raise InputError("--image is the emulated ECU's: give --ecu stm32g4-emu too")
    return sc, faults, others


def _run_header(a, sc, iface: str, chan: str, res) -> str:
    """The first lines of ``hil run``'s table: what ran over which bus (``iface``, ``chan``), its timing (real
    time) or its frames and faults (lock-step), from the result ``res``."""
    st = res.stats
    partial = " (PARTIAL: interrupted)" if res.interrupted else ""
    if a.realtime:
        header = (f"mrseat hil run --realtime: {a.controller} over {iface} {chan}, {st['periods'] / sc.fs:g} s "
                  f"at {sc.fs:g} Hz (period {st['period_us']:.0f} us){partial}\n"
                  f"command latency p50 {st['latency_us']['p50']:.0f} us, p99 {st['latency_us']['p99']:.0f} us, "
                  f"max {st['latency_us']['max']:.0f} us; missed deadlines {st['missed_deadlines']} "
                  f"({100 * st['missed_share']:.3f} %); send jitter rms {st['jitter_us']['rms']:.0f} us, "
                  f"max {st['jitter_us']['max']:.0f} us; frames {st['frames_total']}; "
                  f"priority {st['process']['priority']}\n"
                  f"{a.loop}: " + ", ".join(f"{k} {v['p50']:.0f}/{v['p99']:.0f}" for k, v in st['stages_us'].items())
                  + f" us (p50/p99); late periods {st['late']['periods']} ({st['late']['off_cpu']} off the CPU), "
                  f"by stage {st['late']['by_stage']}\n")
    else:
        header = (f"mrseat hil run: {a.controller} over {iface} {chan} at {a.bitrate / 1e3:g} kbit/s, lock-step, "
                  f"{st['periods'] / sc.fs:g} s at {sc.fs:g} Hz, seed {sc.seed}{partial}\n"
                  f"frames: {st['frames_total']} ({', '.join(f'{k} {v}' for k, v in st['frames_sent'].items())}); "
                  f"bus load {100 * st['bus_load_scheduled']:.1f} % scheduled, "
                  f"{100 * st['bus_load_measured']:.1f} % measured; command delay {1e6 * st['tx_delay_s']:.0f} us; "
                  f"wall {st['wall_s']:.2f} s\n"
                  f"E2E at the ECU: {st['e2e_ecu']}; at the plant: {st['e2e_plant']}\n"
                  + "".join(f"fault {f['kind']} on {'+'.join(f['frames'])} from {f['t_from']:g} s: "
                            f"{f['injected']} frames\n" for f in st["faults"])
                  + f"ECU periods in fail-safe: {int((res.history['ecu_state'] == 2).sum())}; plant periods on "
                  f"its safe current: {int(res.history['plant_safe'].sum())}\n")
    return header


def run(a) -> int:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from contextlib import nullcontext

    from ..outputs import Staged
    from mrseat.hil.bus import tx_delay
    from mrseat.hil.feed import TerminalStatus, live_view, run_feed
    from mrseat.hil.realtime import realtime_goal, run_realtime
    from mrseat.hil.runner import run_lockstep

    sc, faults, others = _run_options(a)  # every option checked before anything is opened or written
    iface, chan, kwargs = _bus(a, alone=False)
    n = int(round(sc.run_duration * sc.fs))
    # the view outside the stage: what the run writes is in place before the view's --view-hold
    goal = realtime_goal(sc.fs) if a.realtime else None
    if a.view:
        view = live_view(sc.fs, a.view_port, goal, a.view_hold, cpus=others if a.cpu is not None else None)
    else:  # the terminal's status line reads a feed too (when there is a terminal to show it on)
        view = run_feed(sc.fs, goal) if _shows_progress(a) else nullcontext()
    with view as feed, Staged(a.out) as stage:
        asked, logs = _logs(a, stage)
        with _bar(a, n, "hil") as bar:
            status = TerminalStatus(bar, feed if _shows_progress(a) else None)
            if a.realtime:
                res = run_realtime(sc, a.controller, iface, None, chan, a.bitrate, a.status_rate, logs,
                                   bus_kwargs=kwargs, progress=status, priority=a.priority, loop=a.loop,
                                   feed=feed, cpu=a.cpu)
            else:
                res = run_lockstep(sc, a.controller, iface, None, chan, a.bitrate, a.status_rate, logs,
                                   faults=faults, fault_seed=a.fault_seed, bus_kwargs=kwargs, progress=status,
                                   feed=feed, ecu=a.ecu, image=a.image)
        st = res.stats
        sc.frames, sc.delay = True, tx_delay(a.bitrate)
        header = _run_header(a, sc, iface, chan, res)
        header = saturation_warning(st, res.stats["periods"]) + header
        info = {"hil": True, "realtime": bool(a.realtime)}
        if a.realtime and not st["verdict"]["met"]:
            header = (f"WARNING: this real-time run {st['verdict']['why']}, with {100 * st['steal_share']:.1f} % of "
                      f"the CPU taken by the hypervisor and a load average of {st['load_average'][0]:.2f}: not valid "
                      "for comfort figures (hil.json verdict)\n") + header
            info["valid_for_comfort"] = False
        written = _write(a, stage, sc, a.controller, res, header, info)
        return _finish(a, stage, res, written, asked)


def saturation_warning(stats: dict, periods: int) -> str:
    """The first-screen WARNING lines of a HIL run whose inputs reached their end of scale (empty if none)."""
    c = stats.get("clipped", {})
    lines = []
    what = [f"{k} {v} ({100 * v / max(periods, 1):.3g} %)" for k, v in {**c.get("frames", {}),
                                                                       **c.get("sensors", {})}.items()]
    if what:
        lines.append(f"WARNING: inputs at their end of scale: {', '.join(what)} of {periods} periods; the comfort "
                     "figures below are not those of a seat whose sensors fit the ride")
    rf = stats.get("range_fault_periods", 0)
    if rf:
        lines.append(f"WARNING: the ECU found an input out of range in {rf} periods ({100 * rf / max(periods, 1):.3g} "
                     "%) and held its fail-safe current there")
    return "".join(line + "\n" for line in lines)


def run_plant_cmd(a) -> int:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    import numpy as np

    from ..outputs import Staged
    from .simulate import scenario_from_args
    from mrseat.hil.bus import tx_delay
    from mrseat.hil.runner import run_plant

    sc = scenario_from_args(a)
    if sc.seeds != 1:
        raise InputError("the HIL runs one seed at a time (--seeds 1); use --seed to choose it")
    iface, chan, kwargs = _bus(a, alone=True)
    with _node_view(a, sc.fs) as feed, Staged(a.out) as stage:
        asked, logs = _logs(a, stage)
        with _bar(a, int(round(sc.run_duration * sc.fs)), "hil plant") as bar:
            res = run_plant(sc, iface, chan, a.bitrate, logs, a.reply_timeout, bus_kwargs=kwargs,
                            progress=bar.update, feed=feed)
        np.savez(stage.root / "history.npz", **res.history)
        sc.frames, sc.delay = True, tx_delay(a.bitrate)
        partial = " (PARTIAL: interrupted)" if res.interrupted else ""
        header = saturation_warning(res.stats, res.stats["periods"]) + (
            f"mrseat hil plant: {res.stats['periods']} periods over {iface} {chan}{partial}; E2E at the plant: "
            f"{res.stats['e2e_plant']}; wall {res.stats['wall_s']:.2f} s\n")
        written = ["history.npz"] + _write(a, stage, sc, "hil-plant", res, header, {"hil": True})
        return _finish(a, stage, res, written, asked)


def run_ecu_cmd(a) -> int:
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from .simulate import scenario_from_args
    from mrseat.hil.runner import run_ecu

    sc = scenario_from_args(a)
    iface, chan, kwargs = _bus(a, alone=True)
    with _node_view(a, sc.fs) as feed:
        st = run_ecu(sc, a.controller, iface, chan, a.bitrate, a.status_rate, a.idle_timeout, a.first_timeout,
                     bus_kwargs=kwargs, feed=feed)
    print(f"mrseat hil ecu: {a.controller}, {st['periods']} periods answered, {st['frames_sent']} frames sent; "
          f"E2E: {st['e2e_ecu']}; wall {st['wall_s']:.2f} s")
    if st["interrupted"]:
        raise Interrupted(f"interrupted after {st['periods']} periods")
    return 0
