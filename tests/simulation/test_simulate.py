import json
import subprocess
import sys

import numpy as np
import pytest
from mrseat.controllers import make
from mrseat.scenario import Scenario, ScenarioError
from mrseat.simulate import compare, run_closed_loop

REQUIRED = ("a_rms_operator", "aw_operator", "vdv_operator", "a_rms_seat", "aw_seat", "seat_factor",
            "travel_rms", "travel_peak", "force_rms", "current_mean")


def test_deterministic_for_a_seed():
    sc = Scenario(duration=1.0).validate()
    a = run_closed_loop(sc, make("adrc"), seed=4)
    b = run_closed_loop(sc, make("adrc"), seed=4)
    for k in a:
        assert np.array_equal(a[k], b[k], equal_nan=True)


def test_delay_shifts_the_command():
    sc0 = Scenario.paper(duration=0.5, seeds=1).validate()
    sc1 = Scenario.paper(duration=0.5, delay=0.001).validate()
    assert sc1.delay_periods == 2
    h0 = run_closed_loop(sc0, make("passive-0.5"), 0)
    h1 = run_closed_loop(sc1, make("passive-0.5"), 0)
    assert h1["current"][0] == 0.0 and h1["current"][2] == 0.5 and h0["current"][0] == 0.5


def test_scenario_validation():
    with pytest.raises(ScenarioError, match="road class"):
        Scenario(road="Z").validate()
    with pytest.raises(ScenarioError, match="speed"):
        Scenario(speed=-1).validate()
    with pytest.raises(ScenarioError, match="400 Hz"):
        Scenario(fs=100).validate()


def test_compare_statistics_and_best_current():
    sc = Scenario(duration=2.0, seeds=2)
    res, hist, info = compare(sc, ["passive", "passive-best"], progress=False)
    for n in res:
        for m in REQUIRED:
            assert len(res[n][m]["values"]) == 2
            assert res[n][m]["mean"] == pytest.approx(np.mean(res[n][m]["values"]))
    t = info["passive-best"]["tuning"]
    assert 0.0 <= t["current"] <= 1.5 and res["passive-best"]["current_mean"]["mean"] == pytest.approx(t["current"])
    # tuned on seeds that are not reported
    assert not set(t["tuning_seeds"]) & set(sc.seed_list())
    chosen = next(r for r in t["sweep"] if r["current"] == t["current"])
    assert chosen["admissible"] and not chosen["locked"]
    assert all(chosen["aw_operator"] <= r["aw_operator"] for r in t["sweep"] if r["admissible"])
    assert set(hist) == {"passive", "passive-best"}


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "mrseat", *args], capture_output=True, text=True, cwd=cwd)


def test_cli_writes_schema(tmp_path):
    out = tmp_path / "res"
    r = _cli("simulate", "--preset", "paper", "--duration", "2", "--seeds", "2", "--controllers", "passive,pid,adrc",
             "--no-references", "--out", str(out), "--no-plots", "--jobs", "1")
    assert r.returncode == 0, r.stderr
    doc = json.loads((out / "results.json").read_text())
    assert doc["schema"] == "mrseat-results/2" and doc["mrseat_version"]
    case = doc["cases"][0]
    assert case["scenario"]["road"] == "C" and case["scenario"]["speed"] == 10.0 and case["scenario"]["preset"] == "paper"
    assert any("not a cab floor" in n for n in case["notes"]) and "not a cab floor" in r.stdout
    assert doc["study"]["command_line"]["preset"] == "paper"
    for c in ("passive", "pid", "adrc"):
        for m in REQUIRED:
            assert set(case["results"][c][m]) >= {"mean", "sd"}
    assert "vs passive" in r.stdout and "vs pid" in r.stdout
    header = (out / "timeseries.csv").read_text().splitlines()[0]
    assert header.startswith("t [s],z0 [m],a_floor [m/s^2],passive:a1 [m/s^2]")
    rows = (out / "summary.csv").read_text().splitlines()
    assert len(rows) == 4 and "aw_operator_mean [m/s^2]" in rows[0] and rows[1].startswith("paper,paper,iso8608")


@pytest.mark.parametrize("args, msg", [
    (["--road", "Q"], "unknown road class"),
    (["--speed", "-3"], "argument --speed: -3 m/s is below the range"),
    (["--controllers", "passive,warp-drive"], "unknown controller 'warp-drive'"),
    (["--speed", "fast"], "'fast' is not a number"),
    (["--mass", "0"], "argument --mass: 0 kg is below the range"),
])
def test_cli_bad_options(args, msg):
    r = _cli("simulate", *args)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and msg in lines[0], r.stderr
    assert "Traceback" not in r.stderr


