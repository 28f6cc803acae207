"""The comfort laws: the driver-lag inverse, the play, the state the LQG law rebuilds, and C against float."""
import math

import numpy as np
import pytest
from mrseat.controllers import make
from mrseat.controllers.comfort import DriverLagInverse, Play, lqg_gains, skyhook_gains
from mrseat.controllers.optimal import lqr_gain
from mrseat.models.seat import SeatParams
from mrseat.scenario import Scenario
from mrseat.simulate import evaluate_run, run_closed_loop


def test_lag_inverse_reaches_the_target_in_one_period_when_it_can():
    tau, dt = 0.01, 5e-4
    lag = DriverLagInverse(tau, dt, 1.5)
    e = math.exp(-dt / tau)
    i_fluid = 0.0
    for target in (0.02, 0.03, 0.035):  # small steps up: within the clamp, exact
        cmd = lag.command(target)
        i_fluid = e * i_fluid + (1 - e) * cmd
        assert i_fluid == pytest.approx(target, abs=1e-12) and lag.i_model == pytest.approx(i_fluid)
    big = lag.command(1.0)  # a large step: the driver is driven at its limit
    assert big == 1.5
    assert DriverLagInverse(0.0, dt, 1.5).command(0.7) == 0.7


def test_play_ignores_small_reversals():
    p = Play(0.1)
    xs = [p(x) for x in (0.0, 0.05, 0.02, 0.3, 0.25, 0.1)]
    assert xs == pytest.approx([0.0, 0.0, 0.0, 0.2, 0.2, 0.2])
    assert Play(0.0)(1.23) == 1.23


def test_lqg_gains_rebuild_the_lqr_force_from_the_true_state():
    """With the true compression and floor velocity the comfort law's force is the LQR's -K x exactly."""
    seat = SeatParams.preset("table4")
    K = lqr_gain(seat, 2e-5, 3000.0, weighting="none")
    g = lqg_gains(seat, 2e-5, 3000.0)
    rng = np.random.default_rng(1)
    for _ in range(20):
        z1, zs, z0, v1, vs, v0 = rng.normal(0, [0.01, 0.01, 0.01, 0.1, 0.1, 0.1])
        x, v, q, qd = zs - z0, vs - v0, z1 - zs, v1 - vs
        b = seat.k1 * q + seat.c1 * qd
        f_lqr = -(K[0] * (z1 - z0) + K[1] * (zs - z0) + K[2] * v1 + K[3] * vs)
        f_law = -(g["g_x"] * x + g["g_v"] * v + g["g_q"] * q + g["g_b"] * b + g["g_v0"] * v0)
        assert f_law == pytest.approx(f_lqr, rel=1e-9, abs=1e-9)


def test_skyhook_gains_are_skyhook():
    g = skyhook_gains(2000.0)
    vs = 0.3
    v_rel, v0 = 0.1, vs - 0.1
    assert -(g["g_v"] * v_rel + g["g_v0"] * v0) == pytest.approx(2000.0 * vs)


def test_comfort_chains_use_their_shipped_presets():
    from mrseat.controllers import law_parameters, law_preset

    lp = law_preset("lqg")
    assert lp["law"] == "lqg" and lp["source"]["by"].startswith("mrseat tune")
    assert law_parameters("lqg")["r"] == lp["params"]["r"]
    c = make("lqg")
    assert c.lag_comp and c.play_width == pytest.approx(lp["params"]["play"])


@pytest.mark.parametrize("float_law, fw_law", [("lqg", "fw-lqg"), ("hybrid-lc", "fw-hybrid"),
                                               ("adrc-sky", "fw-adrc-sky")])
def test_fixed_point_within_1_percent_of_float_in_the_loop(float_law, fw_law):
    """Over three seeds of 10 s (one 4 s run differs by up to 1.1 %: the start's transient)."""
    sc = Scenario(duration=10.0).validate()
    a = np.mean([evaluate_run(sc, run_closed_loop(sc, make(float_law), s))["aw_operator"] for s in (3, 4, 5)])
    b = np.mean([evaluate_run(sc, run_closed_loop(sc, make(fw_law), s))["aw_operator"] for s in (3, 4, 5)])
    assert abs(b - a) <= 0.01 * a, (a, b)
