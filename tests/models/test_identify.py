"""Bouc-Wen identification (mrseat.identify, `mrseat identify`): synthetic recovery and bad input."""
import json
import subprocess
import sys

import numpy as np
import pytest
from mrseat import identify as idf
from mrseat.models.bouc_wen import BoucWenParams, simulate_force

LEVELS = (0.0, 0.3, 0.6, 0.9, 1.2, 1.5)


def _synthetic(p, levels=LEVELS, noise=0.01, fs=500.0, seed=1):
    """Table 2 model, two-tone displacement (10 mm at 1 Hz + 3 mm at 2.7 Hz), 1 % force noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(0, 4, 1 / fs)
    w1, w2 = 2 * np.pi * 1.0, 2 * np.pi * 2.7
    x = 10 * np.sin(w1 * t) + 3 * np.sin(w2 * t)
    v = 10 * w1 * np.cos(w1 * t) + 3 * w2 * np.cos(w2 * t)
    out = []
    for i in levels:
        f = simulate_force(p, x, v, i)[0]
        out.append(idf.Test(f"I{i}", x, v, i, f + noise * np.std(f) * rng.standard_normal(len(f)), fs))
    return out


def test_recovers_table2_from_noisy_synthetic_data():
    """Stated tolerances: alpha(I) at every level within 2 %, c0(I) within 5 % (c0 v is ~3 % of the force);
    gamma 1 %; k0 5 %; x0 0.5 mm;
    beta 0.02 absolute (it is 0.007 beside gamma = 2.72 and barely shapes the loop); NRMSE < 1 %."""
    p = BoucWenParams.preset("table2")
    r = idf.identify(_synthetic(p))
    q = r.params
    for i in LEVELS:
        assert q.c0(i) == pytest.approx(p.c0(i), rel=0.05)
        assert q.alpha(i) == pytest.approx(p.alpha(i), rel=0.02)
    assert q.gamma == pytest.approx(p.gamma, rel=0.01)
    assert q.k0 == pytest.approx(p.k0, rel=0.05)
    assert abs(q.x0 - p.x0) < 0.5 and abs(q.beta - p.beta) < 0.02
    assert all(x["nrmse_range"] < 0.01 and x["r2"] > 0.999 for x in r.quality)
    assert all(abs(x["nrmse"] - (1 - x["r2"]) ** 0.5) < 1e-9 for x in r.quality)  # rms-based: sqrt(1 - R^2)


def test_joint_mode_fits_at_least_as_well():
    p = BoucWenParams.preset("table2")
    tests = _synthetic(p, levels=(0.0, 0.75, 1.5))
    lv, jt = idf.identify(tests), idf.identify(tests, mode="joint")
    assert sum(x["nrmse_range"] for x in jt.quality) <= sum(x["nrmse_range"] for x in lv.quality) * 1.001
    assert jt.params.alpha(1.5) == pytest.approx(p.alpha(1.5), rel=0.02)


def _write_csv(path, tests, cols=("t", "x", "v", "current", "force")):
    t0 = 0.0
    lines = [",".join(cols)]
    for t in tests:
        for k in range(len(t.x)):
            lines.append(f"{t0 + k / t.fs:.6f},{t.x[k]:.6f},{t.v[k]:.6f},{t.current:.4f},{t.force[k]:.4f}")
        t0 += len(t.x) / t.fs
    path.write_text("\n".join(lines) + "\n")


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "mrseat", "identify", *map(str, args)], capture_output=True, text=True)


def test_cli_writes_a_preset_the_plant_reads(tmp_path):
    p = BoucWenParams.preset("table2")
    data = tmp_path / "rig.csv"
    _write_csv(data, _synthetic(p, levels=(0.0, 0.75, 1.5)))
    r = _cli(data, "-o", tmp_path / "out")
    assert r.returncode == 0, r.stderr
    assert "NRMSE" in r.stdout and "rig#3" in r.stdout
    q = BoucWenParams.preset(tmp_path / "out" / "damper.json")
    assert q.alpha(1.5) == pytest.approx(p.alpha(1.5), rel=0.03)
    fit = json.loads((tmp_path / "out" / "fit.json").read_text())
    assert len(fit["levels"]) == 3 and (tmp_path / "out" / "fig4.png").stat().st_size > 10_000
    s = subprocess.run([sys.executable, "-m", "mrseat", "simulate", "--damper", str(tmp_path / "out" / "damper.json"),
                        "--duration", "1", "--controllers", "passive", "--out", str(tmp_path / "sim")],
                       capture_output=True, text=True)
    assert s.returncode == 0, s.stderr
    d = subprocess.run([sys.executable, "-m", "mrseat", "firmware", "design", "--damper",
                        str(tmp_path / "out" / "damper.json")], capture_output=True, text=True)
    assert d.returncode == 0 and "damper.c0_v" in d.stdout, d.stderr  # the firmware's limiter/inverse coefficients


@pytest.mark.parametrize("content, message", [
    ("t,x,v,force\n0,1,2,3\n", "no column 'current'"),
    ("t,x,v,current,force\n" + "".join(f"{k / 500},1,2,0.5,3\n" for k in range(300)) + "0.7,1,two,0.5,3\n",
     ":302: non-numeric or short row"),
    ("t,x,v,current,force\n" + "".join(f"{k / 500},1,2,0.5,3\n" for k in range(50)), "only 50 samples"),
    ("t,x,v,current,force\n" + "".join(f"{k / 500},{np.sin(k / 20)},1,0.5,{k}\n" for k in range(400)),
     "need at least 3 current levels"),
])
def test_bad_csv_gives_one_clear_error(tmp_path, content, message):
    f = tmp_path / "bad.csv"
    f.write_text(content)
    r = _cli(f, "-o", tmp_path / "out")
    assert r.returncode == 2 and message in r.stderr and "Traceback" not in r.stderr, r.stderr


def test_missing_file_is_an_error(tmp_path):
    r = _cli(tmp_path / "none.csv", "-o", tmp_path / "out")
    assert r.returncode == 2 and "cannot read" in r.stderr


def test_unwritable_output_fails_before_the_fit(tmp_path):
    (tmp_path / "file").write_text("x")
    r = _cli(tmp_path / "none.csv", "-o", tmp_path / "file" / "out")
    assert r.returncode == 2 and "cannot create the output folder" in r.stderr


# -- records with a varying command (driven mode) -------------------------------------------------

from pathlib import Path  # noqa: E402

from mrseat.models import spencer  # noqa: E402
from mrseat.models.damper_recursions import bouc_wen_force  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
DYKE = REPO.parent / "shared" / "data" / "dyke-mr-damper" / "ranran_50.csv"


def _multisine(fs, dur, parts):
    t = np.arange(0, dur, 1 / fs)
    x, v = np.zeros_like(t), np.zeros_like(t)
    for f, a, ph in parts:
        x += a * np.sin(2 * np.pi * f * t + ph)
        v += a * 2 * np.pi * f * np.cos(2 * np.pi * f * t + ph)
    return x, v


def _switched(rng, n, levels, hold):
    return np.repeat(rng.choice(levels, size=n // hold + 1), hold)[:n]


def test_compiled_recursion_equals_the_plant_model():
    p = BoucWenParams.preset("table2")
    x, v = _multisine(1000.0, 2.0, ((1.0, 8, 0.0), (3.3, 2, 1.0)))
    ref = simulate_force(p, x, v, 0.8)[0]
    got = bouc_wen_force(x, v, np.full_like(x, 0.8), 1e-3, 0.0, np.array(p.c0_poly), np.array(p.alpha_poly), p.k0,
                         p.x0, p.beta, p.gamma, p.A)
    assert np.max(np.abs(got - ref)) < 1e-9


def test_driven_bouc_wen_recovers_the_lag_and_the_current_dependence():
    """Table 2 with a 5 ms driver lag, a switched command and 1 % noise. Tolerances: tau 2 %; alpha(u) 1 %
    and c0(u) 3 % at 0, 0.75, 1.5 A; gamma 1 %; k0 2 %; NRMSE on the held-out part < 0.5 %."""
    rng = np.random.default_rng(3)
    x, v = _multisine(2000.0, 10.0, ((0.7, 8, 0.1), (1.9, 3, 1.0), (4.3, 1.5, 2.0), (9.1, 0.6, 0.5)))
    cmd = _switched(rng, len(x), [0.0, 0.5, 1.0, 1.5], 200)
    p = BoucWenParams.preset("table2").with_(tau=0.005)
    rec = idf.Record("synthetic", x, v, cmd, np.zeros_like(x), 2000.0)
    f = idf.simulate_driven(p, rec)
    rec.force = f + 0.01 * np.std(f) * rng.standard_normal(len(f))
    r = idf.fit_bouc_wen_driven(rec)
    q = r.params
    assert q.tau == pytest.approx(0.005, rel=0.02)
    for u in (0.0, 0.75, 1.5):
        assert q.alpha(u) == pytest.approx(p.alpha(u), rel=0.01)
        assert q.c0(u) == pytest.approx(p.c0(u), rel=0.03)
    assert q.gamma == pytest.approx(p.gamma, rel=0.01) and q.k0 == pytest.approx(p.k0, rel=0.02)
    assert r.check["nrmse_range"] < 0.005


def test_spencer_fit_recovers_its_model_from_a_perturbed_start():
    """Spencer et al. 1997's values, a switched 0 / 2.25 V command, 1 % noise; the start is off by
    +-20 % in every fitted parameter. Tolerances: eta 2 %, alpha_a, alpha_b, c0a, c1a 5 %; NRMSE < 0.5 %
    on the held-out part (k1 and x0 trade off along the force offset -k1 x0 and are not checked)."""
    rng = np.random.default_rng(4)
    x, v = _multisine(3000.0, 3.0, ((1.1, 3, 0.1), (3.7, 1.5, 1.0), (8.3, 0.7, 2.0)))
    cmd = _switched(rng, len(x), [0.0, 2.25], 150)
    p = spencer.SPENCER_1997
    f = spencer.simulate(p, x, v, cmd, 3000.0)
    rec = idf.Record("synthetic", x, v, cmd, f + 0.01 * np.std(f) * rng.standard_normal(len(f)), 3000.0)
    w = p.vector() * np.where(np.arange(14) % 2 == 0, 1.2, 0.8)
    w[11], w[12] = p.A, p.n
    r = idf.fit_spencer(rec, start=spencer.SpencerParams.from_vector(w))
    q = r.params
    assert q.eta == pytest.approx(p.eta, rel=0.02)
    for k in ("alpha_a", "alpha_b", "c0a", "c1a"):
        assert getattr(q, k) == pytest.approx(getattr(p, k), rel=0.05), k
    assert r.check["nrmse_range"] < 0.005 < r.start["check"]["nrmse_range"]


def test_cli_driven_mode(tmp_path):
    rng = np.random.default_rng(5)
    x, v = _multisine(1000.0, 4.0, ((0.9, 6, 0.0), (2.7, 2, 1.0)))
    cmd = _switched(rng, len(x), [0.0, 1.0], 100)
    p = BoucWenParams.preset("table2").with_(tau=0.01)
    f = idf.simulate_driven(p, idf.Record("s", x, v, cmd, x, 1000.0))
    data = tmp_path / "rig.csv"
    data.write_text("time,D,V,Y,F\n" + "".join(f"{k / 1000:.4f},{x[k] / 10:.6f},{v[k] / 10:.6f},{cmd[k]:.3f},{f[k]:.3f}\n"
                                             for k in range(len(x))))
    r = _cli(data, "--mode", "driven", "--x-col", "D", "--x-scale", "10", "--v-col", "V", "--v-scale", "10",
             "--i-col", "Y", "--f-col", "F", "--t-col", "time", "-o", tmp_path / "out")
    assert r.returncode == 0, r.stderr
    assert "better on the held-out part" in r.stdout
    for name in ("damper.json", "spencer.json", "fit.json", "fig4.png"):
        assert (tmp_path / "out" / name).is_file()
    q = BoucWenParams.preset(tmp_path / "out" / "damper.json")
    assert q.tau == pytest.approx(0.01, rel=0.05)
    r = _cli(data, data, "--mode", "driven", "--i-col", "Y")
    assert r.returncode == 2 and "one record" in r.stderr
    r = _cli(data, "--mode", "driven", "--stride", "0", "--x-col", "D", "--v-col", "V", "--i-col", "Y", "--f-col", "F",
             "--t-col", "time")
    assert r.returncode == 2 and "stride" in r.stderr


@pytest.mark.slow
@pytest.mark.skipif(not DYKE.is_file(), reason="the shared Dyke data set is not beside this checkout")
def test_dyke_record_both_models(tmp_path):
    """The real voltage-driven record: both models fit it to R^2 > 0.95 on the held-out 30 %."""
    r = _cli(DYKE, "--mode", "driven", "--x-col", "D", "--x-scale", "10", "--v-col", "V", "--v-scale", "10",
             "--i-col", "Y", "--f-col", "F", "-o", tmp_path / "dyke")
    assert r.returncode == 0, r.stderr
    fit = json.loads((tmp_path / "dyke" / "fit.json").read_text())
    assert fit["fs"] == pytest.approx(3004.8) and fit["samples"] == 74068
    for m in ("bouc-wen", "spencer"):
        assert fit["models"][m]["check"]["r2"] > 0.95, m
    assert fit["better_on_check"] in ("bouc-wen", "spencer")


def _record(path, f, fs=1000.0):
    t = np.arange(len(f)) / fs
    x = 5 * np.sin(2 * np.pi * 2 * t)
    v = np.gradient(x, t)
    with open(path, "w") as fh:
        fh.write("t,x,v,current,force\n")
        for row in zip(t, x, v, np.full(len(t), 0.5), f):
            fh.write(",".join(f"{q:.6g}" for q in row) + "\n")


def test_screen_names_clipped_stuck_and_jumping_samples():
    from mrseat.records import screen

    fs = 1000.0
    t = np.arange(4000) / fs
    f = 500 * np.sin(2 * np.pi * 3 * t)
    f[3500:] = f.max() + 50  # the amplifier at its limit for the last 0.5 s
    f[1000:1020] = f[1000]  # a stuck reading
    f[2000] += 5000  # a glitch
    kinds = {(x.kind, x.first) for x in screen(f, fs, "force")}
    assert ("clipped", 3500) in kinds and ("stuck", 1000) in kinds and any(k == "jump" for k, _ in kinds)
    assert screen(500 * np.sin(2 * np.pi * 3 * t), fs, "force") == []  # a clean record: nothing


def test_identify_warns_refuses_with_strict_and_fits_a_window(tmp_path):
    fs = 1000.0
    t = np.arange(3000) / fs
    f = 400 * np.tanh(np.cos(2 * np.pi * 2 * t) * 3) + 20 * np.sin(2 * np.pi * 2 * t)
    f[2500:] = 1000.0  # saturated tail
    path = tmp_path / "rec.csv"
    _record(path, f, fs)
    r = _cli(path, "--strict", "-o", tmp_path / "o1")
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and "force: 500 clipped sample(s) from t = 2.5 s" in lines[0]
    assert "--window" in lines[0]
    r = _cli(path, "--window", "0:2.4", "--strict", "--mode", "levels", "-o", tmp_path / "o2")
    assert "clipped" not in r.stderr  # the window leaves the tail out
    r = _cli(path, "--window", "5:6", "-o", tmp_path / "o3")
    assert r.returncode == 2 and "holds no samples" in r.stderr
    r = _cli(path, "--window", "2:1", "-o", tmp_path / "o4")
    assert r.returncode == 2 and "need 0 <= T0 < T1" in r.stderr


def test_a_voltage_driven_fit_is_labelled_and_refused_as_a_damper(tmp_path):
    """A fit against the driver's voltage writes a preset in V, which the plant (a current in A) refuses."""
    from mrseat import identify as idf
    from mrseat.presets import PresetError

    n = 400
    rec = idf.Record("r", np.zeros(n), np.zeros(n), np.full(n, 2.0), np.zeros(n), 1000.0)
    q = {"nrmse": 0.1, "r2": 0.99, "nrmse_range": 0.02, "rmse_N": 1.0}
    fit = idf.DrivenFit("bouc-wen", BoucWenParams.preset("table2"), q, q, 0.1, 1, np.zeros(n))
    idf.write_driven(rec, [fit], tmp_path, "test", command_unit="V")
    d = json.loads((tmp_path / "damper.json").read_text())
    assert d["command"] == "voltage" and d["driver"]["current_max"]["unit"] == "V" and d["units"]["current"] == "V"
    with pytest.raises(PresetError, match="driver's voltage"):
        BoucWenParams.preset(tmp_path / "damper.json")
    idf.write_driven(rec, [fit], tmp_path / "a", "test", command_unit="A")
    assert BoucWenParams.preset(tmp_path / "a" / "damper.json").current_max == BoucWenParams.preset("table2").current_max


