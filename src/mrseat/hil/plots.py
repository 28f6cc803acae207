"""The HIL's own figures, beside the comfort plots a run shares with ``simulate`` (mrseat.report).

``plots/hil_bus.png``, from the run's history and hil.json's statistics:

- the current the ECU commanded (the CURRENT frame's value) and the coil current the driver reached [A];
- the ECU's state (0 init, 1 run, 2 fail-safe) and whether any fault flag was set, and the periods the damper
  driver applied its own safe current (no usable CURRENT);
- the damper driver's E2E outcome of each period's CURRENT (mrseat.can.e2e.E2EStatus);
- in real time the command latency's histogram against the goal's p99, with the missed deadlines; in lock-step
  the frames each node sent and the bus load, scheduled and measured.

A panel whose data a run does not have says so.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from mrseat.can.e2e import E2EStatus
from mrseat.outputs import save_figure


def _current_panel(ax, t, hist: dict, sub: str) -> None:
    """The commanded and the applied current [A] over time ``t`` [s]."""
    if "ecu_current" in hist:
        ax.step(t, hist["ecu_current"], where="post", lw=0.8, color="#1f77b4", label="commanded by the ECU")
    ax.plot(t, hist["current"], lw=0.8, color="#d62728", label="coil current (the driver)")
    ax.set_ylabel("current [A]")
    ax.set_title("Current, commanded and applied" + sub)
    ax.legend(fontsize=8, loc="upper right")


def _state_panel(ax, t, hist: dict) -> None:
    """The ECU's state and fault flag and the driver's safe current, per period."""
    if "ecu_state" in hist:
        ax.step(t, hist["ecu_state"], where="post", lw=1.0, color="#9467bd", label="ECU state (0 init, 1 run, "
                                                                                        "2 fail-safe)")
        ax.step(t, (np.asarray(hist["ecu_faults"]) != 0).astype(float), where="post", lw=1.0, color="#e377c2",
                   label="ECU fault flag set")
        ax.step(t, hist["plant_safe"], where="post", lw=1.0, color="#8c564b", ls="--",
                   label="driver on its safe current")
        ax.set_ylim(-0.2, 2.3)
        ax.legend(fontsize=8, loc="upper right")
    else:
        ax.text(0.5, 0.5, "no ECU state recorded a period",
                   ha="center", va="center", transform=ax.transAxes)
    ax.set_ylabel("state / flag")
    ax.set_title("ECU and damper driver")


def _e2e_panel(ax, t, hist: dict) -> None:
    """The damper driver's E2E outcome of each period's CURRENT."""
    if "driver_e2e" in hist:
        codes = np.asarray(hist["driver_e2e"])
        seen = sorted(set(codes.tolist()))
        level = {c: j for j, c in enumerate(seen)}
        ax.step(t, [level[c] for c in codes], where="post", lw=1.0, color="#17becf")
        ax.set_yticks(range(len(seen)), [E2EStatus.name_of(c) for c in seen], fontsize=8)
        ax.set_ylim(-0.5, len(seen) - 0.5)
    else:
        ax.text(0.5, 0.5, "no E2E outcome recorded a period", ha="center", va="center", transform=ax.transAxes)
    ax.set_title("E2E outcome of each CURRENT at the damper driver")


def _bus_panel(ax, hist: dict, stats: dict) -> None:
    """Real time: the command latencies [us] against the goal; lock-step: the frames sent and the bus load."""
    lat = np.asarray(hist.get("latency_us", []), float)
    if lat.size:
        ok = lat[np.isfinite(lat)]
        if ok.size:
            ax.hist(ok, bins=np.geomspace(max(ok.min(), 1.0), max(ok.max(), 2.0), 60), color="#bcbd22")
            ax.set_xscale("log")
        goal = stats.get("verdict", {}).get("goal", {}).get("latency_p99_us")
        if goal:
            ax.axvline(goal, color="#d62728", ls="--", lw=1.0, label=f"goal p99 ≤ {goal:g} µs")
        ax.set_yscale("log")
        ax.set_xlabel("command latency [µs] (SENSOR sent to CURRENT received)")
        ax.set_ylabel("periods")
        ax.set_title(f"Command latency: {stats.get('missed_deadlines', 0)} of {lat.size} deadlines missed "
                        f"({100 * stats.get('missed_share', 0.0):.3f} %)")
        if goal:
            ax.legend(fontsize=8)
    else:
        sent = stats.get("frames_sent", {})
        names = list(sent)
        ax.barh(names, [sent[k] for k in names], color="#7f7f7f")
        ax.set_xlabel("frames sent")
        load = stats.get("bus_load_scheduled", {})
        sched = load.get("load") if isinstance(load, dict) else load
        meas = stats.get("bus_load_measured")
        parts = [f"scheduled {100 * sched:.1f} %" if isinstance(sched, (int, float)) else "",
                 f"measured {100 * meas:.1f} %" if isinstance(meas, (int, float)) else ""]
        ax.set_title("Frames on the bus; bus load " + ", ".join(p for p in parts if p))
        ax.grid(True, alpha=0.3, axis="x")


def write_hil_plots(folder: Path, hist: dict, stats: dict, fs: float, title: str = "") -> list[Path]:
    """Draw ``plots/hil_bus.png`` (module docstring) into ``folder``; returns the paths written. ``hist``: the
    run's history (time [s], currents [A], per-period state arrays), ``stats``: hil.json, ``fs`` [Hz]."""
    # matplotlib only when a figure is drawn (about 0.5 s to import)
    import matplotlib

    matplotlib.use("Agg")
    # pyplot after the backend is chosen (matplotlib's rule)
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    t = np.asarray(hist["t"])
    fig, ax = plt.subplots(4, 1, figsize=(11, 11))
    sub = f" — {title}" if title else ""
    _current_panel(ax[0], t, hist, sub)
    _state_panel(ax[1], t, hist)
    _e2e_panel(ax[2], t, hist)
    for a_ in ax[:3]:
        a_.grid(True, alpha=0.3)
        a_.set_xlabel("time [s]")
    _bus_panel(ax[3], hist, stats)
    path = folder / "hil_bus.png"
    save_figure(fig, path)
    return [path]

