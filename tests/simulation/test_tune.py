"""mrseat tune: a Pareto front and a law preset from a small study, resumable, on a local Dask cluster."""
import subprocess
import sys

import pytest
from conftest import need

need(modules=["optuna", "distributed"])

from mrseat.controllers import law_preset, make  # noqa: E402
from mrseat.study import build  # noqa: E402
from mrseat.tune import TuneError, setup_from_study, tune  # noqa: E402

TINY = {"scenario": {"preset": "tractor", "duration": 2.0},
        "scenarios": {"track": {}, "bench": {"preset": "iso5007-1"}}}


def _study():
    return build(TINY, "tiny", controllers=["skyhook-lc"], references=False)


def test_tune_writes_front_and_preset_and_resumes(tmp_path):
    s = tune(_study(), "skyhook-lc", 4, tmp_path, workers=2, seeds=1, duration=2.0)
    assert s["trials_complete"] == 4 and s["tuning_seeds"] == [1000]
    for f in ("trials.csv", "front.csv", "front.png", "skyhook-lc.json", "tune.json"):
        assert (tmp_path / f).is_file(), f
    head = (tmp_path / "trials.csv").read_text().splitlines()[0]
    assert "c_sky [N s/m]" in head and "aw_ratio [1]" in head
    lp = law_preset(str(tmp_path / "skyhook-lc.json"))
    assert lp["law"] == "skyhook-lc" and set(lp["params"]) == {"c_sky", "f_corner", "play"}
    assert make("skyhook-lc", preset=str(tmp_path / "skyhook-lc.json")).law.gains["g_v"] == -lp["params"]["c_sky"]
    # the same command again with more trials resumes: the first four are kept
    s2 = tune(_study(), "skyhook-lc", 6, tmp_path, workers=1, seeds=1, duration=2.0)
    assert s2["trials_complete"] == 6 and s2["trials_run_now"] == 2
    # and proposes new parameter sets: the sampler does not start again from its seed
    rows = [r.split(",")[1:3] for r in (tmp_path / "trials.csv").read_text().splitlines()[1:]]
    assert len({tuple(r) for r in rows}) == 6, rows


def test_a_journal_of_another_tune_is_refused(tmp_path):
    tune(_study(), "skyhook-lc", 1, tmp_path, workers=1, seeds=1, duration=2.0)
    with pytest.raises(TuneError, match="holds another tune"):
        tune(_study(), "skyhook-lc", 2, tmp_path, workers=1, seeds=2, duration=2.0)


@pytest.mark.parametrize("kw, msg", [({"law": "pid"}, "no search space"), ({"seeds": 0}, "--seeds"),
                                     ({"objective": "rms"}, "objective"), ({"max_travel": -1.0}, "--max-travel")])
def test_bad_setups_are_refused(kw, msg):
    args = {"law": "skyhook-lc", **kw}
    with pytest.raises(TuneError, match=msg):
        setup_from_study(_study(), **args)


def test_cli_one_line_errors(tmp_path):
    cases = ((["warp"], "no search space"), (["lqg", "--trials", "0"], "--trials"),
             (["lqg", "--scheduler", "tcp://127.0.0.1:9", "--trials", "1", "--duration", "1"],
              "cannot reach the Dask scheduler"),
             (["lqg", "--scheduler", "garbage", "--trials", "1"], "--scheduler must be"),
             (["lqg", "--scheduler", "tcp://garbage", "--trials", "1"], "missing port"),
             (["lqg", "--scheduler", "nosuch://h:1", "--trials", "1"], "unknown address scheme"))
    # all at once: the unreachable scheduler is 10 s of Dask's connect timeout, waited beside the others
    procs = [(subprocess.Popen([sys.executable, "-m", "mrseat", "tune", *args, "--out", str(tmp_path / f"o{k}")],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True), msg, tmp_path / f"o{k}")
             for k, (args, msg) in enumerate(cases)]
    for p, msg, out in procs:
        _, err = p.communicate(timeout=120)
        assert p.returncode == 2, err
        lines = err.strip().splitlines()
        assert len(lines) == 1 and msg in lines[0] and "Traceback" not in err, err
        assert not (out / "trials.journal").exists()  # a refused tune leaves no journal


def test_the_goals_reference_scores_both_seats_a_user_would_pick():
    """reference "goals": a case's ratio is 1 exactly where the law is at 0.8 of passive-ref or at passive-best,
    whichever binds (and, for comfort, the seat surface and VDV at passive-ref's)."""
    from mrseat.tune import GOAL_RATIO, METRICS, _scores

    setup = setup_from_study(_study(), "skyhook-lc", seeds=1, objective="comfort-worst", reference="goals")
    ref = {k: 1.0 for k in METRICS} | {"best_aw_operator": 0.9}
    refs = {name: ref for name, _ in setup.cases}
    law = {k: 1.0 for k in METRICS}
    runs = {(name, s): dict(law, aw_operator=0.7, aw_surface=0.5, vdv_operator=0.5)
            for name, _ in setup.cases for s in setup.seeds}
    (o, _), _, _ = _scores(setup, runs, refs)
    assert o == pytest.approx(0.7 / GOAL_RATIO)  # 0.8 x passive-ref binds
    refs = {name: ref | {"best_aw_operator": 0.5} for name, _ in setup.cases}
    assert _scores(setup, runs, refs)[0][0] == pytest.approx(1.4)  # passive-best binds
    runs = {k: v | {"aw_surface": 1.6} for k, v in runs.items()}
    assert _scores(setup, runs, refs)[0][0] == pytest.approx(1.6)  # the seat surface binds
