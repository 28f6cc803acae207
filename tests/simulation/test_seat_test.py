"""`mrseat seat-test` (mrseat.seat_test): the simulated ISO 5007 test, its report and its bad input."""
import hashlib
import json
import subprocess
import sys
from importlib import resources

import numpy as np
import pytest
from mrseat import seat_test as st


def test_fundamental_ratio_is_the_amplitude_ratio_at_the_frequency():
    fs, f = 1000.0, 2.0
    t = np.arange(int(4 * fs / f)) / fs  # four whole periods
    inp = np.sin(2 * np.pi * f * t)
    out = 1.7 * np.sin(2 * np.pi * f * t + 0.6) + 0.4 * np.sin(2 * np.pi * 3 * f * t)  # a harmonic does not count
    assert st.fundamental_ratio(out, inp, fs, f) == pytest.approx(1.7, rel=1e-9)


def test_a_passive_seat_shows_its_resonance_and_the_controller_damps_it():
    """The Table 4 seat at 0 A amplifies a 20 mm sine near its seat mode (about 2 Hz with the heavy operator);
    the shipped chain keeps the transmissibility near 1 there."""
    spec = st.SeatTestSpec(controller="fw-lqg", damper="table2", seat="table4", person="seat",
                           freqs=(0.7, 1.8, 2.0, 2.2, 4.0), periods=6)
    d = st.damping_test(spec, ["fw-lqg", "passive"])
    p, c = d["passive"], d["fw-lqg"]
    assert 1.7 <= p["f_res"] <= 2.3 and p["t_res"] > 1.8 and not p["no_peak"]
    assert c["t_res"] < 0.7 * p["t_res"]
    assert p["transmissibility"][0] == pytest.approx(1.0, abs=0.05)  # well below the mode: moves with the floor
    assert p["transmissibility"][-1] < 0.6  # well above it: isolates


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "mrseat", "seat-test", *map(str, args)], capture_output=True, text=True)


def test_cli_writes_one_report_with_figures_and_judges_only_given_limits(tmp_path):
    out = tmp_path / "st"
    r = _cli("--class", "2", "--runs", "2", "--duration", "4", "--freqs", "1,2,3", "--seat-limit", "1.2",
             "--jobs", "1", "-o", out)
    assert r.returncode == 0, r.stderr
    for name in ("report.md", "results.json", "seat_test.csv", "input_psd.png", "seat_factor.png",
                 "transmissibility.png"):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    rep = (out / "report.md").read_text()
    assert "# ISO 5007 seat test (simulated): `fw-sky-adapt` on damper `mr`, seat `mr`" in rep
    assert "SEAT ≤ 1.2" in rep and ("| pass |" in rep or "| FAIL |" in rep)
    assert "no limit given (--transmissibility-limit)" in rep  # not given: reported, not judged
    assert "acceptance limits are not applied unless given" in rep and "](seat_factor.png)" in rep
    res = json.loads((out / "results.json").read_text())
    rows = {(x["class"], x["operator"], x["row"]) for x in res["random"]}
    assert rows == {(2, op, row) for op in ("light", "heavy") for row in ("fw-sky-adapt", "passive", "passive-ref")}
    sf = [x["seat_factor"] for x in res["random"]]
    assert all(len(x["values"]) == 2 and np.isfinite(x["mean"]) and x["mean"] > 0 for x in sf)
    head = (out / "seat_test.csv").read_text().splitlines()[0]
    assert head == "test,class,operator,mass [kg],controller,metric,unit,mean,sd,runs"
    # the damper by name, file and hash; its current range and forces
    d = res["damper"]
    shipped = resources.files("mrseat") / "data" / "damper_mr.json"
    assert d["name"] == "mr" and d["sha256"] == hashlib.sha256(shipped.read_bytes()).hexdigest()
    assert d["current_range_A"][1] > 0 and all(r["force_Imax_N"] > r["force_0A_N"] for r in d["stroke_velocity_forces"])
    assert d["sha256"][:16] in rep
    # the input against the class target: close for the synthesised floor (a random-phase synthesis of the PSD)
    inp = res["inputs"]["2"]
    assert abs(inp["aw_achieved"] / inp["aw_target"] - 1) < 0.1 and "## 0. Input check" in rep
    assert len(inp["f"]) == len(inp["psd"]) == len(inp["target"]) > 10


def test_the_damping_test_is_refined_around_the_peak():
    assert st.refined([1.0, 2.0, 3.0], [0.5, 2.0, 0.7], points=3) == [1.3161, 1.7321, 2.2795]  # geometric between 1 and 3 Hz
    assert st.refined([1.0, 2.0, 3.0], [2.5, 2.0, 0.7]) == []  # at the edge: the resonance may lie outside


@pytest.mark.parametrize("args, message", [
    (("--class", "4"), "argument --class: 4 is outside 1..3"),
    (("--controller", "nosuch"), "nosuch"),
    (("--damper", "nosuch"), "unknown damper preset 'nosuch'"),
    (("--freqs", "1,x"), "--freqs takes comma-separated frequencies"),
    (("--freqs", "0.01"), "frequencies must be in [0.1, 20] Hz"),
    (("--amplitude", "0"), "argument --amplitude"),
])
def test_bad_input_is_one_line_and_keeps_the_last_report(tmp_path, args, message):
    out = tmp_path / "st"
    out.mkdir()
    (out / "report.md").write_text("the last report")
    r = _cli(*args, "-o", out)
    assert r.returncode == 2 and message in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert (out / "report.md").read_text() == "the last report"
