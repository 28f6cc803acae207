"""Bouc-Wen identification (mrseat.identify, `mrseat identify`): synthetic recovery and bad input."""
import json
import subprocess
import sys

import numpy as np
import pytest

from mrseat import identify as idf
from mrseat.bouc_wen import BoucWenParams, simulate_force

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
    assert all(x["nrmse"] < 0.01 and x["r2"] > 0.999 for x in r.quality)


def test_joint_mode_fits_at_least_as_well():
    p = BoucWenParams.preset("table2")
    tests = _synthetic(p, levels=(0.0, 0.75, 1.5))
    lv, jt = idf.identify(tests), idf.identify(tests, mode="joint")
    assert sum(x["nrmse"] for x in jt.quality) <= sum(x["nrmse"] for x in lv.quality) * 1.001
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
    r = _cli(tmp_path / "none.csv")
    assert r.returncode == 2 and "cannot read" in r.stderr
