"""The ANFIS inverse that works in the loop: envelope inputs, the lookup form (C = twin), bad files and data."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from mrseat.anfis.inverse import LOOP_INPUTS, RHO_RANGE, end_current, loop_inputs
from mrseat.anfis.model import ANFIS, ModelFileError, load, save
from mrseat.fw import coefficients, binding, twins
from mrseat.gen import anfis as anfis_gen
from mrseat.models.bouc_wen import BoucWenParams
from mrseat.training.loop import analytic_current
from mrseat.training.train import TrainingDataError, check_size, train

REPO = Path(__file__).resolve().parents[2]
LOOP_MODEL = REPO / "src" / "mrseat" / "data" / "anfis_loop.npz"
DP = BoucWenParams.preset("table2")


def _rows(name):
    lines = [ln for ln in (REPO / "tests" / "vectors" / name).read_text().splitlines() if not ln.startswith("#")]
    return np.array([[int(x) for x in ln.split(",")] for ln in lines[1:]], dtype=np.int64)


def _interior_demands(rng, v_sd):
    """Random motions (x [m], v [m/s] with sd ``v_sd``, zeta) and a force demand f [N] strictly inside the
    envelope, where the network and not the envelope's ends gives the current: (x, v, zeta, z [mm], f, lo, hi)."""
    while True:
        x, v, zeta = rng.normal(0, 0.01), rng.normal(0, v_sd), rng.uniform(-1, 1)
        z = zeta * DP.z_sat
        lo, hi = sorted((DP.force(1e3 * x, 1e3 * v, z, 0.0), DP.force(1e3 * x, 1e3 * v, z, DP.current_max)))
        f = rng.uniform(lo, hi)
        if end_current(DP, x, v, z, f) is None:
            yield x, v, zeta, z, f, lo, hi


def test_envelope_inputs_give_the_models_inverse():
    """u and rho carry everything the current depends on: the root of u = rho s^2 + (1 - rho) s is the
    analytic inverse's current."""
    from mrseat.models.plant import current_for_force

    demands = _interior_demands(np.random.default_rng(2), 0.1)
    for _ in range(200):
        x, v, zeta, z, f, lo, hi = next(demands)
        u = np.array([loop_inputs(DP, x, v, zeta, f)])
        if not RHO_RANGE[0] < u[0, 1] < RHO_RANGE[1]:
            continue  # rho clipped: outside the envelope the inputs describe
        i_env = analytic_current(DP, u)[0]
        i_ref = current_for_force(DP, f, 1e3 * x, 1e3 * v, z)
        df = DP.force(1e3 * x, 1e3 * v, z, i_env) - DP.force(1e3 * x, 1e3 * v, z, i_ref)
        assert abs(df) <= 1e-6 * (hi - lo) + 1e-9, (x, v, zeta, f, i_env, i_ref)


def test_shipped_loop_model_was_trained_in_the_loop():
    m = load(LOOP_MODEL)
    assert tuple(m.input_names) == LOOP_INPUTS
    last = m.meta["dagger"][-1]
    assert last["check_force_error_pct"] < 5.0
    assert last["coverage_of_next"]["all inputs"] > 0.99
    assert last["in_loop_force_error_pct"] <= 1.05 * last["analytic_in_loop_force_error_pct"]


def test_lookup_vectors_through_cffi_and_the_twin():
    v = _rows("lookup_default.csv")
    t = anfis_gen.lookup_table(load(LOOP_MODEL), DP.current_max)
    i_max = coefficients.damper_coeffs(DP)["i_max"]
    table = binding.lib.mrs_anfis_lookup_default_get()
    q = binding.ffi.new("mrs_damper_quad_t *")
    for a, b, c, f, want in v[:1500]:
        q.a, q.b, q.c = int(a), int(b), int(c)
        f_imax = twins.damper_force((int(a), int(b), int(c)), i_max)
        assert binding.lib.mrs_damper_force(q, i_max) == f_imax
        assert binding.lib.mrs_lookup_inverse(table, q, f_imax, i_max, int(f)) == want
        assert twins.lookup_inverse(t, (int(a), int(b), int(c)), f_imax, i_max, int(f)) == want


def test_lookup_tables_are_small():
    """(Their freshness: tests/house/test_generated.py.)"""
    n_u, n_rho = anfis_gen.LOOKUP_GRID
    assert 2 * n_u * n_rho <= 8192 and binding.lib.MRS_ANFIS_LOOKUP_FORMAT == anfis_gen.LOOKUP_FORMAT