def _driven_csv(path, p, fs=1000.0, seed=6):
    """A current-driven record of the Bouc-Wen preset ``p`` (switched 0 / 1 A, two-tone motion), no noise."""
    rng = np.random.default_rng(seed)
    x, v = _multisine(fs, 3.0, ((0.9, 6, 0.0), (2.7, 2, 1.0)))
    cmd = _switched(rng, len(x), [0.0, 1.0], 100)
    f = idf.simulate_driven(p, idf.Record("s", x, v, cmd, x, fs))
    path.write_text("t,x,v,current,force\n" + "".join(f"{k / fs:.4f},{x[k]:.6f},{v[k]:.6f},{cmd[k]:.3f},{f[k]:.4f}\n"
                                                      for k in range(len(x))))
    return f


def test_evaluate_scores_presets_on_a_record_without_fitting(tmp_path):
    """The record's own model scores R^2 = 1 (to the CSV's rounding); a 30 % softer damper scores worse;
    the plot, the CSV (measured and each model's force) and the scores are written."""
    p = BoucWenParams.preset("table2").with_(tau=0.005)
    data = tmp_path / "rig.csv"
    _driven_csv(data, p)
    own = tmp_path / "own.json"
    own.write_text(json.dumps(p.to_dict()))
    soft = tmp_path / "soft.json"
    soft.write_text(json.dumps(p.with_(alpha_poly=tuple(0.7 * a for a in p.alpha_poly), name="soft").to_dict()))
    r = _cli("evaluate", own, soft, data, "-o", tmp_path / "ev")
    assert r.returncode == 0, r.stderr
    rep = json.loads((tmp_path / "ev" / "evaluate.json").read_text())
    q = {e["name"]: e for e in rep["presets"]}
    assert q["table2"]["r2"] > 0.99999 and q["table2"]["nrmse"] < 1e-3
    assert q["soft"]["nrmse"] > 0.05 and q["soft"]["r2"] < q["table2"]["r2"]
    head = (tmp_path / "ev" / "evaluate.csv").read_text().splitlines()[0]
    assert head == "t [s],x [mm],v [mm/s],command [A],force measured [N],force table2 [N],force soft [N]"
    assert (tmp_path / "ev" / "evaluate.png").stat().st_size > 20_000
    assert "soft" in r.stdout and "NRMSE/range" in r.stdout


