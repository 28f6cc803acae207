"""Writing a comparison: the seat-test tables, results.json, summary.csv, CSV time series and plots.

``results.json`` schema ``mrseat-results/2`` (tests and users rely on it)::

    {"schema": "mrseat-results/2", "mrseat_version": "...", "command": [...],
     "study": {...the study file and the options as given...},
     "units": {METRIC: unit},
     "cases": [{"name": CASE, "scenario": {...Scenario fields...}, "notes": [...],
                "results": {CONTROLLER: {METRIC: {"mean": x, "sd": y, "values": [...]}}},
                "controllers": {CONTROLLER: {...parameters, tuning...}}}]}

``summary.csv``: one row per case and controller, the unit of every column in
its header (``aw_operator [m/s^2]``), mean and sd over the seeds.

SI units: m/s^2, m/s^1.75, m (mm in the tables), N, A, W.
"""
from __future__ import annotations

import csv
import json
import math
import math as _m
from fractions import Fraction
from pathlib import Path

import numpy as np

from . import __version__, metrics
from .outputs import save_figure

SCHEMA = "mrseat-results/2"
#: the table's columns: (metric, header, scale, format)
TABLE_COLUMNS = (
    ("aw_operator", "aw_op [m/s2]", 1.0, ".3f"),
    ("vdv_operator", "VDV_op", 1.0, ".2f"),
    ("a_rms_operator", "a_op rms", 1.0, ".3f"),
    ("seat_factor_surface", "SEAT", 1.0, ".2f"),
    ("seat_factor", "SEAT frame", 1.0, ".2f"),
    ("travel_rms", "travel rms [mm]", 1e3, ".2f"),
    ("travel_peak", "travel pk [mm]", 1e3, ".1f"),
    ("stop_hits", "stop hits", 1.0, ".1f"),
    ("damper_power", "P damper [W]", 1.0, ".2f"),
    ("current_mean", "I mean [A]", 1.0, ".3f"),
)
REFERENCE_ROWS = ("passive", "passive-best", "passive-ref", "pid")
#: the row a law's a_w gain is a share of ("of limit"): the preview limit (mrseat.preview)
LIMIT = "preview-limit"


def _fmt(mean: float, sd: float, scale: float, spec: str) -> str:
    return f"{mean * scale:{spec}}±{sd * scale:{spec}}"


def _pct(x: float, ref: float) -> str:
    if not ref or not math.isfinite(ref) or not math.isfinite(x):
        return "-"
    return f"{100.0 * (x - ref) / ref:+.1f}%"


def limit_share(results: dict, name: str, limit: str = LIMIT, ref: str = "passive") -> float:
    """The share of the preview limit's a_w gain over ``ref`` that row ``name`` reaches [%] (nan without both
    rows)."""
    if limit not in results or ref not in results:
        return float("nan")
    a0 = results[ref]["aw_operator"]["mean"]
    ab = results[limit]["aw_operator"]["mean"]
    if not a0 - ab > 1e-12:
        return float("nan")
    return 100.0 * (a0 - results[name]["aw_operator"]["mean"]) / (a0 - ab)


#: the Markdown table's columns (docs/results.md, the demo's report): (metric, header, scale, decimals)
MARKDOWN_COLUMNS = (("aw_operator", "a_w [m/s²]", 1.0, 3), ("vdv_operator", "VDV [m/s^1.75]", 1.0, 2),
                    ("seat_factor_surface", "SEAT", 1.0, 2), ("seat_factor", "SEAT frame", 1.0, 2),
                    ("travel_rms", "travel rms [mm]", 1e3, 1), ("stop_hits", "stop hits", 1.0, 1),
                    ("damper_power", "P damper [W]", 1.0, 1), ("current_mean", "I mean [A]", 1.0, 2))


def pm(v: dict, scale: float, decimals: int) -> str:
    """``mean ± sd`` of a result ``v`` (``{"mean", "sd"}``) times ``scale``, with ``decimals`` digits."""
    return f"{v['mean'] * scale:.{decimals}f} ± {v['sd'] * scale:.{decimals}f}"


