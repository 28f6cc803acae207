"""Regenerate the measured results the documents show: ``python -m tools.results``.

Runs the shipped studies (``mrseat simulate --config NAME``, ``mrseat/data/studies/``) into
``results/<NAME>/`` and writes, from their ``results.json``:

- ``docs/results.md``: one section per study, its command, scenario line, notes, tunings and
  the table (mean ± sd over the seeds);
- the README's results block, between ``<!-- results:begin -->`` and ``<!-- results:end -->``:
  the realistic default's table and the paper preset's.

``--only NAME`` runs one study; ``--from-results`` rewrites the documents from the results
already in ``results/`` without simulating (what a reviewer does after the runs); ``--jobs``.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

from mrseat import report
from mrseat.controllers import SHIPPED  # the row each case's verdict reads

ROOT = Path(__file__).resolve().parent.parent
STUDIES = ("realistic", "paper", "floors")
README_STUDIES = ("realistic", "paper")
#: rows that are no seat one could build: limits, ideal actuators and the LQR tuned per case on the true state
#: with the exact inverse (never "the winner")
NOT_A_SEAT = ("preview-limit", "active-lqr", "active-skyhook", "clipped-lqr")


def command(name: str, jobs: int) -> list[str]:
    return [sys.executable, "-m", "mrseat", "simulate", "--config", name, "--out", f"results/{name}", "--jobs",
            str(jobs), "--no-progress"]


def verdict(case: dict) -> str | None:
    """Which seat wins the case on the operator's a_w, and how the shipped chain stands against passive-ref."""
    res = case["results"]
    if "passive-ref" not in res:
        return None
    hits = res["passive-ref"]["stop_hits"]["mean"]
    seats = {n: r for n, r in res.items() if n not in NOT_A_SEAT and r["stop_hits"]["mean"] <= hits}
    win = min(seats, key=lambda n: seats[n]["aw_operator"]["mean"])
    out = (f"Best seat on a_w with no more end-stop hits than `passive-ref`: `{win}` "
           f"({seats[win]['aw_operator']['mean']:.3f} m/s²)")
    if SHIPPED in res:
        a, b = res[SHIPPED], res["passive-ref"]
        ra = a["aw_operator"]["mean"] / b["aw_operator"]["mean"]
        rs = a["seat_factor_surface"]["mean"] / b["seat_factor_surface"]["mean"]
        who = "the MR seat" if ra < 1 else "the passive seat"
        out += (f"; `{SHIPPED}` against `passive-ref`: a_w × {ra:.2f}, SEAT × {rs:.2f}, end-stop hits "
                f"{a['stop_hits']['mean']:.1f} vs {b['stop_hits']['mean']:.1f}: {who} wins")
    return out + "."