def test_evaluate_refuses_bad_presets_and_keeps_what_was_written(tmp_path):
    data = tmp_path / "rig.csv"
    _driven_csv(data, BoucWenParams.preset("table2").with_(tau=0.005))
    out = tmp_path / "ev"
    r = _cli("evaluate", "table2", data, "-o", out)
    assert r.returncode == 0, r.stderr
    before = {f.name: f.read_bytes() for f in out.iterdir()}
    for args, message in ((("spencer-1997", data), "identified against the driver's voltage (V), but the record's "
                                                   "command is a coil current (A)"),
                          (("table2", "nosuch", data), "unknown damper preset 'nosuch'"),
                          (("table2",), "one or more presets and then one record"),
                          (("table2", tmp_path / "none.csv"), "cannot read")):
        r = _cli("evaluate", *args, "-o", out)
        errors = [ln for ln in r.stderr.splitlines() if not ln.startswith("mrseat identify: warning:")]
        assert r.returncode == 2 and len(errors) == 1 and message in errors[0], r.stderr
        assert {f.name: f.read_bytes() for f in out.iterdir()} == before


def test_spencer_presets_load_with_their_command_unit(tmp_path):
    """The shipped published values load by name; a written preset reads back equal, with its command unit
    (a fit on a current record says A); an incomplete file is one clear error."""
    from mrseat.presets import PresetError

    p, unit = spencer.load("1997")
    assert p == spencer.SPENCER_1997 and unit == "V" and p.c1a == pytest.approx(28.3)
    for u in ("V", "A"):
        f = tmp_path / f"s{u}.json"
        f.write_text(json.dumps(p.to_dict(u)))
        assert spencer.load(f) == (p, u)
        assert json.loads(f.read_text())["parameters"]["alpha_b"]["unit"] == f"N/(mm {u})"
        assert idf.load_model(f)[0:3] == ("spencer", p, u)
    d = p.to_dict()
    del d["parameters"]["eta"]
    (tmp_path / "bad.json").write_text(json.dumps(d))
    with pytest.raises(PresetError, match="missing parameter 'eta'"):
        spencer.load(tmp_path / "bad.json")
    assert idf.load_model("spencer-1997")[0:3] == ("spencer", p, "V")
    assert idf.load_model("table2")[0] == "bouc-wen"