def _vs(aw: float, ref: dict | None) -> str:
    r = None if ref is None else ref.get("aw_operator", {}).get("mean")
    return f"{100 * (aw / r - 1):+.1f} %" if r else "–"


def markdown_table(results: dict) -> str:
    """A case's ``results`` as a Markdown table: the columns of :data:`MARKDOWN_COLUMNS`, a_w against passive,
    passive-best and passive-ref, and the share of the preview limit's a_w gain over passive
    (:func:`limit_share`)."""
    lim = results.get(LIMIT, {}).get("aw_operator", {}).get("mean")
    refs = [r for r in ("passive", "passive-best", "passive-ref") if r in results]
    head = (["controller"] + [h for _, h, _, _ in MARKDOWN_COLUMNS] + [f"a_w vs {r}" for r in refs]
            + (["of limit"] if lim else []))
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for name, r in results.items():
        cells = [f"`{name}`"] + [pm(r[m], k, nd) if m in r else "–" for m, _, k, nd in MARKDOWN_COLUMNS]
        cells += [_vs(r["aw_operator"]["mean"], results[x]) for x in refs]
        if lim:
            share = limit_share(results, name)
            cells.append("–" if not math.isfinite(share) else f"{share:.0f} %")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def format_table(results: dict, reference_names=REFERENCE_ROWS) -> str:
    """Controllers as rows, mean ± sd over seeds, a_w against the references and as a share of the limit's gain."""
    names = list(results)
    head = ["controller"] + [h for _, h, _, _ in TABLE_COLUMNS]
    refs = [r for r in reference_names if r in results]
    for r in refs:
        head += [f"aw vs {r}"]
    if "passive" in results:
        head += ["travel vs passive"]
    has_limit = LIMIT in results and "passive" in results
    if has_limit:
        head += ["of limit"]
    rows = [head]
    for n in names:
        r = results[n]
        row = [n] + [_fmt(r[m]["mean"], r[m]["sd"], k, f) if m in r else "-" for m, _, k, f in TABLE_COLUMNS]
        for ref in refs:
            row.append(_pct(r["aw_operator"]["mean"], results[ref]["aw_operator"]["mean"]))
        if "passive" in results:
            row.append(_pct(r["travel_rms"]["mean"], results["passive"]["travel_rms"]["mean"]))
        if has_limit:
            b = limit_share(results, n)
            row.append("-" if not math.isfinite(b) else f"{b:.0f}%")
        rows.append(row)
    widths = [max(len(row[i]) for row in rows) for i in range(len(head))]
    lines = ["  ".join(c.rjust(w) if i else c.ljust(w) for i, (c, w) in enumerate(zip(row, widths)))
             for row in rows]
    lines.insert(1, "-" * len(lines[0]))
    units = ("aw: ISO 2631-1 Wk-weighted operator acceleration; VDV m/s^1.75; a rms: unweighted, 0.4-100 Hz; "
             "SEAT = aw(seat surface) / aw(floor) (ISO 10326-1's pad, on the cushion), SEAT frame on the suspended "
             "frame; P damper: mean power the damper takes from the seat (net); 'of limit': share of the preview "
             "limit's a_w gain over passive")
    return "\n".join(lines + [units])


