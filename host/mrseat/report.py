"""Writing a comparison: the Table-5-style text table, results.json, CSV and plots.

``results.json`` schema (tests and users rely on it)::

    {"schema": "mrseat-results/1",
     "scenario": {...Scenario fields...},
     "results": {CONTROLLER: {METRIC: {"mean": x, "sd": y, "values": [...]}}},
     "units": {METRIC: unit},
     "controllers": {CONTROLLER: {...parameters...}}}

SI units: m/s^2, m/s^1.75, m, N, A, W.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from . import metrics

TABLE_METRICS = ("a_rms_operator", "aw_operator", "vdv_operator", "a_rms_seat", "seat_factor",
                 "travel_rms", "travel_peak", "force_rms", "current_mean")
_SHORT = {"a_rms_operator": "a_op rms", "aw_operator": "aw_op", "vdv_operator": "VDV_op",
          "a_rms_seat": "a_seat rms", "seat_factor": "SEAT", "travel_rms": "travel rms",
          "travel_peak": "travel pk", "force_rms": "F rms", "current_mean": "I mean"}
_SCALE = {"travel_rms": (1e3, "mm"), "travel_peak": (1e3, "mm")}


def _fmt(mean: float, sd: float, key: str) -> str:
    k, _ = _SCALE.get(key, (1.0, ""))
    m, s = mean * k, sd * k
    if key == "force_rms":
        return f"{m:.0f}±{s:.0f}"
    return f"{m:.3f}±{s:.3f}"


def _pct(x: float, ref: float) -> str:
    if not ref or not math.isfinite(ref):
        return "-"
    return f"{100.0 * (x - ref) / ref:+.1f}%"


def format_table(results: dict, reference_names=("passive", "pid")) -> str:
    """Controllers as rows, mean ± sd over seeds, and changes against the references."""
    names = list(results)
    head = ["controller"] + [_SHORT[m] + (f" [{_SCALE[m][1]}]" if m in _SCALE else "") for m in TABLE_METRICS]
    refs = [r for r in reference_names if r in results]
    for r in refs:
        head += [f"a_op vs {r}", f"travel vs {r}"]
    rows = [head]
    for n in names:
        r = results[n]
        row = [n] + [_fmt(r[m]["mean"], r[m]["sd"], m) for m in TABLE_METRICS]
        for ref in refs:
            row += [_pct(r["a_rms_operator"]["mean"], results[ref]["a_rms_operator"]["mean"]),
                    _pct(r["travel_rms"]["mean"], results[ref]["travel_rms"]["mean"])]
        rows.append(row)
    widths = [max(len(row[i]) for row in rows) for i in range(len(head))]
    lines = ["  ".join(c.rjust(w) if i else c.ljust(w) for i, (c, w) in enumerate(zip(row, widths)))
             for row in rows]
    lines.insert(1, "-" * len(lines[0]))
    units = ("units: accelerations m/s^2 (a rms: unweighted, 0.4-100 Hz band; aw: ISO 2631-1 Wk), "
             "VDV m/s^1.75, force N, current A")
    return "\n".join(lines + [units])


def write_json(path: Path, scenario: dict, results: dict, info: dict) -> None:
    doc = {"schema": "mrseat-results/1", "scenario": scenario, "results": results,
           "units": metrics.METRIC_UNITS, "controllers": info}
    path.write_text(json.dumps(doc, indent=2, sort_keys=False, allow_nan=True) + "\n")


def write_csv(path: Path, histories: dict, fs: float, rate: float | None) -> float:
    """Time histories of the kept seed, one column per controller and channel.

    Down-sampled to ``rate`` [Hz] with an anti-aliasing polyphase filter
    (scipy.signal.resample_poly) unless ``rate`` is None or >= fs. Returns the
    rate written.
    """
    from fractions import Fraction

    from scipy.signal import resample_poly

    chans = ("a1", "a_seat", "x_rel", "v_rel", "force", "current", "demand", "desired")
    names = list(histories)
    if not names:
        return fs
    first = histories[names[0]]
    out_rate = fs if rate is None or rate >= fs else float(rate)
    frac = Fraction(out_rate / fs).limit_denominator(1000)

    def rs(x):
        x = np.nan_to_num(np.asarray(x, dtype=float))
        if frac == 1:
            return x
        return resample_poly(x, frac.numerator, frac.denominator)

    cols = {"t": None, "z0": rs(first["z0"])}
    n = len(cols["z0"])
    cols["t"] = first["t"][0] + np.arange(n) / out_rate
    for name in names:
        for c in chans:
            cols[f"{name}.{c}"] = rs(histories[name][c])[:n]
    header = ",".join(cols)
    data = np.column_stack([cols[k][:n] for k in cols])
    np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.7g")
    return out_rate


def write_plots(folder: Path, histories: dict, fs: float, window: tuple[float, float] = (5.0, 15.0)) -> list[Path]:
    """Time histories, acceleration PSD with Wk, transmissibility, demanded vs achieved force."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy import signal

    folder.mkdir(parents=True, exist_ok=True)
    out = []
    names = list(histories)
    # 1. time histories
    fig, ax = plt.subplots(4, 1, figsize=(10, 9), sharex=True)
    for n in names:
        h = histories[n]
        t = h["t"]
        m = (t >= window[0]) & (t <= window[1])
        ax[0].plot(t[m], h["a1"][m], lw=0.7, label=n)
        ax[1].plot(t[m], 1e3 * h["x_rel"][m], lw=0.7)
        ax[2].plot(t[m], h["force"][m], lw=0.5)
        ax[3].plot(t[m], h["current"][m], lw=0.7)
    ax[0].set_ylabel("operator acc. [m/s²]")
    ax[1].set_ylabel("travel zs−z0 [mm]")
    ax[2].set_ylabel("damper force [N]")
    ax[3].set_ylabel("current [A]")
    ax[3].set_xlabel("time [s]")
    ax[0].legend(fontsize=7, ncol=4)
    fig.tight_layout()
    p = folder / "time_histories.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    out.append(p)
    # 2. PSD of the operator acceleration, Wk on a second axis
    fig, ax = plt.subplots(figsize=(9, 5))
    nper = int(min(len(histories[names[0]]["a1"]), 8 * fs))
    for n in names:
        f, P = signal.welch(histories[n]["a1"], fs=fs, nperseg=nper)
        sel = (f > 0.2) & (f < 100)
        ax.loglog(f[sel], P[sel], lw=0.8, label=n)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("operator acceleration PSD [(m/s²)²/Hz]")
    ax2 = ax.twinx()
    fw = np.logspace(np.log10(0.2), 2, 300)
    ax2.semilogx(fw, metrics.wk_weighting(fw), "k--", lw=1, label="Wk")
    ax2.set_ylabel("|Wk| [-]")
    ax.legend(fontsize=7, loc="lower left")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    p = folder / "acceleration_psd.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    out.append(p)
    # 3. transmissibility floor -> operator (H1 estimate)
    fig, ax = plt.subplots(figsize=(9, 5))
    for n in names:
        h = histories[n]
        f, Pxx = signal.welch(h["a_floor"], fs=fs, nperseg=nper)
        _, Pxy = signal.csd(h["a_floor"], h["a1"], fs=fs, nperseg=nper)
        sel = (f > 0.3) & (f < 30)
        ax.loglog(f[sel], np.abs(Pxy[sel]) / Pxx[sel], lw=0.8, label=n)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("|a_operator / a_floor| (H1) [-]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    p = folder / "transmissibility.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    out.append(p)
    # 4. demanded vs achieved force
    chains = [n for n in names if np.any(np.isfinite(histories[n]["demand"]))]
    if chains:
        fig, axs = plt.subplots(1, len(chains), figsize=(4 * len(chains), 4), squeeze=False)
        for a, n in zip(axs[0], chains):
            h = histories[n]
            k = slice(None, None, max(1, len(h["demand"]) // 4000))
            a.plot(h["demand"][k], h["force"][k], ".", ms=1.5, alpha=0.5, label="achieved")
            a.plot(h["demand"][k], h["desired"][k], ".", ms=1.5, alpha=0.5, label="after limiter")
            lim = np.nanpercentile(np.abs(h["demand"]), 99) or 1.0
            a.plot([-lim, lim], [-lim, lim], "k:", lw=0.8)
            a.set_title(n, fontsize=9)
            a.set_xlabel("demanded force [N]")
            a.set_ylabel("force [N]")
            a.legend(fontsize=7, markerscale=6)
        fig.tight_layout()
        p = folder / "force_demand.png"
        fig.savefig(p, dpi=110)
        plt.close(fig)
        out.append(p)
    return out