def test_two_presets_of_one_name_get_distinct_columns_and_legends():
    from types import SimpleNamespace as NS

    from mrseat.identify import unique_labels

    ev = [NS(name="identified", preset="a/damper.json"), NS(name="identified", preset="b/other.json"),
          NS(name="table2", preset="table2"), NS(name="identified", preset="c/damper.json")]
    labs = unique_labels(ev)
    assert len(set(labs)) == 4 and labs[2] == "table2" and labs[1] == "identified (other.json)"


def test_evaluate_has_its_own_help():
    """`identify evaluate --help` prints the evaluation's usage and options, not the fit's."""
    e = _cli("evaluate", "--help")
    assert e.returncode == 0 and "usage: mrseat identify evaluate" in e.stdout and "PRESET" in e.stdout
    assert "--mode" not in e.stdout and "--A " not in e.stdout
    f = _cli("--help")
    assert f.returncode == 0 and "--mode" in f.stdout and "usage: mrseat identify [-h]" in f.stdout


def test_spencer_says_when_it_stops_at_its_evaluation_cap(tmp_path):
    """A Spencer fit cut short by its evaluation cap is marked so, and fit.json says it; an ended search
    says converged."""
    rng = np.random.default_rng(5)
    x, v = _multisine(1000.0, 2.0, ((0.9, 6, 0.0), (2.7, 2, 1.0)))
    cmd = _switched(rng, len(x), [0.0, 1.0], 100)
    p = BoucWenParams.preset("table2").with_(tau=0.01)
    rec = idf.Record("s", x, v, cmd, idf.simulate_driven(p, idf.Record("s", x, v, cmd, x, 1000.0)), 1000.0)
    ft = idf.fit_spencer(rec, max_nfev=1)
    assert ft.capped and ft.nfev <= 2
    idf.write_driven(rec, [ft], tmp_path, "s.csv")
    assert json.loads((tmp_path / "fit.json").read_text())["models"]["spencer"]["stopped"] == "at the evaluation cap"