def test_cli_unwritable_output(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    r = _cli("simulate", "--duration", "1", "--controllers", "passive", "--out", str(f / "sub"))
    assert r.returncode == 2 and "cannot write" in r.stderr


@pytest.mark.slow
def test_paper_scenario_ordering():
    """Table 5 ordering on the paper's scenario, the full chain with the analytic inverse.

    Operator acceleration: passive > PID > ADRC (tuned); travel: both below
    passive. (PID and tuned ADRC tie on travel over 3 x 60 s; see README.)
    """
    sc = Scenario.paper(duration=30.0, seeds=1, seed=0)
    res, _, _ = compare(sc, ["passive", "pid", "adrc-tuned"], progress=False, jobs=2)
    a = {n: res[n]["a_rms_operator"]["mean"] for n in res}
    assert a["passive"] > a["pid"] > a["adrc-tuned"]
    t = {n: res[n]["travel_rms"]["mean"] for n in res}
    assert t["pid"] < t["passive"] and t["adrc-tuned"] < t["passive"]


def test_ctrl_c_ends_simulate_within_seconds_and_keeps_the_last_results(tmp_path):
    """Ctrl-C in the middle of a case on two Dask workers: the workers are killed and the cluster closed (about
    2 s: the cluster's close), nothing of the run is written, the folder keeps the previous results, one line,
    exit 130."""
    import signal
    import time

    out = tmp_path / "res"
    out.mkdir()
    (out / "results.json").write_text("previous")
    p = subprocess.Popen([sys.executable, "-m", "mrseat", "simulate", "--controllers", "passive,skyhook,fw-lqg",
                          "--seeds", "4", "--duration", "600", "--jobs", "2", "--no-progress", "--out", str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(6)
    t = time.monotonic()
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=30)
    took = time.monotonic() - t
    # "within seconds", not a speed figure: about 2 s alone, more when the other tests load the machine
    assert took < 10.0 and p.returncode == 130, (took, p.returncode, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "interrupted" in lines[0] and "keeps what it had" in lines[0], repr(err)
    assert (out / "results.json").read_text() == "previous" and not list(out.glob(".partial-*"))


@pytest.mark.parametrize("delay", [3.5, 7.0])
def test_ctrl_c_at_a_terminal_stops_simulate_on_dask_with_one_line(tmp_path, delay):
    """Ctrl-C at a terminal goes to every process of the foreground group: while the cluster starts (3.5 s: the
    workers are being started) and while it runs (7 s), only this process takes it (the workers fork from a
    fork server that ignores SIGINT: no worker's traceback); one line, exit 130, the folder as it was."""
    import os
    import signal
    import time

    out = tmp_path / "res"
    out.mkdir()
    (out / "results.json").write_text("previous")
    p = subprocess.Popen([sys.executable, "-m", "mrseat", "simulate", "--controllers", "passive,fw-lqg",
                          "--seeds", "4", "--duration", "600", "--jobs", "2", "--no-progress", "--out", str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    time.sleep(delay)
    os.killpg(p.pid, signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, (p.returncode, err)
    assert (out / "results.json").read_text() == "previous" and not list(out.glob(".partial-*"))


def test_exports_name_controller_channel_and_unit_and_load_in_matlab_form(tmp_path):
    """timeseries.csv: a header of `CONTROLLER:channel [unit]` with the shared floor input; --mat: the same
    histories as MATLAB structs (scipy.io reads them back)."""
    import numpy as np
    from scipy.io import loadmat

    out = tmp_path / "o"
    r = _cli("simulate", "--controllers", "passive,fw-lqg", "--no-references", "--duration", "2", "--no-plots",
             "--jobs", "1", "--mat", "--out", str(out))
    assert r.returncode == 0, r.stderr
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["t [s]", "z0 [m]", "a_floor [m/s^2]"]
    assert "fw-lqg:current [A]" in header and "passive:force [N]" in header
    m = loadmat(out / "timeseries.mat", squeeze_me=True, struct_as_record=False)
    data = np.loadtxt(out / "timeseries.csv", delimiter=",", skiprows=1)
    assert np.allclose(m["fw_lqg"].current, data[:, header.index("fw-lqg:current [A]")], rtol=1e-6, atol=1e-9)
    assert m["units"].a1 == "m/s^2" and list(m["controllers"]) == ["passive", "fw-lqg"] and m["fs"] == 500.0


def test_plot_controllers_draws_only_the_rows_named_and_keeps_every_row_elsewhere(tmp_path, monkeypatch, capsys):
    from mrseat import report
    from mrseat.cli import main

    drawn = []
    monkeypatch.setattr(report, "write_plots", lambda folder, histories, fs, results=None, title="":
                        drawn.append((sorted(histories), sorted(results))) or [])
    out = tmp_path / "res"
    args = ["simulate", "--controllers", "passive,skyhook", "--no-references", "--duration", "2", "--seeds", "1",
            "--out", str(out), "--jobs", "1", "--no-progress"]
    assert main(args + ["--plot-controllers", "skyhook"]) == 0
    assert drawn == [(["skyhook"], ["skyhook"])]
    assert sorted(json.loads((out / "results.json").read_text())["cases"][0]["results"]) == ["passive", "skyhook"]
    before = (out / "results.json").read_text()
    for bad, why in ((["--plot-controllers", "lqg"], "--plot-controllers: lqg not among this run's rows"),
                     (["--plot-controllers", "skyhook", "--no-plots"], "no plots to choose rows for")):
        assert main(args + bad) == 2
        assert why in capsys.readouterr().err
        assert (out / "results.json").read_text() == before  # refused before anything ran