def case_text(case: dict) -> str:
    """A case's block: its name, the scenario line, the notes, the tunings, the table."""
    sc = case["scenario"]
    info = case["info"]
    lines = [f"case {case['name']}: {sc.describe()}"]
    lines += [f"  note: {n}" for n in sc.notes()]
    res = case["results"]
    if "aw_floor" in next(iter(res.values())):
        fl = next(iter(res.values()))["aw_floor"]
        lines.append(f"  floor aw {fl['mean']:.3f} ± {fl['sd']:.3f} m/s^2")
    for name, d in info.items():
        t = d.get("tuning")
        if not t:
            continue
        if "sweep" in t:
            u = t["unconstrained"]
            msg = f"  {name}: {t['current']:g} A (sweep on seeds {', '.join(map(str, t['tuning_seeds']))})"
            if u["current"] != t["current"]:
                msg += (f"; the sweep's lowest a_w, {u['current']:g} A ({u['aw_operator']:.3f} m/s^2), "
                        + ("locks the seat" if u["locked"] else "uses more travel or stop hits than 0 A")
                        + f" (travel {100 * u['travel_ratio']:.0f} % of 0 A's): not a passive design")
            lines.append(msg)
        elif "spring_rate" in t:  # passive-ref: the grid point chosen
            lines.append(f"  {name}: spring {t['spring_rate']:.0f} N/m ({t['frequency']:g} Hz with the person), viscous "
                         f"damper {t['viscous_damper']:.0f} N s/m (damping ratio {t['damping_ratio']:g}; tuned on seeds "
                         f"{', '.join(map(str, t['tuning_seeds']))}" + ("" if t["constraint_met"] else
                                                                        "; every grid point hit the stops") + ")")
        elif "r" in t:
            fl = "white floor" if not t.get("floor_hz") else f"floor model {t['floor_hz']:.2f} Hz"
            wt = "Wk-weighted" if t.get("weighting", "wk") == "wk" else "unweighted"
            lines.append(f"  {name}: r {t['r']:g}, q_travel {t['q_travel']:g}, {fl}, {wt} (tuned on seeds "
                         f"{', '.join(map(str, t['tuning_seeds']))}" + ("" if t["constraint_met"] else
                                                                        "; no grid point met the travel limit") + ")")
    warn = clipping_warnings(res, info)
    head = "\n".join(warn) + "\n" if warn else ""
    return head + "\n".join(lines) + "\n\n" + format_table(res)


def clipping_warnings(results: dict, info: dict) -> list[str]:
    """One WARNING line per row whose inputs reached their end of scale (the sensors' full scale or a frame's
    range): its figures are not those of a seat whose sensors fit the ride."""
    out = []
    for name, m in results.items():
        share = m.get("clipped_share", {}).get("mean", 0.0)
        if not share:
            continue
        sig = (info.get(name) or {}).get("frames_clipped") or {}
        what = ", ".join(f"{k} {v}" for k, v in sorted(sig.items())) if sig else "the accelerometers' full scale"
        faults = m.get("range_fault_share", {}).get("mean", 0.0)
        out.append(f"WARNING: {name}: inputs at their end of scale in {100 * share:.3g} % of the periods ({what}); "
                   f"the ECU's range faults in {100 * faults:.3g} % (fail-safe current there): not valid comfort "
                   f"figures for this seat's sensors")
    return out


def _jsonable(info: dict) -> dict:
    return json.loads(json.dumps(info, default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o)))


def write_json(path: Path, cases: list[dict], study: dict | None = None, command: list[str] | None = None) -> None:
    """results.json (schema :data:`SCHEMA`) for ``cases`` (dicts with name, scenario, results, info)."""
    doc = {"schema": SCHEMA, "mrseat_version": __version__, "command": list(command or []),
           "study": _jsonable(study or {}), "units": metrics.METRIC_UNITS,
           "cases": [{"name": c["name"], "scenario": c["scenario"].to_dict(), "notes": c["scenario"].notes(),
                      "results": c["results"], "controllers": _jsonable(c.get("info", {}))} for c in cases]}
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(json.dumps(doc, indent=2, sort_keys=False, allow_nan=True) + "\n")
    tmp.replace(path)


#: summary.csv columns: metric, header with its unit, scale
SUMMARY_METRICS = (
    ("aw_operator", "aw_operator [m/s^2]", 1.0), ("vdv_operator", "vdv_operator [m/s^1.75]", 1.0),
    ("a_rms_operator", "a_rms_operator [m/s^2]", 1.0), ("mtvv_operator", "mtvv_operator [m/s^2]", 1.0),
    ("aw_seat", "aw_seat [m/s^2]", 1.0), ("aw_floor", "aw_floor [m/s^2]", 1.0), ("seat_factor", "seat_factor [1]", 1.0),
    ("aw_surface", "aw_surface [m/s^2]", 1.0), ("seat_factor_surface", "seat_factor_surface [1]", 1.0),
    ("travel_rms", "travel_rms [mm]", 1e3), ("travel_peak", "travel_peak [mm]", 1e3), ("stop_hits", "stop_hits [1]", 1.0),
    ("force_rms", "force_rms [N]", 1.0), ("current_mean", "current_mean [A]", 1.0), ("coil_power", "coil_power [W]", 1.0),
    ("damper_power", "damper_power [W]", 1.0), ("damper_power_in", "damper_power_in [W]", 1.0),
    ("clipped_share", "clipped_share [1]", 1.0), ("range_fault_share", "range_fault_share [1]", 1.0),
)


