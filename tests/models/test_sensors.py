"""The sensor chain: ideal is the plant itself; each error is what its parameter says; seeded."""
import math

import numpy as np
import pytest
from mrseat.models.plant import PlantOutput
from mrseat.models.sensors import SensorChain, SensorParams
from mrseat.scenario import Scenario
from scipy import signal

FS = 2000.0


def _out(t, x=0.0, v=0.0, a_seat=0.0, a_floor=0.0):
    return PlantOutput(t, x, v, a_seat, a_floor, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0)


def _read(params, n, seed=0, **kw):
    ch = SensorChain(params, FS, seed)
    return [ch.read(_out(k / FS, **{key: f(k / FS) for key, f in kw.items()})) for k in range(n)]


def test_ideal_sensors_return_the_plant_output_itself():
    ch = SensorChain(SensorParams.ideal(), FS, 0)
    o = _out(0.1, 0.01, 0.2, 1.0, 2.0)
    assert ch.read(o) is o and ch.ideal


def test_accelerometer_noise_bias_and_bandwidth():
    p = SensorParams(accel_drift=0.0, deflection_noise=0.0, deflection_lsb=0.0, velocity_cutoff=0.0)
    r = _read(p, 40000)
    af = np.array([o.a_floor for o in r])
    # white noise of density rho through a 500 Hz second-order response, on a constant bias
    bias = af.mean()
    f, S = signal.welch(af - bias, fs=FS, nperseg=4096)
    assert np.median(S[(f > 5) & (f < 100)]) == pytest.approx(p.accel_noise**2, rel=0.15)  # one-sided PSD rho^2
    assert S[np.argmin(abs(f - 900))] < 0.2 * S[np.argmin(abs(f - 50))]
    biases = [np.mean([o.a_floor for o in _read(p, 200, seed=s)]) for s in range(40)]
    assert np.std(biases) == pytest.approx(p.accel_bias, rel=0.3)


def test_deflection_is_quantised_and_velocity_is_its_filtered_derivative():
    p = SensorParams(accel_noise=0.0, accel_bias=0.0, accel_drift=0.0, deflection_noise=0.0)
    x = lambda t: 0.01 * math.sin(2 * math.pi * 1.5 * t)  # noqa: E731
    v = lambda t: 0.01 * 2 * math.pi * 1.5 * math.cos(2 * math.pi * 1.5 * t)  # noqa: E731
    r = _read(p, 8000, x=x, v=v)
    xs = np.array([o.x_rel for o in r])
    steps = np.round(xs / p.deflection_lsb)
    assert np.allclose(xs, steps * p.deflection_lsb)
    vs = np.array([o.v_rel for o in r])
    tt = np.arange(8000) / FS
    # a 40 Hz second-order Butterworth delays 1.5 Hz by about sqrt(2) / (2 pi 40) s, the difference by half a sample
    err = vs[2000:] - np.array([v(t - math.sqrt(2) / (2 * math.pi * 40) - 0.5 / FS) for t in tt[2000:]])
    assert np.sqrt(np.mean(err**2)) < 0.05 * 0.0942


def test_same_seed_same_noise_other_seed_other_noise():
    p = SensorParams()
    a = [o.a_floor for o in _read(p, 100, seed=3)]
    b = [o.a_floor for o in _read(p, 100, seed=3)]
    c = [o.a_floor for o in _read(p, 100, seed=4)]
    assert a == b and a != c


def test_scenario_switches_to_ideal():
    sc = Scenario(ideal=("accel",)).validate()
    sp = sc.sensor_params()
    assert sp.accel_noise == 0 and sp.accel_bias == 0 and sp.deflection_lsb > 0
    assert Scenario(ideal=("sensors",)).validate().sensor_params().is_ideal
    sc = Scenario(ideal=("lag", "stops")).validate()
    assert sc.damper_params().tau == 0.0 and not sc.seat_params().end_stops
    assert Scenario().validate().damper_params().tau == pytest.approx(0.010)
    assert Scenario().validate().seat_params().end_stops
    with pytest.raises(ValueError, match="unknown sensor parameter"):
        Scenario(sensors={"accel_nois": 1.0}).validate()
    with pytest.raises(ValueError, match="unknown ideal part"):
        Scenario(ideal=("gyro",)).validate()