def test_a_driver_lag_beyond_what_a_coil_takes_is_warned_of():
    """52 ms (the audit's stepped record) is warned of; 10 ms is not."""
    p = BoucWenParams.preset("table2")
    assert idf.lag_warning(p.with_(tau=0.010)) is None
    w = idf.lag_warning(p.with_(tau=0.052))
    assert w and "52 ms" in w and "command column" in w


def test_parameters_pinned_at_a_bound_are_flagged_and_the_bounds_can_be_set(tmp_path):
    """A damper whose x0 lies beyond Table 1's box leaves the fit on that bound: flagged per level, with
    standard errors in fit.json; --bound x0=0:20 widens the box and the flag goes; a bad bound is one line."""
    p = BoucWenParams.preset("table2").with_(x0=8.0)
    tests = _synthetic(p, levels=(0.0, 0.75, 1.5))
    r = idf.identify(tests)
    assert all("x0" in lf.at_bound for lf in r.levels)
    assert all(lf.stderr["alpha"] > 0 for lf in r.levels)
    wide = idf.identify(tests, bounds={"x0": (0.0, 20.0)})
    assert not any("x0" in lf.at_bound for lf in wide.levels) and abs(wide.params.x0 - 8.0) < 0.5
    _write_csv(tmp_path / "rig.csv", tests)
    c = _cli(tmp_path / "rig.csv", "-o", tmp_path / "out")
    assert c.returncode == 0 and "x0 = 5 (bounds 0:5) left on the search box's bound" in c.stderr
    lv = json.loads((tmp_path / "out" / "fit.json").read_text())["levels"][0]
    assert "x0" in lv["at_bound"] and set(lv["stderr"]) == set(idf.LEVEL_PARAMS)
    for bad, msg in (("x0=5:1", "LO < HI"), ("zeta=0:1", "no bound for 'zeta'"), ("x0=a:b", "NAME=LO:HI")):
        e = _cli(tmp_path / "rig.csv", "--bound", bad, "-o", tmp_path / "bad")
        assert e.returncode == 2 and msg in e.stderr and "Traceback" not in e.stderr, e.stderr