def write_summary_csv(path: Path, cases: list[dict]) -> None:
    """One row per case and controller; mean and sd over the seeds; units in the header."""
    head = ["case", "preset", "input", "operator_mass [kg]", "seeds", "controller"]
    for _, h, _ in SUMMARY_METRICS:
        name, unit = h.split(" ")
        head += [f"{name}_mean {unit}", f"{name}_sd {unit}"]
    head += ["aw_vs_passive [%]", "aw_vs_passive_best [%]", "aw_vs_passive_ref [%]", "limit_share [%]"]
    tmp = path.with_name(path.name + ".part")
    with tmp.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(head)
        for c in cases:
            sc, res = c["scenario"], c["results"]
            for n, r in res.items():
                row = [c["name"], sc.preset, sc.input, f"{sc.mass:g}", sc.seeds, n]
                for m, _, k in SUMMARY_METRICS:
                    row += [f"{r[m]['mean'] * k:.6g}", f"{r[m]['sd'] * k:.6g}"] if m in r else ["", ""]
                for ref in ("passive", "passive-best", "passive-ref"):
                    base = res[ref]["aw_operator"]["mean"] if ref in res else 0.0
                    row.append(f"{100 * (r['aw_operator']['mean'] / base - 1):.2f}" if base > 0 else "")
                b = limit_share(res, n)
                row.append(f"{b:.1f}" if math.isfinite(b) else "")
                w.writerow(row)
    tmp.replace(path)


#: 1/3-octave band centres [Hz] of the transmissibility table (IEC 61260 nominal, 0.5-20 Hz)
THIRD_OCTAVES = (0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0)


def band_powers(x, fs: float, bands=THIRD_OCTAVES) -> np.ndarray:
    """Mean-square of ``x`` per 1/3-octave band (Welch PSD, 8 s segments, summed over each band's bins
    times the bin width) [unit^2]; the square root is the band's rms."""
    # scipy on first use: about 0.3 s to import, which most callers of this module never need
    from scipy import signal

    nper = int(min(len(x), 8 * fs))
    f, P = signal.welch(x, fs=fs, nperseg=nper)
    df = f[1] - f[0]
    return np.array([float(np.sum(P[(f >= fc * 2 ** (-1 / 6)) & (f < fc * 2 ** (1 / 6))])) * df for fc in bands])


def transmissibility(hist: dict, fs: float, bands=THIRD_OCTAVES) -> np.ndarray:
    """Floor-to-operator acceleration transmissibility per 1/3-octave band: sqrt(S_op / S_floor) [-]."""
    pf, po = band_powers(hist["a_floor"], fs, bands), band_powers(hist["a1"], fs, bands)
    return np.array([math.sqrt(o / f) if f > 0 else float("nan") for f, o in zip(pf, po)])


def write_transmissibility_csv(path: Path, histories: dict, fs: float) -> None:
    """The transmissibility table: one row per 1/3-octave band, one column per controller."""
    names = list(histories)
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["band_centre [Hz]"] + [f"{n} [1]" for n in names])
        cols = [transmissibility(histories[n], fs) for n in names]
        for k, fc in enumerate(THIRD_OCTAVES):
            w.writerow([f"{fc:g}"] + [f"{c[k]:.4g}" for c in cols])


#: the channels of a time history and their units (SI)
CHANNELS = {"a1": "m/s^2", "a_seat": "m/s^2", "x_rel": "m", "v_rel": "m/s", "force": "N", "current": "A",
            "demand": "N", "desired": "N"}