def floors_summary(doc: dict) -> str:
    """One line per case: the floor, passive-ref and the shipped chain side by side (the goals' view)."""
    head = ["case", "floor a_w", "`passive-ref` a_w", "SEAT", f"`{SHIPPED}` a_w", "SEAT", "a_w ratio", "SEAT ratio",
            "hits (ref, MR)", "`passive-best` a_w", "winner"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    ratios = []
    for case in doc["cases"]:
        res = case["results"]
        if SHIPPED not in res or "passive-ref" not in res:
            continue
        a, b = res[SHIPPED], res["passive-ref"]
        fl = a["aw_floor"]["mean"]
        ra = a["aw_operator"]["mean"] / b["aw_operator"]["mean"]
        rs = a["seat_factor_surface"]["mean"] / b["seat_factor_surface"]["mean"]
        ratios.append(ra)
        lines.append("| " + " | ".join([
            case["name"], f"{fl:.3f}", f"{b['aw_operator']['mean']:.3f}", f"{b['seat_factor_surface']['mean']:.2f}",
            f"{a['aw_operator']['mean']:.3f}", f"{a['seat_factor_surface']['mean']:.2f}", f"{ra:.2f}", f"{rs:.2f}",
            f"{b['stop_hits']['mean']:.1f}, {a['stop_hits']['mean']:.1f}",
            f"{res['passive-best']['aw_operator']['mean']:.3f}" if "passive-best" in res else "–",
            "MR" if ra < 1 else "passive"]) + " |")
    if not ratios:
        return ""
    lines.append("")
    lines.append(f"a_w ratio: mean {sum(ratios) / len(ratios):.2f}, worst {max(ratios):.2f} over {len(ratios)} cases.")
    return "\n".join(lines)


def study_markdown(name: str, doc: dict, level: str = "##") -> str:
    out = [f"{level} `{name}`: {doc['study'].get('study', {}).get('name', name)}", "",
           f"`mrseat simulate --config {name}` (mrseat {doc['mrseat_version']}; `python -m tools.results "
           f"--only {name}` regenerates this section).", ""]
    summary = floors_summary(doc) if len(doc["cases"]) > 1 else ""
    if summary:
        out += [summary, ""]
    for case in doc["cases"]:
        sc = case["scenario"]
        out.append(f"**{case['name']}**: {sc['preset']} preset, {sc['run_duration']:g} s × {sc['seeds']} seeds "
                   f"at {sc['fs']:g} Hz, {sc['mass']:g} kg operator, damper {sc['damper']}, driver lag "
                   f"{1e3 * sc['driver_tau_effective']:g} ms; floor a_w "
                   f"{report.pm(next(iter(case['results'].values()))['aw_floor'], 1.0, 3)} m/s².")
        for n in case["notes"]:
            out.append(f"Note: {n}.")
        for cname, info in case["controllers"].items():
            t = info.get("tuning")
            if t and "sweep" in t:
                u = t["unconstrained"]
                extra = "" if u["current"] == t["current"] else (
                    f"; the sweep's lowest a_w is {u['current']:g} A, which "
                    + ("locks the seat" if u["locked"] else "uses more travel") + ": not a passive design")
                out.append(f"`{cname}` = {t['current']:g} A{extra}.")
            elif t and "spring_rate" in t:  # passive-ref
                out.append(f"`{cname}`: spring {t['spring_rate']:.0f} N/m ({t['frequency']:g} Hz with the person), "
                           f"viscous damper {t['viscous_damper']:.0f} N s/m (damping ratio {t['damping_ratio']:g}).")
            elif t and "r" in t:
                fl = "a white floor" if not t.get("floor_hz") else f"the {t['floor_hz']:.2f} Hz floor model"
                wt = "Wk-weighted" if t.get("weighting", "wk") == "wk" else "unweighted"
                out.append(f"`{cname}`: r = {t['r']:g}, q_travel = {t['q_travel']:g}, {fl}, {wt} acceleration.")
        v = verdict(case)
        if v:
            out.append(v)
        out += ["", report.markdown_table(case["results"]), ""]
    return "\n".join(out)


def damper_markdown() -> str:
    """The shipped MR damper's specification as a supplier builds to it (:func:`mrseat.design.damper_spec`)."""
    # the models on first use: rewriting the documents from results/ loads no numerical code
    from mrseat.design import damper_spec
    from mrseat.models.bouc_wen import BoucWenParams
    from mrseat.scenario import DRIVER_TAU

    s = damper_spec(BoucWenParams.preset("mr").with_(tau=DRIVER_TAU))
    lines = ["| stroke velocity [m/s] | force at 0 A [N] | force at I_max [N] |", "|---:|---:|---:|"]
    lines += [f"| {r['velocity_m_s']:g} | {r['force_0A_N']:.0f} | {r['force_Imax_N']:.0f} |"
              for r in s["stroke_velocity_forces"]]
    lines += ["", f"I_max {s['current_max_A']:g} A into a {s['coil_resistance_ohm']:g} Ω coil; response time (63 % of "
              f"a current step, the coil and its driver) {1e3 * s['response_time_s']:g} ms; force on a steady stroke "
              "(the hysteresis at saturation, mid-stroke), from `mrseat/data/damper_mr.json` (written by "
              "`python -m tools.results`)."]
    return "\n".join(lines)


def _put_block(path: Path, name: str, body: str) -> bool:
    src = path.read_text()
    a, b = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    if a not in src or b not in src:
        return False
    head, rest = src.split(a, 1)
    _, tail = rest.split(b, 1)
    path.write_text(head + a + "\n" + body + "\n" + b + tail)
    return True


def write_docs(root: Path = ROOT, names=STUDIES) -> list[str]:
    """docs/results.md and the README block from ``results/<name>/results.json``; returns what was written."""
    docs = {}
    for n in names:
        p = root / "results" / n / "results.json"
        if p.is_file():
            docs[n] = json.loads(p.read_text())
    if not docs:
        raise SystemExit("no results/<study>/results.json to write from: run without --from-results first")
    text = ["# Results", "",
            "Measured by `python -m tools.results`, which runs each shipped study (`mrseat/data/studies/`) "
            "and writes this page and the README's results block. Mean ± sd over the seeds; a_w is the ISO 2631-1 "
            "Wk-weighted operator acceleration, SEAT = a_w(seat surface) / a_w(floor) (ISO 10326-1's pad, on the "
            "cushion; SEAT frame on the suspended frame), P damper the mean power the damper takes from the seat "
            "(positive: it dissipates), 'of limit' the share of the preview limit's a_w gain over passive that a row "
            "reaches. `passive-ref` is the best linear passive seat of the same stroke, `passive-best` the same MR "
            "seat at its best constant current; they and `clipped-lqr` are tuned on seeds 1000 and 1001, never on "
            "the reported ones (docs/scenario.md).", ""]
    for n, d in docs.items():
        text.append(study_markdown(n, d))
    (root / "docs").mkdir(exist_ok=True)
    (root / "docs" / "results.md").write_text("\n".join(text))
    written = ["docs/results.md"]
    if _put_block(root / "docs" / "seat.md", "damper-spec", damper_markdown()):
        written.append("docs/seat.md")
    readme = root / "README.md"
    block = []
    for n in README_STUDIES:
        if n in docs:
            block.append(study_markdown(n, docs[n], level="###"))
    if "floors" in docs and floors_summary(docs["floors"]):  # the product's claim: every floor, one line each
        block.append(f"### `floors`: {docs['floors']['study'].get('study', {}).get('name', 'floors')}\n\n"
                     f"`mrseat simulate --config floors`: the shipped chain against `passive-ref` on every case "
                     f"(each case's table in [docs/results.md](docs/results.md)).\n\n" + floors_summary(docs["floors"])
                     + "\n")
    src = readme.read_text()
    a, b = "<!-- results:begin -->", "<!-- results:end -->"
    if block and a in src and b in src:
        head, rest = src.split(a, 1)
        _, tail = rest.split(b, 1)
        readme.write_text(head + a + "\n" + "\n".join(block) + "\n" + b + tail)
        written.append("README.md")
    return written


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", choices=STUDIES, action="append", help="run this study only (repeatable)")
    ap.add_argument("--from-results", action="store_true", help="only rewrite the documents from results/")
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args(argv)
    names = a.only or list(STUDIES)
    if not a.from_results:
        for n in names:
            print("$", " ".join(command(n, a.jobs)[1:]), flush=True)
            r = subprocess.run(command(n, a.jobs), cwd=ROOT)
            if r.returncode:
                return r.returncode
    print("wrote", ", ".join(write_docs(ROOT)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
