"""The comfort goals of issues 15-16, measured: reads the shipped studies' results and prints each goal beside
its figure, met or not.

    python -m mrseat.tools.results            # first: runs the shipped studies into results/
    python -m mrseat design --config floors --out results/design
    python tools/bench/bench_goals.py [--law fw-lqg] [--results results]

Goals (issue 16):

- paper preset: the shipped chain a_w <= -30 % against passive 0 A and within 10 % of the bound's a_w, travel no
  worse than passive;
- realistic floors (every case of ``floors``: ISO 5007 classes 1-3 and the three tractors, 55 and 98 kg): the
  shipped chain never worse than passive-best on a_w, and within 10 % of the bound;
- with the design study's recommended damper, the chain >= 30 % below today's Table 2 passive seat on class 1;
- issue 15: the bound at least as good as every semi-active row (up to noise: 2 sd of the difference).
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

LOCKED = 0.2  # a travel rms below this share of the 0 A seat's is a locked seat (docs/scenario.md)
SEMI = ("passive", "passive-best", "skyhook", "skyhook-exact", "skyhook-lc", "hybrid-lc", "lqg", "adrc-sky",
        "pid", "adrc", "adrc-tuned", "fw-adrc", "fw-pid", "fw-lqg", "fw-hybrid", "fw-skyhook", "fw-adrc-sky",
        "fw-adrc-anfis")


def _load(root: Path, name: str):
    p = root / name / "results.json"
    return json.loads(p.read_text()) if p.is_file() else None


def _v(res, row, m="aw_operator"):
    return res[row][m]["mean"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--law", default="fw-lqg")
    ap.add_argument("--results", type=Path, default=Path("results"))
    a = ap.parse_args(argv)
    law = a.law
    lines = []

    def goal(text, ok, figure):
        lines.append(f"{'met ' if ok else 'MISS'}  {text}: {figure}")

    paper = _load(a.results, "paper")
    if paper:
        res = paper["cases"][0]["results"]
        if law in res:
            aw, p0, b = _v(res, law), _v(res, "passive"), _v(res, "bound")
            goal("paper: chain <= -30 % a_w vs passive 0 A", aw <= 0.7 * p0, f"{100 * (aw / p0 - 1):+.1f} %")
            goal("paper: chain within 10 % of the bound", aw <= 1.1 * b, f"{aw:.3f} vs bound {b:.3f} "
                 f"({100 * (aw / b - 1):+.1f} %)")
            t, t0 = _v(res, law, "travel_rms"), _v(res, "passive", "travel_rms")
            goal("paper: travel no worse than passive", t <= t0, f"{1e3 * t:.2f} vs {1e3 * t0:.2f} mm")
    floors = _load(a.results, "floors")
    cases = [c for c in floors["cases"] if law in c["results"]] if floors else []
    if cases:
        worst_pb, worst_b, worst_free = -math.inf, -math.inf, -math.inf
        locked = []
        for case in cases:
            res = case["results"]
            aw, pb, b = _v(res, law), _v(res, "passive-best"), _v(res, "bound")
            # the bound is a locked seat when its travel rms is below 20 % of the 0 A seat's (the criterion
            # passive-best uses, docs/scenario.md): no suspension left to control
            lock = _v(res, "bound", "travel_rms") < LOCKED * _v(res, "passive", "travel_rms")
            worst_pb = max(worst_pb, aw / pb - 1)
            worst_b = max(worst_b, aw / b - 1)
            if lock:
                locked.append(case["name"])
            else:
                worst_free = max(worst_free, aw / b - 1)
            lines.append(f"      {case['name']:22s} {law} {aw:.3f}  "
                         f"passive-best {pb:.3f} ({100 * (aw / pb - 1):+.1f} %)  "
                         f"bound {b:.3f} ({100 * (aw / b - 1):+.1f} %; the bound {100 * (b / pb - 1):+.1f} % on "
                         f"passive-best, its travel {1e3 * _v(res, 'bound', 'travel_rms'):.2f} mm"
                         + (": a locked seat)" if lock else ")"))
        goal("floors: chain never worse than passive-best", worst_pb <= 0, f"worst case {100 * worst_pb:+.1f} %")
        goal("floors: chain within 10 % of the bound in every case", worst_b <= 0.10,
             f"worst case {100 * worst_b:+.1f} %")
        if locked and len(locked) < len(cases):
            goal(f"floors: chain within 10 % of the bound where the bound keeps the seat a suspension "
                 f"({len(cases) - len(locked)} of {len(cases)} cases)", worst_free <= 0.10,
                 f"worst case {100 * worst_free:+.1f} %; the bound locks the seat on {', '.join(locked)}")
    for study in (paper, floors, _load(a.results, "realistic")):
        if not study:
            continue
        for case in study["cases"]:
            res = case["results"]
            if "bound" not in res:
                continue
            b = res["bound"]["aw_operator"]
            beaten = [(n, res[n]["aw_operator"]["mean"]) for n in SEMI if n in res and
                      res[n]["aw_operator"]["mean"] < b["mean"] - 2 * math.hypot(b["sd"], res[n]["aw_operator"]["sd"])]
            goal(f"{case['name']}: no semi-active row beats the bound beyond noise", not beaten,
                 ", ".join(f"{n} {v:.3f} < {b['mean']:.3f}" for n, v in beaten) or f"bound {b['mean']:.3f}")
    design = a.results / "design" / "design.json"
    if design.is_file():
        d = json.loads(design.read_text())
        rec = d["recommended"]["design"]
        csv_rows = (a.results / "design" / "design.csv").read_text().splitlines()[1:]
        for line in csv_rows:
            f = line.split(",")
            if f[0] == rec and f[4].startswith("iso5007-1") and f[5] == d["law"]:
                goal(f"design: {d['law']} with the recommended damper ({rec}) >= 30 % below today's seat on "
                     f"{f[4]}", float(f[13]) <= -30.0, f"{float(f[13]):+.1f} %")
    print("\n".join(lines) if lines else "no results found: run python -m mrseat.tools.results first")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