#: what every controller shares: the time and the base input
SHARED = {"t": "s", "z0": "m", "a_floor": "m/s^2"}


def _resampled(histories: dict, fs: float, rate: float | None):
    """(rate written, {column: (controller or None, channel, unit, values)}) for the exports."""

    # scipy on first use: about 0.3 s to import, which most callers of this module never need
    from scipy.signal import resample_poly

    names = list(histories)
    first = histories[names[0]]
    out_rate = fs if rate is None or rate >= fs else float(rate)
    frac = Fraction(out_rate / fs).limit_denominator(1000)

    def rs(x):
        x = np.nan_to_num(np.asarray(x, dtype=float))
        return x if frac == 1 else resample_poly(x, frac.numerator, frac.denominator)

    z0 = rs(first["z0"])
    n = len(z0)
    cols = {"t": (None, "t", "s", first["t"][0] + np.arange(n) / out_rate), "z0": (None, "z0", "m", z0)}
    if "a_floor" in first:
        cols["a_floor"] = (None, "a_floor", "m/s^2", rs(first["a_floor"])[:n])
    for name in names:
        for c, unit in CHANNELS.items():
            cols[f"{name}:{c}"] = (name, c, unit, rs(histories[name][c])[:n])
    return out_rate, cols, n


def write_csv(path: Path, histories: dict, fs: float, rate: float | None) -> float:
    """Time histories of the kept seed: ``t [s]``, ``z0 [m]``, ``a_floor [m/s^2]`` (the base input every
    controller shares), then one column per controller and channel named ``CONTROLLER:channel [unit]``
    (split at the first ``:``; controller names hold no colon), e.g. ``passive-0.5:a1 [m/s^2]``.

    Down-sampled to ``rate`` [Hz] with an anti-aliasing polyphase filter
    (scipy.signal.resample_poly) unless ``rate`` is None or >= fs. Returns the
    rate written.
    """
    if not histories:
        return fs
    out_rate, cols, n = _resampled(histories, fs, rate)
    header = ",".join(f"{k} [{u}]" for k, (_, _, u, _) in cols.items())
    data = np.column_stack([v[:n] for (_, _, _, v) in cols.values()])
    np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.7g")
    return out_rate


def _mat_name(name: str) -> str:
    """A MATLAB field name for a controller (letters, digits, underscores; a letter first)."""
    out = "".join(ch if ch.isalnum() else "_" for ch in name)
    return out if out[:1].isalpha() else "c_" + out


def write_mat(path: Path, histories: dict, fs: float, rate: float | None, info: dict | None = None) -> float:
    """The same time histories as :func:`write_csv` for MATLAB (``scipy.io.savemat``, v5): ``t``, ``z0``,
    ``a_floor`` at the top, a struct per controller (``fw_lqg.a1``, ...; the original names in
    ``controllers``), ``units`` (channel -> unit) and ``fs`` [Hz]; ``info`` (optional) as ``info``."""
    # scipy on first use: about 0.3 s to import, which most callers of this module never need
    from scipy.io import savemat

    if not histories:
        return fs
    out_rate, cols, n = _resampled(histories, fs, rate)
    doc: dict = {"fs": out_rate, "units": {**SHARED, **CHANNELS},
                 "controllers": np.array(list(histories), dtype=object)}  # a cell array: names unpadded
    for key, (ctrl, chan, _, v) in cols.items():
        if ctrl is None:
            doc[chan] = v[:n]
        else:
            doc.setdefault(_mat_name(ctrl), {})[chan] = v[:n]
    if info:
        doc["info"] = {_mat_name(k): json.dumps(v, default=str) for k, v in info.items()}
    savemat(str(path), doc, do_compression=True, oned_as="column")
    return out_rate


#: the reference rows, drawn in greys and black so the laws stand out
_REFERENCE_STYLE = {"passive": ("0.55", "-"), "passive-best": ("0.35", "--"), "passive-ref": ("tab:brown", "--"),
                    "preview-limit": ("k", ":"), "clipped-lqr": ("0.1", (0, (3, 1, 1, 1))),
                    "active-lqr": ("k", "-."), "active-skyhook": ("0.2", (0, (1, 2)))}


