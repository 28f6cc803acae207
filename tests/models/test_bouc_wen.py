import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from mrseat import presets
from mrseat.models.bouc_wen import BoucWenParams, hysteresis_step, peak_force_sine, simulate_force
from mrseat.models.seat import SeatParams
from mrseat.scenario import Scenario


@pytest.fixture(scope="module")
def p():
    return BoucWenParams.preset("table2")


# DOMAIN.md section 1: 2 Hz / 10 mm steady-state peak forces
@pytest.mark.parametrize("current, expected", [(0.0, 184.0), (0.5, 981.0), (1.0, 1459.0), (1.5, 1617.0)])
def test_peak_force_2hz_10mm(p, current, expected):
    assert peak_force_sine(p, 2.0, 10.0, current) == pytest.approx(expected, rel=0.005)


def test_z_saturation(p):
    assert p.z_sat == pytest.approx(55.237 / (0.007 + 2.72), rel=1e-12)
    z = 0.0
    for _ in range(300):
        z = hysteresis_step(p, z, 0.05)
    assert z == pytest.approx(p.z_sat, rel=1e-9)
    for _ in range(600):
        z = hysteresis_step(p, z, -0.05)
    assert z == pytest.approx(-p.z_sat, rel=1e-9)


def _loop_energy(p, current):
    fs, f, amp = 20000.0, 2.0, 10.0
    t = np.arange(int(3 * fs / f) + 1) / fs
    x = amp * np.sin(2 * np.pi * f * t)
    v = amp * 2 * np.pi * f * np.cos(2 * np.pi * f * t)
    F, _ = simulate_force(p, x, v, current)
    last = t >= 2.0 / f
    # dissipated energy per cycle: closed integral of F dx [N mm = mJ]
    return float(np.sum(F[last][:-1] * np.diff(x[last])))


def test_loop_area_positive_and_growing(p):
    e = [_loop_energy(p, i) for i in (0.0, 0.5, 1.0, 1.5)]
    assert all(x > 0 for x in e)
    assert all(b > a for a, b in zip(e, e[1:]))
    # Coulomb-like: about 4 * F_c * amplitude, F_c = alpha(0) * z_sat at 0 A
    assert e[0] == pytest.approx(4 * p.alpha(0) * p.z_sat * 10.0, rel=0.15)


@given(z=st.floats(-25, 25), dx=st.floats(-3, 3).filter(lambda d: abs(d) > 1e-9))
def test_exact_update_matches_rk4(z, dx):
    p = BoucWenParams.preset()
    exact = hysteresis_step(p, z, dx)
    q = p.with_(n=1.0 + 1e-12)  # takes the RK4 path
    assert hysteresis_step(q, z, dx) == pytest.approx(exact, abs=2e-5)


@given(z=st.floats(-20.2, 20.2), dx1=st.floats(0, 2), dx2=st.floats(0, 2))
def test_update_composes(z, dx1, dx2):
    # exactness: two monotonic steps equal one step of the summed length
    p = BoucWenParams.preset()
    a = hysteresis_step(p, hysteresis_step(p, z, dx1), dx2)
    b = hysteresis_step(p, z, dx1 + dx2)
    assert a == pytest.approx(b, abs=1e-9)


def test_preset_round_trip(tmp_path, p):
    f = tmp_path / "d.json"
    f.write_text(json.dumps(p.to_dict()))
    assert BoucWenParams.preset(str(f)) == p


def test_a_scenario_reads_its_damper_and_seat_files_again_when_they_change(tmp_path, p):
    # the scenario parses a preset file once per content (a study asks for it several times a run): a file
    # rewritten with the same size and within the file system's time-stamp step is not served stale
    f, g = tmp_path / "d.json", tmp_path / "s.json"
    d, s = p.to_dict(), SeatParams.preset("mr").to_dict()
    d["parameters"]["gamma"]["value"] = 1.5
    s["suspension"]["friction"]["value"] = 11.0
    f.write_text(json.dumps(d))
    g.write_text(json.dumps(s))
    sc = Scenario.from_preset("tractor", damper=str(f), seat=str(g))
    assert sc.damper_params().gamma == 1.5 and sc.seat_params().friction == 11.0
    d["parameters"]["gamma"]["value"] = 2.5
    s["suspension"]["friction"]["value"] = 13.0
    f.write_text(json.dumps(d))  # the same length
    g.write_text(json.dumps(s))
    assert sc.damper_params().gamma == 2.5 and sc.seat_params().friction == 13.0


def test_bad_presets(tmp_path):
    with pytest.raises(presets.PresetError, match="unknown damper preset"):
        BoucWenParams.preset("nope")
    f = tmp_path / "bad.json"
    f.write_text("{not json")
    with pytest.raises(presets.PresetError, match="not valid JSON"):
        BoucWenParams.preset(str(f))
    f.write_text(json.dumps({"format": "mrseat-seat/1"}))
    with pytest.raises(presets.PresetError, match="format"):
        BoucWenParams.preset(str(f))
    d = BoucWenParams.preset().to_dict()
    del d["parameters"]["gamma"]
    f.write_text(json.dumps(d))
    with pytest.raises(presets.PresetError, match="gamma"):
        BoucWenParams.preset(str(f))


def test_invalid_parameters():
    with pytest.raises(ValueError):
        BoucWenParams.preset().with_(tau=-1.0)
    with pytest.raises(ValueError):
        BoucWenParams.preset().with_(n=0.0)
