"""The comfort goals, measured: reads the shipped studies' results and prints each goal beside its figure, met or
not (a benchmark, not a test: what is missed is printed as MISS with its figure).

    python -m tools.results            # first: runs the shipped studies into results/
    python tools/bench/bench_goals.py [--law fw-sky-adapt] [--results results]

The studies run the fixed-point chains over the CAN frames (``frames = true``), 3 seeds x 60 s.

Goals of issue 26 (the MR seat against the seat a user would pick instead):

- on every case of ``floors`` (ISO 5007 classes 1-3 and the three tractors, 55 and 98 kg, and the realistic
  default with 80 kg): the shipped chain's operator a_w <= 0.80 x ``passive-ref``'s (the mean over the cases
  <= 0.75 x), its seat-surface SEAT <= ``passive-ref``'s, no more end-stop hits;
- SEAT < 1.0 at the seat surface on every case, the operator's a_w below the floor's;
- never worse than ``passive-best`` (the same MR seat at its best constant current) on any case;
- within 10 % of the preview limit's a_w gain over passive (0 A) on the realistic default (``realistic``);
- and, of the paper preset (issue 16): ``fw-lqg`` <= -30 % a_w against passive 0 A, travel no worse.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path


def _load(root: Path, name: str):
    p = root / name / "results.json"
    return json.loads(p.read_text()) if p.is_file() else None


def _v(res, row, m="aw_operator"):
    return res[row][m]["mean"]


def _floor_goals(cases: list, law: str, goal, lines: list) -> None:
    """The floors study's goals for ``law`` over its ``cases`` (results.json's), a line per case in ``lines``
    and one ``goal(text, met, figure)`` per goal of issue 26."""
    ratios, worst = [], {}
    for case in cases:
        res, n = case["results"], case["name"]
        aw, ref, pb = _v(res, law), _v(res, "passive-ref"), _v(res, "passive-best")
        seat, seat_ref = _v(res, law, "seat_factor_surface"), _v(res, "passive-ref", "seat_factor_surface")
        hits, hits_ref = _v(res, law, "stop_hits"), _v(res, "passive-ref", "stop_hits")
        floor = _v(res, law, "aw_floor")
        ratios.append(aw / ref)
        for key, val in (("ratio", aw / ref), ("seat_vs_ref", seat / seat_ref), ("hits", hits - hits_ref),
                         ("seat", seat), ("vs_floor", aw / floor), ("vs_best", aw / pb)):
            if key not in worst or val > worst[key][0]:
                worst[key] = (val, n)
        lines.append(f"      {n:20s} {law} a_w {aw:.3f}  passive-ref {ref:.3f} (x {aw / ref:.2f})  "
                     f"SEAT {seat:.2f} vs {seat_ref:.2f}  hits {hits:.1f} vs {hits_ref:.1f}  "
                     f"floor {floor:.3f}  passive-best {pb:.3f}")
    k = len(cases)
    w = worst
    goal(f"floors: a_w <= 0.80 x passive-ref in every case ({k} cases)", w["ratio"][0] <= 0.80,
         f"worst x {w['ratio'][0]:.2f} ({w['ratio'][1]})")
    mean = sum(ratios) / k
    goal("floors: a_w mean over the cases <= 0.75 x passive-ref", mean <= 0.75, f"x {mean:.2f}")
    goal("floors: seat-surface SEAT <= passive-ref's in every case", w["seat_vs_ref"][0] <= 1.0,
         f"worst x {w['seat_vs_ref'][0]:.2f} ({w['seat_vs_ref'][1]})")
    goal("floors: no more end-stop hits than passive-ref", w["hits"][0] <= 0.0,
         f"worst {w['hits'][0]:+.1f} ({w['hits'][1]})")
    goal("floors: SEAT < 1.0 at the seat surface in every case", w["seat"][0] < 1.0,
         f"worst {w['seat'][0]:.2f} ({w['seat'][1]})")
    goal("floors: operator a_w below the floor's in every case", w["vs_floor"][0] < 1.0,
         f"worst x {w['vs_floor'][0]:.2f} of the floor ({w['vs_floor'][1]})")
    goal("floors: never worse than passive-best", w["vs_best"][0] <= 1.0,
         f"worst x {w['vs_best'][0]:.2f} ({w['vs_best'][1]})")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--law", default="fw-sky-adapt", help="the shipped chain's row [fw-sky-adapt]")
    ap.add_argument("--results", type=Path, default=Path("results"))
    a = ap.parse_args(argv)
    law = a.law
    lines = []

    def goal(text, ok, figure):
        lines.append(f"{'met ' if ok else 'MISS'}  {text}: {figure}")

    floors = _load(a.results, "floors")
    cases = [c for c in floors["cases"] if law in c["results"] and "passive-ref" in c["results"]] if floors else []
    if cases:
        _floor_goals(cases, law, goal, lines)
    realistic = _load(a.results, "realistic")
    if realistic:
        res = realistic["cases"][0]["results"]
        if law in res and "preview-limit" in res and "passive" in res:
            aw, p0, lim = _v(res, law), _v(res, "passive"), _v(res, "preview-limit")
            share = (p0 - aw) / (p0 - lim) if p0 > lim else float("nan")
            goal("realistic: within 10 % of the preview limit's a_w gain over passive", share >= 0.90,
                 f"{100 * share:.0f} % of it ({law} {aw:.3f}, limit {lim:.3f}, passive {p0:.3f} m/s^2)")
    paper = _load(a.results, "paper")
    if paper:
        res = paper["cases"][0]["results"]
        if "fw-lqg" in res:
            aw, p0 = _v(res, "fw-lqg"), _v(res, "passive")
            goal("paper: fw-lqg <= -30 % a_w vs passive 0 A", aw <= 0.7 * p0, f"{100 * (aw / p0 - 1):+.1f} %")
            t, t0 = _v(res, "fw-lqg", "travel_rms"), _v(res, "passive", "travel_rms")
            goal("paper: travel no worse than passive", t <= t0, f"{1e3 * t:.2f} vs {1e3 * t0:.2f} mm")
    print("\n".join(lines) if lines else "no results found: run python -m tools.results first")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