def styles(names) -> dict:
    """A distinct (colour, line style) per controller: the references in greys, the laws through the ten
    tab10 colours, then again with dashed, dotted and dash-dot lines (40 before a style repeats)."""
    # matplotlib only when a figure is drawn (about 0.5 s to import)
    import matplotlib

    cmap = matplotlib.colormaps["tab10"]
    out, k = {}, 0
    for n in names:
        if n in _REFERENCE_STYLE:
            out[n] = _REFERENCE_STYLE[n]
        else:
            out[n] = (cmap(k % 10), ("-", "--", ":", "-.")[(k // 10) % 4])
            k += 1
    return out


def _grid(n: int, ncols: int = 4):
    cols = max(1, min(ncols, n))
    return _m.ceil(n / cols), cols


class _Figures:
    """What every figure of :func:`write_plots` shares: the folder, the histories and their styles, the
    windows, the title's suffix, and ``save`` (laid out, written, closed, listed in ``out``)."""

    def __init__(self, plt, signal, folder: Path, histories: dict, fs: float, window, title: str):
        self.plt, self.signal, self.folder, self.h, self.fs, self.window = plt, signal, folder, histories, fs, window
        self.names = list(histories)
        self.st = styles(self.names)
        self.sub = f" — {title}" if title else ""
        self.zoom = (window[0], window[0] + 1.0)
        self.nper = int(min(len(histories[self.names[0]]["a1"]), 8 * fs))
        self.out: list[Path] = []

    def finish(self, ax, xlabel: str, ylabel: str, title: str, ncol: int, **legend) -> None:
        """Label ``ax`` (its ``title`` with the figure's suffix), a grid on both scales' ticks and a legend of
        ``ncol`` columns (``legend``: more of matplotlib's legend options)."""
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_title(title + self.sub)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, ncol=ncol, **legend)

    def save(self, fig, name: str) -> None:
        path = self.folder / name
        save_figure(fig, path)
        self.out.append(path)


def write_plots(folder: Path, histories: dict, fs: float, window: tuple[float, float] = (5.0, 15.0),
                results: dict | None = None, title: str = "") -> list[Path]:
    """The report's figures, each titled, with units and one style per controller (:func:`styles`):
    time histories (operator acceleration and travel over ``window``, force and current over its first
    second), the operator acceleration PSD with Wk, the transmissibility, the Wk-weighted operator
    acceleration per 1/3-octave band against the floor's, force-velocity and force-displacement loops,
    demanded against achieved force (panels on a grid), and with ``results`` the Pareto plot of a_w
    against travel (coil power as colour). One function per figure (``_plot_*``)."""
    # matplotlib only when a figure is drawn (about 0.5 s to import)
    import matplotlib

    matplotlib.use("Agg")
    # scipy on first use: about 0.3 s to import, which most callers of this module never need
    import matplotlib.pyplot as plt
    from scipy import signal

    folder.mkdir(parents=True, exist_ok=True)
    g = _Figures(plt, signal, folder, histories, fs, window, title)
    for plot in (_plot_time_histories, _plot_psd, _plot_transmissibility, _plot_third_octaves, _plot_force_loops,
                 _plot_force_demand):
        plot(g)
    if results:
        _plot_pareto(g, results)
    return g.out


def _plot_time_histories(g: _Figures) -> None:
    """Operator acceleration and travel over the window, force and current over its first second."""
    fig, ax = g.plt.subplots(4, 1, figsize=(11, 10))
    for n in g.names:
        h = g.h[n]
        t = h["t"]
        c, ls = g.st[n]
        m = (t >= g.window[0]) & (t <= g.window[1])
        z = (t >= g.zoom[0]) & (t <= g.zoom[1])
        ax[0].plot(t[m], h["a1"][m], lw=0.7, color=c, ls=ls, label=n)
        ax[1].plot(t[m], 1e3 * h["x_rel"][m], lw=0.7, color=c, ls=ls)
        ax[2].plot(t[z], h["force"][z], lw=0.8, color=c, ls=ls)
        ax[3].plot(t[z], h["current"][z], lw=0.8, color=c, ls=ls)
    for a_, lab in zip(ax, ("operator acceleration [m/s²]", "travel zs − z0 [mm]", "damper force [N]",
                            "coil current [A]")):
        a_.set_ylabel(lab)
        a_.grid(True, alpha=0.3)
    ax[1].set_xlabel("time [s]")
    ax[3].set_xlabel(f"time [s] (the first second of the window, {g.zoom[0]:g}–{g.zoom[1]:g} s)")
    ax[0].set_title("Time histories" + g.sub)
    ax[0].legend(fontsize=7, ncol=5, loc="upper right")
    g.save(fig, "time_histories.png")


def _plot_psd(g: _Figures) -> None:
    """PSD of the operator acceleration, Wk on a second axis."""
    fig, ax = g.plt.subplots(figsize=(10, 5.5))
    for n in g.names:
        f, P = g.signal.welch(g.h[n]["a1"], fs=g.fs, nperseg=g.nper)
        sel = (f > 0.2) & (f < 100)
        ax.loglog(f[sel], P[sel], lw=0.8, color=g.st[n][0], ls=g.st[n][1], label=n)
    ax2 = ax.twinx()
    fw = np.logspace(np.log10(0.2), 2, 300)
    ax2.semilogx(fw, metrics.wk_weighting(fw), color="m", ls="--", lw=1, label="Wk")
    ax2.set_ylabel("|Wk| [-] (magenta, dashed)")
    g.finish(ax, "frequency [Hz]", "operator acceleration PSD [(m/s²)²/Hz]",
             "Operator acceleration spectrum (Welch) and the ISO 2631-1 Wk weighting", 2, loc="lower left")
    g.save(fig, "acceleration_psd.png")


def _plot_transmissibility(g: _Figures) -> None:
    """Transmissibility floor -> operator (H1 estimate)."""
    fig, ax = g.plt.subplots(figsize=(10, 5.5))
    for n in g.names:
        h = g.h[n]
        f, Pxx = g.signal.welch(h["a_floor"], fs=g.fs, nperseg=g.nper)
        _, Pxy = g.signal.csd(h["a_floor"], h["a1"], fs=g.fs, nperseg=g.nper)
        sel = (f > 0.3) & (f < 30)
        ax.loglog(f[sel], np.abs(Pxy[sel]) / Pxx[sel], lw=0.8, color=g.st[n][0], ls=g.st[n][1], label=n)
    g.finish(ax, "frequency [Hz]", "|a_operator / a_floor| (H1) [-]", "Transmissibility, floor to operator", 2)
    g.save(fig, "transmissibility.png")


def _plot_third_octaves(g: _Figures) -> None:
    """Wk-weighted operator acceleration per 1/3-octave band, against the floor's."""
    fig, ax = g.plt.subplots(figsize=(10, 5.5))
    bands = np.array(THIRD_OCTAVES)
    x = np.arange(len(bands))

    def band_levels(a):  # Wk-weighted rms per band; a band without a bin is not drawn
        p = band_powers(metrics.wk_filter(a, g.fs), g.fs, bands)
        return np.where(p > 0, np.sqrt(p), np.nan)

    ax.plot(x, band_levels(g.h[g.names[0]]["a_floor"]), color="k", lw=2, marker="s", ms=3, label="floor")
    for n in g.names:
        ax.plot(x, band_levels(g.h[n]["a1"]), color=g.st[n][0], ls=g.st[n][1], lw=1, marker=".", label=n)
    ax.set_xticks(x, [f"{b:g}" for b in bands], rotation=45)
    ax.set_yscale("log")
    g.finish(ax, "1/3-octave band centre [Hz]", "Wk-weighted rms per band [m/s²]",
             "Operator a_w by 1/3-octave band against the floor (both Wk-weighted)", 3)
    g.save(fig, "third_octave_aw.png")


def _plot_force_loops(g: _Figures) -> None:
    """Force-velocity and force-displacement loops over one second, a panel pair per row."""
    rows, cols = _grid(len(g.names))
    fig, axs = g.plt.subplots(2 * rows, cols, figsize=(3.6 * cols, 5.6 * rows), squeeze=False)
    for k, n in enumerate(g.names):
        h = g.h[n]
        t = h["t"]
        z = (t >= g.zoom[0]) & (t <= g.zoom[1])
        r_, c_ = divmod(k, cols)
        a_v, a_x = axs[2 * r_][c_], axs[2 * r_ + 1][c_]
        a_v.plot(h["v_rel"][z], h["force"][z], lw=0.6, color=g.st[n][0])
        a_x.plot(1e3 * h["x_rel"][z], h["force"][z], lw=0.6, color=g.st[n][0])
        a_v.set_title(n, fontsize=9)
        a_v.set_xlabel("relative velocity [m/s]", fontsize=8)
        a_x.set_xlabel("deflection [mm]", fontsize=8)
        for a_ in (a_v, a_x):
            a_.set_ylabel("force [N]", fontsize=8)
            a_.grid(True, alpha=0.3)
    for k in range(len(g.names), rows * cols):
        r_, c_ = divmod(k, cols)
        axs[2 * r_][c_].axis("off")
        axs[2 * r_ + 1][c_].axis("off")
    fig.suptitle(f"Damper force loops, {g.zoom[0]:g}–{g.zoom[1]:g} s" + g.sub)
    g.save(fig, "force_loops.png")


def _plot_force_demand(g: _Figures) -> None:
    """Demanded against achieved force, for the rows that demand one (the semi-active envelope)."""
    chains = [n for n in g.names if np.any(np.isfinite(g.h[n]["demand"]))]
    if not chains:
        return
    rows, cols = _grid(len(chains))
    fig, axs = g.plt.subplots(rows, cols, figsize=(3.8 * cols, 3.6 * rows), squeeze=False)
    for k, n in enumerate(chains):
        a_ = axs[k // cols][k % cols]
        h = g.h[n]
        sl = slice(None, None, max(1, len(h["demand"]) // 4000))
        a_.plot(h["demand"][sl], h["force"][sl], ".", ms=1.5, alpha=0.5, label="achieved")
        a_.plot(h["demand"][sl], h["desired"][sl], ".", ms=1.5, alpha=0.5, label="after limiter")
        lim = np.nanpercentile(np.abs(h["demand"]), 99) or 1.0
        a_.plot([-lim, lim], [-lim, lim], "k:", lw=0.8)
        a_.set_title(n, fontsize=9)
        a_.set_xlabel("demanded force [N]", fontsize=8)
        a_.set_ylabel("force [N]", fontsize=8)
        a_.legend(fontsize=7, markerscale=6)
    for k in range(len(chains), rows * cols):
        axs[k // cols][k % cols].axis("off")
    fig.suptitle("Demanded against achieved force (the semi-active envelope)" + g.sub)
    g.save(fig, "force_demand.png")


def _plot_pareto(g: _Figures, results: dict) -> None:
    """a_w against travel, coil power as colour, mean over the seeds."""
    fig, ax = g.plt.subplots(figsize=(8, 6))
    rn = [n for n in results if {"aw_operator", "travel_rms"} <= set(results[n])]
    aw_ = np.array([results[n]["aw_operator"]["mean"] for n in rn])
    tr = np.array([1e3 * results[n]["travel_rms"]["mean"] for n in rn])
    pw = np.array([results[n].get("coil_power", {"mean": 0.0})["mean"] for n in rn])
    sc_ = ax.scatter(tr, aw_, c=pw, cmap="viridis", s=50, edgecolor="k", zorder=3)
    for n, xx, yy in zip(rn, tr, aw_):
        ax.annotate(n, (xx, yy), fontsize=7, xytext=(4, 3), textcoords="offset points")
    fig.colorbar(sc_, ax=ax, label="coil power [W]")
    ax.set_xlabel("travel rms [mm]")
    ax.set_ylabel("operator a_w [m/s²] (ISO 2631-1)")
    ax.set_title("Comfort against travel, mean over the seeds" + g.sub)
    ax.grid(True, alpha=0.3)
    g.save(fig, "pareto_aw_travel.png")