def test_lookup_follows_the_network():
    """The table's current against the network's on interior demands: a force error below 0.5 %."""
    m = load(LOOP_MODEL)
    t = anfis_gen.lookup_table(m, DP.current_max)
    dc = coefficients.damper_coeffs(DP)
    demands = _interior_demands(np.random.default_rng(5), 0.08)
    err, ref = [], []
    while len(err) < 1500:
        x, v, zeta, z, f, _, _ = next(demands)
        i_nn = float(m.predict(np.array([loop_inputs(DP, x, v, zeta, f)]))[0])
        qd = twins.damper_motion(dc, round(x * 2**24), round(v * 2**20), round(zeta * 2**30))
        i_fx = twins.lookup_inverse(t, qd, twins.damper_force(qd, dc["i_max"]), dc["i_max"],
                                        round(f * 2**16)) / 2**16
        err.append(DP.force(1e3 * x, 1e3 * v, z, i_fx) - DP.force(1e3 * x, 1e3 * v, z, i_nn))
        ref.append(f - DP.force(1e3 * x, 1e3 * v, z, 0.0))
    assert np.sqrt(np.mean(np.square(err))) < 0.005 * np.sqrt(np.mean(np.square(ref)))


def test_closed_loop_with_the_compiled_anfis_within_3_percent():
    from mrseat.controllers import make
    from mrseat.scenario import Scenario
    from mrseat.simulate import evaluate_run, run_closed_loop

    # the ANFIS models are trained on the Table 2 damper: the tractor floor under it (and the paper's seat)
    for preset, over in (("tractor", {"damper": "table2", "seat": "table4", "person": "seat"}), ("paper", {})):
        sc = Scenario.from_preset(preset, duration=4.0, **over).validate()
        a = evaluate_run(sc, run_closed_loop(sc, make("fw-lqg"), 4))["aw_operator"]
        b = evaluate_run(sc, run_closed_loop(sc, make("fw-lqg-anfis"), 4))["aw_operator"]
        assert abs(b - a) <= 0.03 * a, (preset, a, b)


@pytest.mark.parametrize("content", [b"", b"PK\x03\x04truncated", b"not a zip at all", None])
def test_bad_model_files_give_one_line(tmp_path, content):
    p = tmp_path / "m.npz"
    if content is None:  # a real archive cut short
        save(load(LOOP_MODEL), p)
        p.write_bytes(p.read_bytes()[:200])
    else:
        p.write_bytes(content)
    with pytest.raises(ModelFileError, match="m.npz"):
        load(p)
    for args in (["validate", str(p)], ["compile", str(p), "-o", str(tmp_path / "g")]):
        r = subprocess.run([sys.executable, "-m", "mrseat", "anfis", *args], capture_output=True, text=True)
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and len(lines) == 1 and "Traceback" not in r.stderr, r.stderr


def test_bad_training_data_is_refused():
    rng = np.random.default_rng(0)
    U = rng.normal(size=(500, 2))
    y = rng.uniform(0, 1, 500)
    m = ANFIS.grid(U, 2, 1.5, ["a", "b"])
    Uc = U.copy()
    Uc[:, 1] = 0.3
    with pytest.raises(TrainingDataError, match="'b' is constant"):
        train(m, Uc, y, epochs=2)
    Un = U.copy()
    Un[7, 0] = np.nan
    with pytest.raises(TrainingDataError, match="'a' has 1 non-finite values"):
        train(m, Un, y, epochs=2)
    with pytest.raises(TrainingDataError, match="design matrix"):
        check_size(200_000, 30 * 30, 3)  # 4.3 GB
    big = np.repeat(U, 400, 0)
    with pytest.raises(TrainingDataError, match="design matrix"):
        train(ANFIS.grid(big, 40, 1.5, ["a", "b"]), big, np.repeat(y, 400), epochs=1)


def test_train_does_not_overwrite_a_file_that_is_not_a_model(tmp_path):
    keep = tmp_path / "notes.npz"
    keep.write_text("my notes")
    r = subprocess.run([sys.executable, "-m", "mrseat", "anfis", "train", "-o", str(keep), "--epochs", "1"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "not an ANFIS model" in r.stderr and keep.read_text() == "my notes"
    r = subprocess.run([sys.executable, "-m", "mrseat", "anfis", "train", "--mfs", "9", "-o", str(tmp_path / "m.npz")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "rules: at most 4096" in r.stderr