def test_a_window_is_screened_on_the_whole_records_scale(tmp_path):
    """A window that holds a quiet stretch and the start of the motion raises no "jump" alarm that the whole
    record's screen does not (the robust scale is the record's); a finding is told in the record's time."""
    from mrseat.records import read_columns

    fs = 1000.0
    t = np.arange(0, 10.0, 1 / fs)
    x = np.where(t < 2.0, 1e-4 * np.sin(2 * np.pi * 50 * t), 2.0 * np.sin(2 * np.pi * 1.0 * (t - 2.0)))
    x[7000:7010] = x[7000]  # stuck at 7 s
    p = tmp_path / "r.csv"
    p.write_text("t,x\n" + "".join(f"{a:.4f},{b:.7f}\n" for a, b in zip(t, x)))
    import warnings as w

    with w.catch_warnings(record=True) as got:
        w.simplefilter("always")
        read_columns(p, ["x"], window=(0.0, 2.1), screen_cols=["x"])
    assert not [g for g in got if "jump" in str(g.message)], [str(g.message) for g in got]
    with w.catch_warnings(record=True) as got:
        w.simplefilter("always")
        read_columns(p, ["x"], window=(5.0, 9.0), screen_cols=["x"])
    msgs = [str(g.message) for g in got]
    assert any("stuck" in m and "t = 7 s" in m for m in msgs), msgs
