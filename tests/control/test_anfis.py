"""ANFIS inverse: training, file format, Fig. 7 figures, compiled C tables."""
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from mrseat.anfis.model import ANFIS, ModelFileError, load, save
from mrseat.fw import binding
from mrseat.gen import anfis as anfis_gen
from mrseat.gen.contract import sync
from mrseat.models.bouc_wen import BoucWenParams
from mrseat.training import data, validate
from mrseat.training.train import train

REPO = Path(__file__).resolve().parents[2]
MODEL = REPO / "src" / "mrseat" / "data" / "anfis_paper.npz"
DP = BoucWenParams.preset()


def test_training_recovers_a_known_anfis():
    rng = np.random.default_rng(0)
    U = rng.uniform(-1, 1, (3000, 3))
    truth = ANFIS.grid(U, 2, 100.0)
    truth.theta = rng.normal(0, 1, truth.theta.shape)
    truth.centers = [c + rng.normal(0, 0.2, c.shape) for c in truth.centers]
    y = truth.predict(U, clip=False) + 10.0  # keep away from the output clip
    model = ANFIS.grid(U, 2, 100.0)  # same structure, wrong premise parameters
    r = train(model, U, y, epochs=40, ridge=1e-9, step=0.05)
    assert r.train_rmse[-1] < 0.5 * r.train_rmse[0]
    assert min(r.train_rmse) < 0.02 * np.std(y)


def test_save_load_round_trip(tmp_path):
    m = load(MODEL)
    save(m, tmp_path / "m.npz")
    m2 = load(tmp_path / "m.npz")
    _, ck = data.white_noise_set(DP, seed=3).split()
    assert np.array_equal(m.predict(ck.U[:500]), m2.predict(ck.U[:500]))
    with pytest.raises(ModelFileError, match="not found"):
        load(tmp_path / "nope.npz")
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(ModelFileError, match="not an mrseat ANFIS"):
        load(tmp_path / "junk.npz")


def test_data_sets_as_the_paper():
    tr, ck = data.white_noise_set(DP, seed=0).split()
    assert len(tr.y) == len(ck.y) == 10000
    assert np.max(np.abs(np.concatenate([tr.x, ck.x]))) <= 0.020 + 1e-12
    assert tr.y.min() >= 0 and tr.y.max() <= 1.5
    assert len(data.sweep_set(DP).y) == 15000
    out = data.outside_training_range(tr, ck)
    assert 0.0 <= out["any input"] <= 1.0 and "current above training max" in out


def test_default_model_figures():
    _, ck = data.white_noise_set(DP, seed=0).split()
    f = validate.anfis_figures(DP, load(MODEL), ck)
    a = validate.analytic_figures(DP, ck)
    assert f["force_error_pct"] < 15.0
    assert a["force_error_pct"] < 1e-6  # the analytic inverse on the true model is exact


def test_c_tables_match_python_on_the_whole_checking_set():
    m = load(MODEL)
    _, ck = data.white_noise_set(DP, seed=0).split()
    gains = np.array([2.0**24, 2.0**20, 2.0**20, 2.0**16, 2.0**16])
    Uq = np.round(ck.U * gains)
    y_c = binding.anfis_default_eval(Uq) / 2**16
    y_py = m.predict(Uq / gains)
    assert np.max(np.abs(y_c - y_py)) < 2e-3  # A; measured 5e-5


@pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc not installed (.ci/run installs it)")
def test_generated_code_compiles_with_firmware_flags(tmp_path):
    tr, _ = data.white_noise_set(DP, seed=1, hysteresis_input=True).split()
    m = ANFIS.clusters(tr.U, 6, 1.5, tr.names, seed=1)
    train(m, tr.U[:2000], tr.y[:2000], epochs=3)
    sync(anfis_gen.compile_model(m, DP.z_sat, "t.npz"), tmp_path)
    flags = ["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Wconversion", "-Wshadow", "-Werror"]
    r = subprocess.run(["gcc", *flags, f"-I{REPO}/firmware/include", f"-I{tmp_path}", "-c",
                        str(tmp_path / "mrs_anfis_model.c"), "-o", str(tmp_path / "m.o")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_cli_train_validate_compile(tmp_path):
    run = lambda *a: subprocess.run([sys.executable, "-m", "mrseat", "anfis", *a], capture_output=True, text=True)  # noqa: E731
    r = run("train", "-o", str(tmp_path / "m.npz"), "--epochs", "2", "--no-progress")
    assert r.returncode == 0, r.stderr
    assert "check F err" in r.stdout and (tmp_path / "m.npz").is_file()
    r = run("validate", str(tmp_path / "m.npz"), "--plots", str(tmp_path / "p"))
    assert r.returncode == 0 and "analytic" in r.stdout and (tmp_path / "p" / "fig9_checking.png").is_file()
    r = run("compile", str(tmp_path / "m.npz"), "-o", str(tmp_path / "gen"))
    assert r.returncode == 0 and (tmp_path / "gen" / "mrs_anfis_model.c").is_file()
    r = run("compile", str(MODEL), "-o", str(tmp_path / "gen"), "--check")
    assert r.returncode == 1 and "stale" in r.stderr
    r = run("validate", str(tmp_path / "missing.npz"))
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "not found" in r.stderr


DYKE = REPO.parent / "shared" / "data" / "dyke-mr-damper" / "ranran_50.csv"


def test_csv_errors(tmp_path):
    with pytest.raises(ValueError, match="cannot read"):
        data.from_csv(tmp_path / "none.csv")
    f = tmp_path / "a.csv"
    f.write_text("D,V,F\n1,2,3\n")
    with pytest.raises(ValueError, match="no column 'Y'"):
        data.from_csv(f)
    f.write_text("D,V,F,Y\n" + "1,2,3,4\n" * 50 + "1,x,3,4\n")
    with pytest.raises(ValueError, match=":52: non-numeric"):
        data.from_csv(f)
    f.write_text("D,V,F,Y\n" + "1,2,3,4\n" * 20)
    with pytest.raises(ValueError, match="only 20 samples"):
        data.from_csv(f)


@pytest.mark.slow
@pytest.mark.skipif(not DYKE.is_file(), reason="the shared Dyke data set is not beside this checkout")
def test_real_data_inverse_has_skill():
    d = data.from_csv(DYKE, stride=2)
    tr, ck = d.split()
    m = ANFIS.grid(tr.U, 2, float(tr.y.max()), tr.names)
    train(m, tr.U, tr.y, epochs=10, U_check=ck.U, y_check=ck.y)
    rms = np.sqrt(np.mean((m.predict(ck.U) - ck.y) ** 2))
    assert rms < 0.9 * ck.y.std()  # better than predicting the mean command


def _rig_csv(path, tail_stuck: bool):
    """A 4 s rig-like record at 500 Hz (fs column, as the Dyke files): the last second's force stuck."""
    fs = 500.0
    t = np.arange(0, 4.0, 1 / fs)
    rng = np.random.default_rng(2)
    x = 1.5 * np.sin(2 * np.pi * 1.3 * t)
    v = 1.5 * 2 * np.pi * 1.3 * np.cos(2 * np.pi * 1.3 * t)
    y = np.clip(1.0 + 0.8 * np.sin(2 * np.pi * 0.4 * t) + 0.05 * rng.standard_normal(len(t)), 0, 2.25)
    f = 400 * np.tanh(v / 3) * (0.5 + y) + 5 * rng.standard_normal(len(t))
    if tail_stuck:
        f[t >= 3.0] = f[int(3.0 * fs)]
    rows = [f"{x[k]:.5f},{v[k]:.5f},{f[k]:.3f},{y[k]:.4f},{fs if k == 0 else ''}" for k in range(len(t))]
    path.write_text("D,V,F,Y,fs\n" + "\n".join(rows) + "\n")


def test_train_csv_screens_the_record_and_takes_a_window(tmp_path):
    """anfis train --csv screens the record as identify does (a stuck tail: one warning line naming it),
    --window leaves the tail out, --strict refuses it (one line, exit 2)."""
    rec = tmp_path / "rig.csv"
    _rig_csv(rec, tail_stuck=True)
    base = [sys.executable, "-m", "mrseat", "anfis", "train", "--csv", str(rec), "--epochs", "2", "--no-progress"]
    r = subprocess.run(base + ["--out", str(tmp_path / "m1.npz")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "mrseat anfis train: warning:" in r.stderr and "F: " in r.stderr and "stuck" in r.stderr
    assert "--window 0:2.998 keeps the record up to its first finding" in r.stderr, r.stderr
    r = subprocess.run(base + ["--window", "0:2.9", "--out", str(tmp_path / "m2.npz")], capture_output=True, text=True)
    assert r.returncode == 0 and "stuck" not in r.stderr, r.stderr
    r = subprocess.run(base + ["--strict", "--out", str(tmp_path / "m3.npz")], capture_output=True, text=True)
    assert r.returncode == 2 and "stuck" in r.stderr and "Traceback" not in r.stderr and len(r.stderr.splitlines()) == 1
    assert not (tmp_path / "m3.npz").exists()
