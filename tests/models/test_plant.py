import math

import numpy as np
import pytest
from mrseat.models.bouc_wen import BoucWenParams
from mrseat.models.plant import Plant, current_for_force, force_envelope, integrate_reference
from mrseat.models.road import bump, sine
from mrseat.models.seat import SeatParams


@pytest.mark.parametrize("current", [0.0, 1.0])
def test_against_implicit_reference(current):
    # the sub-stepped Heun/exact-hysteresis plant vs scipy Radau on the full ODE
    fs, amp, w = 2000, 0.01, 2 * math.pi * 2.0
    e = sine(amp, 2.0, 1.5, fs)
    seat, dp = SeatParams(), BoucWenParams.preset()
    t = np.arange(int(1.5 * fs) + 1) / fs
    X, z = integrate_reference(lambda tt: (amp * math.sin(w * tt), amp * w * math.cos(w * tt)),
                               seat, dp, current, t)
    p = Plant(e, seat, dp)
    outs = [p.step(current, 1 / fs) for _ in range(int(1.5 * fs))]
    A, _ = seat.state_space()
    a1_ref = X[1:] @ A[2]
    a1 = np.array([o.a1 for o in outs])
    zs = np.array([o.zs for o in outs])
    err = np.sqrt(np.mean((a1 - a1_ref) ** 2)) / np.sqrt(np.mean(a1_ref**2))
    assert err < 2e-3
    assert np.max(np.abs(zs - X[1:, 1])) < 5e-6  # 5 um
    # z moves 55 mm per mm of travel at a reversal: bound it at 0.5 % of z_sat
    assert np.max(np.abs(np.array([o.hyst_z for o in outs]) - z[1:])) < 0.005 * dp.z_sat


def test_output_is_consistent():
    fs = 2000
    e = sine(0.01, 2.0, 1.0, fs)
    p = Plant(e)
    for _ in range(500):
        o = p.step(0.7, 1 / fs)
    dp = p.damper
    assert o.x_rel == pytest.approx(o.zs - o.z0)
    assert o.v_rel == pytest.approx(o.vs - o.v0)
    assert o.force == pytest.approx(dp.force(1000 * o.x_rel, 1000 * o.v_rel, o.hyst_z, 0.7))
    assert o.current == pytest.approx(0.7)


def test_current_clipped_to_driver_range():
    p = Plant(sine(0.01, 2.0, 0.1, 2000))
    assert p.step(7.0, 5e-4).current == pytest.approx(1.5)
    assert p.step(-1.0, 5e-4).current == 0.0


def test_driver_lag_first_order():
    tau = 0.005
    p = Plant(sine(1e-9, 1.0, 0.1, 2000), damper=BoucWenParams.preset().with_(tau=tau))
    t, cur = [], []
    for _ in range(60):
        o = p.step(1.0, 5e-4)
        t.append(o.t)
        cur.append(o.current)
    assert np.allclose(cur, 1.0 - np.exp(-np.array(t) / tau), atol=1e-12)


def test_perfect_force_mode():
    p = Plant(sine(0.01, 2.0, 0.1, 2000))
    o = p.step(0.3, 5e-4, force=123.0)
    assert o.force == 123.0


def test_end_stops_count_hits():
    fs = 2000
    e = bump(0.15, 0.3, 3.0, 2.0, fs, t_start=0.2)
    s = SeatParams().with_(end_stops=True, travel_limit=0.02)
    p = Plant(e, seat=s)
    peak = 0.0
    for _ in range(int(2.0 * fs)):
        o = p.step(0.0, 1 / fs)
        peak = max(peak, abs(o.x_rel))
    assert o.stop_hits >= 1
    free = Plant(e)
    peak_free = max(abs(free.step(0.0, 1 / fs).x_rel) for _ in range(int(2.0 * fs)))
    assert peak < peak_free


def test_step_errors():
    p = Plant(sine(0.01, 2.0, 0.01, 2000))
    with pytest.raises(ValueError, match="dt"):
        p.step(0.0, 0.0)
    with pytest.raises(ValueError, match="past the excitation"):
        p.step(0.0, 1.0)
    with pytest.raises(ValueError, match="finite"):
        p.step(math.nan, 5e-4)


def test_inverse_round_trip():
    dp = BoucWenParams.preset()
    rng = np.random.default_rng(3)
    for _ in range(500):
        x, v = rng.uniform(-20, 20), rng.uniform(-300, 300)
        z = math.copysign(rng.uniform(0, dp.z_sat), v) if rng.random() < 0.8 else rng.uniform(-20, 20)
        i = rng.uniform(0, 1.4)
        f = dp.force(x, v, z, i)
        i2 = current_for_force(dp, f, x, v, z)
        assert dp.force(x, v, z, i2) == pytest.approx(f, abs=1e-6)
        lo, hi = force_envelope(dp, x, v, z)
        assert lo - 1e-9 <= f <= hi + 1e-9
