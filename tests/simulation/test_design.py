"""mrseat design: designs scaled from the study's damper and seat, the rows per design and case, the presets."""
import json
import subprocess
import sys

import pytest
from mrseat.design import Design, DesignError, design_study
from mrseat.models.bouc_wen import BoucWenParams
from mrseat.study import build


def test_design_scales_the_damper_and_the_spring():
    base = BoucWenParams.preset("table2")
    d = Design(0.1, 2.0, 0.7).damper(base)
    assert d.c0_poly[0] == pytest.approx(0.1 * base.c0_poly[0]) and d.alpha_poly[1] == pytest.approx(2 * base.alpha_poly[1])
    assert d.alpha_poly[2] == pytest.approx(2 * base.alpha_poly[2]) and d.k0 == base.k0
    from mrseat.models.seat import SeatParams

    assert Design(1, 1, 0.7).seat(SeatParams()).ks == pytest.approx(0.7 * 12350)


def test_design_study_writes_rows_and_the_recommendation(tmp_path):
    st = build({"scenario": {"preset": "iso5007-1", "duration": 2.0}}, "t", controllers=["fw-lqg"],
               references=False)
    s = design_study(st, off=(1.0, 0.25), spread=(1.0,), spring=(1.0,), law="fw-lqg", out=tmp_path, jobs=1)
    assert [d["design"] for d in s["designs"]] == ["off1-range1-spring1-friction1", "off0.25-range1-spring1-friction1"]
    rows = (tmp_path / "design.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * 3 and "aw vs passive-ref [1]" in rows[0]
    rec = json.loads((tmp_path / "recommended_damper.json").read_text())
    assert rec["format"] == "mrseat-damper/1" and BoucWenParams.preset(str(tmp_path / "recommended_damper.json"))
    assert (tmp_path / "design.png").is_file() and (tmp_path / "recommended_seat.json").is_file()
    # passive-ref's grid and its runs do not depend on the MR damper: the second design's are served by the memo
    assert s["runs"]["memoised"] >= 60 * 2 + 1 and s["passive_ref"]["off1-range1-spring1-friction1/iso5007-1"] == \
        s["passive_ref"]["off0.25-range1-spring1-friction1/iso5007-1"]
    r = s["recommended"]  # whether it beats passive-ref is said, and follows from its figures
    assert r["beats_passive_ref"] == (r["law_hits_within_passive_ref"] and r["aw_vs_passive_ref"]["fw-lqg"]["worst"] < 1)


def test_bad_scales_are_refused(tmp_path):
    st = build({}, "t", controllers=["fw-lqg"], references=False)
    with pytest.raises(DesignError, match="--off"):
        design_study(st, off=(-0.5,), spread=(1.0,), spring=(1.0,), law="fw-lqg", out=tmp_path)
    with pytest.raises(DesignError, match="--friction"):
        design_study(st, off=(1.0,), spread=(1.0,), spring=(1.0,), friction=(float("nan"),), law="fw-lqg", out=tmp_path)
    with pytest.raises(DesignError, match="re-tunes a comfort law"):
        design_study(st, off=(1.0,), spread=(1.0,), spring=(1.0,), law="passive", out=tmp_path, trials=3)
    r = subprocess.run([sys.executable, "-m", "mrseat", "design", "--spring", "x", "--out", str(tmp_path / "o")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "--spring takes comma-separated numbers" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_runs_of_the_same_physics_are_made_once_and_give_what_running_them_gives(tmp_path):
    """RunMemo: passive-ref on two damper files of equal values (two design folders) is run once; each plan's
    outcome equals that plan run alone without the memo, bit for bit."""
    from mrseat.scenario import Scenario
    from mrseat.simulate import CasePlan, RunMemo, run_plans
    from mrseat.workers import Workers

    files = []
    damper = BoucWenParams.preset(Scenario.from_preset("iso5007-2").damper)
    for k in (1, 2):  # the same damper in two folders, as two designs would write it
        p = tmp_path / f"d{k}" / "damper.json"
        p.parent.mkdir()
        p.write_text(json.dumps(damper.to_dict()))
        files.append(str(p))
    scs = [Scenario.from_preset("iso5007-2", duration=2.0, seeds=2, damper=f).validate() for f in files]
    rows = ["passive-ref", "passive"]

    def outcomes(memo, made):
        with Workers(1) as pool:
            submit = pool.submit

            def counting(fn, *args):
                made.append(args)
                return submit(fn, *args)

            pool.submit = counting
            return dict(run_plans([CasePlan(sc, rows, keep_history_seed=-1) for sc in scs], pool, memo=memo))

    memo, made, made_alone = RunMemo(), [], []
    shared = outcomes(memo, made)
    alone = outcomes(None, made_alone)
    assert len(made_alone) == 2 * len(made) and memo.served == len(made)
    for idx in (0, 1):
        assert json.dumps(shared[idx][0], sort_keys=True) == json.dumps(alone[idx][0], sort_keys=True)
        assert shared[idx][2]["passive-ref"]["tuning"] == alone[idx][2]["passive-ref"]["tuning"]
    # a different damper is a different run
    other = Scenario.from_preset("iso5007-2", duration=2.0, damper="table2").to_dict()
    k1 = memo.key((scs[0].to_dict(), made[0][0][1], 0, None))
    assert k1 == memo.key((scs[1].to_dict(), made[0][0][1], 0, None))
    assert k1 != memo.key((other, made[0][0][1], 0, None)) and memo.key((other, made[0][0][1], 0, True)) is None
