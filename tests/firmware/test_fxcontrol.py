"""Fixed-point controllers: C (through cffi) == Python twin bit for bit; fixed vs float."""
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from mrseat.controllers import ControlContext
from mrseat.controllers.laws import ADRC_PRESETS, PID_PRESETS, ADRCLaw, PIDLaw
from mrseat.fw import coefficients, binding, twins
from mrseat.fw import fixedpoint as fx
from mrseat.models.bouc_wen import BoucWenParams
from mrseat.models.seat import SeatParams

VEC = Path(__file__).resolve().parents[1] / "vectors"
T = 5e-4
I32 = st.integers(fx.INT32_MIN, fx.INT32_MAX)


def read_vectors(name):
    coeffs, rows, header = {}, [], None
    for line in (VEC / name).read_text().splitlines():
        if line.startswith("#coef "):
            _, k, m, sh = line.split()
            coeffs[k] = coefficients.Coef(int(m), int(sh))
        elif line.startswith("#int "):
            _, k, v = line.split()
            coeffs[k] = int(v)
        elif line.startswith("#"):
            continue
        elif header is None:
            header = line.split(",")
        else:
            rows.append([int(x) for x in line.split(",")])
    data = np.array(rows, dtype=np.int64)
    return coeffs, {h: data[:, i] for i, h in enumerate(header)}


@pytest.mark.parametrize("name", ["adrc_table3.csv", "adrc_tuned.csv"])
def test_adrc_vectors_through_cffi(name):
    c, v = read_vectors(name)
    f, xi = binding.ADRC(c).run(v["y"], v["f_applied"], v["r"])
    assert np.array_equal(f, v["f_out"])
    assert np.array_equal(xi, np.column_stack([v["xi1"], v["xi2"], v["xi3"]]))
    # per-sample calls give the same as the batch call
    a = binding.ADRC(c)
    for k in range(200):
        assert a.update(int(v["y"][k]), int(v["r"][k])) == v["f_out"][k]
        a.predict(int(v["f_applied"][k]))
        assert a.state == (v["xi1"][k], v["xi2"][k], v["xi3"][k])


def test_pid_and_estimator_vectors_through_cffi():
    c, v = read_vectors("pid_table3.csv")
    f, st_ = binding.PID(c).run(v["y"], v["f_applied"])
    assert np.array_equal(f, v["f_out"]) and np.array_equal(st_, np.column_stack([v["f_i"], v["dq"]]))
    c, v = read_vectors("absmotion.csv")
    st_ = binding.AbsMotion(c).run(v["v_rel"], v["a_floor"])
    assert np.array_equal(st_, np.column_stack([v["v0"], v["vs"], v["zs"]]))


def test_batch_writes_nothing_past_the_end():
    c, v = read_vectors("adrc_table3.csv")
    n = 100
    sentinel = np.int32(0x5A5A5A5A)
    out = np.full(n + 8, sentinel, np.int32)
    xi = np.full(3 * n + 8, sentinel, np.int32)
    s = binding.ADRC(c)
    y = np.ascontiguousarray(v["y"][:n].astype(np.int32))
    binding.lib.mrs_adrc_run(s._s, s._c, binding._ptr(y), binding.ffi.NULL, binding.ffi.NULL, n,
                              binding._ptr(out), binding._ptr(xi))
    assert np.all(out[n:] == sentinel) and np.all(xi[3 * n:] == sentinel)
    assert not np.all(out[:n] == sentinel)


def test_binding_checks_arguments():
    c, _ = read_vectors("adrc_table3.csv")
    a = binding.ADRC(c)
    with pytest.raises(binding.FirmwareError, match="integers"):
        a.run(np.array([0.5, 1.0]))
    with pytest.raises(binding.FirmwareError, match="outside int32"):
        a.run(np.array([2**40]))
    with pytest.raises(binding.FirmwareError, match="samples"):
        a.run(np.zeros(4, np.int32), np.zeros(3, np.int32))
    bad = dict(c)
    del bad["l3"]
    with pytest.raises(binding.FirmwareError, match="l3"):
        binding.ADRC(bad)


@given(y=st.lists(I32, min_size=1, max_size=40), fa=st.lists(I32, min_size=40, max_size=40),
       preset=st.sampled_from(sorted(ADRC_PRESETS)))
def test_adrc_extreme_inputs_never_wrap(y, fa, preset):
    p = ADRC_PRESETS[preset]
    c = coefficients.adrc_coeffs(p["b0"], p["w0"], p["wc"], T)
    twin = twins.FxADRC(c)
    f, xi = binding.ADRC(c).run(np.array(y, np.int64), np.array(fa[: len(y)], np.int64))
    for k in range(len(y)):
        assert f[k] == twin.update(y[k])
        assert -c["f_max"] <= f[k] <= c["f_max"]
        twin.predict(fa[k])
        assert tuple(xi[k]) == (twin.xi1, twin.xi2, twin.xi3)


@given(y=st.lists(I32, min_size=1, max_size=40), fa=st.lists(I32, min_size=40, max_size=40))
def test_pid_extreme_inputs_never_wrap(y, fa):
    p = PID_PRESETS["table3"]
    c = coefficients.pid_coeffs(p["kp"], p["ki"], p["kd"], T)
    twin = twins.FxPID(c)
    f, _ = binding.PID(c).run(np.array(y, np.int64), np.array(fa[: len(y)], np.int64))
    for k in range(len(y)):
        assert f[k] == twin.update(y[k]) and abs(f[k]) <= c["f_max"]
        twin.commit(fa[k])


class _S:
    def __init__(self, zs):
        self.zs = zs
        self.vs = 0.0


def _realistic_y(seconds=10.0):
    """The estimated absolute seat displacement of a passive run on the paper's road."""
    from mrseat.controllers import make
    from mrseat.scenario import Scenario
    from mrseat.simulate import run_closed_loop

    sc = Scenario.paper(duration=seconds).validate()
    h = run_closed_loop(sc, make("passive"), 0)
    from mrseat.controllers.estimators import AbsoluteMotion

    est = AbsoluteMotion()
    est.reset(T)

    class R:
        pass

    zs = np.empty(len(h["t"]))
    r = R()
    for k in range(len(zs)):
        r.v_rel, r.a_floor = h["v_rel"][k], h["a_floor"][k]
        zs[k] = est.update(r)[0]
    return zs


@pytest.mark.parametrize("preset", sorted(ADRC_PRESETS))
def test_adrc_fixed_matches_float_within_0_01_percent(preset):
    p = ADRC_PRESETS[preset]
    y = _realistic_y()
    yq = np.array([fx.to_fixed(v, 31) for v in y], np.int64)
    c = coefficients.adrc_coeffs(p["b0"], p["w0"], p["wc"], T)
    law = ADRCLaw(**p, sensing="ideal")
    law.reset(ControlContext(T, BoucWenParams.preset(), SeatParams()))
    ff = np.empty(len(y))
    fa = np.empty(len(y), np.int64)
    xif = np.empty((len(y), 3))
    rng = np.random.default_rng(1)
    for k in range(len(y)):
        f = law.demand(_S(yq[k] / 2**31))
        ff[k] = f
        # the semi-active limiter passes, clips or blocks; the same applied force for both
        fa_k = 0.0 if rng.random() < 0.4 else max(-800.0, min(800.0, f))
        fa[k] = fx.to_fixed(fa_k, 16)
        law.commit(fa[k] / 2**16)
        xif[k] = law.xi
    f_fx, xi_fx = binding.ADRC(c).run(yq, fa)
    fs = 5000.0  # the demand's full scale (u_max = 5 kN)
    err = np.max(np.abs(f_fx / 2**16 - ff))
    assert err <= 1e-4 * fs, f"ADRC output differs by {err:.4f} N"
    assert err <= 0.01, f"ADRC output differs by {err:.4f} N (0.002 N when the state formats were designed)"
    # each state in its own format (adrc.h): xi1 Q0.31 m, xi2 and xi3 with xi2_sh, xi3_sh more fraction bits
    for i, sh in enumerate((0, c["xi2_sh"], c["xi3_sh"])):
        peak = np.max(np.abs(xif[:, i]))
        assert np.max(np.abs(xi_fx[:, i] / 2.0 ** (31 + sh) - xif[:, i])) <= 1e-4 * peak
        # and the format leaves room: the paper's road uses under 1/8 of each state's range
        assert peak * 2.0**sh < 0.125


def test_pid_and_estimator_fixed_match_float():
    from mrseat.controllers import make
    from mrseat.controllers.estimators import AbsoluteMotion
    from mrseat.scenario import Scenario
    from mrseat.simulate import run_closed_loop

    h = run_closed_loop(Scenario.paper(duration=5.0).validate(), make("passive"), 0)
    vq = np.array([fx.to_fixed(v, 20) for v in h["v_rel"]], np.int64)
    aq = np.array([fx.to_fixed(a, 16) for a in h["a_floor"]], np.int64)
    est = AbsoluteMotion()
    est.reset(T)

    class R:
        pass

    r = R()
    zs = np.empty(len(vq))
    for k in range(len(vq)):
        r.v_rel, r.a_floor = vq[k] / 2**20, aq[k] / 2**16
        zs[k] = est.update(r)[0]
    st_ = binding.AbsMotion(coefficients.absmotion_coeffs(0.2, T)).run(vq, aq)
    assert np.max(np.abs(st_[:, 2] / 2**31 - zs)) <= 1e-4 * np.max(np.abs(zs))
    # PID on that displacement
    p = PID_PRESETS["table3"]
    law = PIDLaw(**p, sensing="ideal")
    law.reset(ControlContext(T, BoucWenParams.preset(), SeatParams()))
    yq = st_[:, 2].astype(np.int64)
    ff = np.array([(law.demand(_S(v / 2**31)), law.commit(0.0))[0] for v in yq])
    f_fx, _ = binding.PID(coefficients.pid_coeffs(p["kp"], p["ki"], p["kd"], T)).run(yq, np.zeros(len(yq), np.int64))
    assert np.max(np.abs(f_fx / 2**16 - ff)) <= 1e-4 * 5000.0


def test_design_rejects_unrepresentable():
    with pytest.raises(coefficients.CoefficientError):
        coefficients.coef(3e9)
    with pytest.raises(coefficients.CoefficientError):
        coefficients.coef(math.inf)
    with pytest.raises(coefficients.CoefficientError):
        coefficients.adrc_coeffs(0.0, 10, 10, T)
    c = coefficients.adrc_coeffs(125, 8.5, 42.5, T)
    q = coefficients.quantisation_report(c)
    # round to nearest: at most half an LSB of the mantissa; 31 bits for each coefficient of its own shift,
    # the law's three folded gains share one (the largest keeps 30 bits; with the state formats folded in
    # none keeps fewer than 28)
    assert all(err <= 0.5 / abs(c[name].m) for name, _, err in q)
    assert all(err < 1e-9 for name, _, err in q if name not in ("f_ep", "f_xi2"))
    assert abs(c["f_xi3"].m) >= 2**29 and c["f_ep"].sh == c["f_xi2"].sh == c["f_xi3"].sh
    assert all(abs(c[n].m) >= 2**27 for n in ("f_ep", "f_xi2", "f_xi3"))


def _sky_zone_coeffs(a_end: float, g_end: float) -> dict:
    """Two bands and the end zone, a demand limit no sample reaches: the zone's arithmetic shows in every output."""
    from mrseat.controllers.comfort import skyhook_gains  # the float law's gains, only for this test

    return coefficients.sky_coeffs([skyhook_gains(400.0), skyhook_gains(1200.0)], T=T, sev_edges=(0.01,), t_sev=0.2,
                                 x_stop=0.035, a_end=a_end, g_end=g_end, mass_scale=(0.4, 0.0075), weight=80,
                                 f_max=30000.0)


@given(x=st.lists(I32, min_size=1, max_size=30), v=st.lists(I32, min_size=30, max_size=30),
       v0=st.lists(I32, min_size=30, max_size=30), a_end=st.floats(0.0, 2000.0, exclude_max=True),
       g_end=st.one_of(st.just(0.0), st.floats(1.0, 50000.0)))
def test_sky_end_zone_matches_its_twin_on_any_input(x, v, v0, a_end, g_end):
    c = _sky_zone_coeffs(a_end, g_end)
    cc = binding.ffi.new("mrs_sky_coeffs_t *")
    binding._fill(cc, c)
    assert binding.lib.mrs_sky_coeffs_ok(cc)
    s = binding.ffi.new("mrs_sky_t *")
    binding.lib.mrs_sky_reset(s, cc)
    twin = twins.FxSky(c)
    for k in range(len(x)):
        assert binding.lib.mrs_sky_update(s, cc, x[k], v[k], v0[k]) == twin.update(x[k], v[k], v0[k])


def test_sky_end_zone_brakes_only_what_cannot_stop_in_time():
    """In physical units, within a rounding step: no force while v_o^2 <= 2 a_end d, then g_end (v_o^2 - 2 a_end d)
    toward mid-ride, only while the seat moves toward the stop, on both sides."""
    c = _sky_zone_coeffs(4.0, 3000.0)
    c["band"] = [{"f_x": 0, "f_v": 0, "f_v0": 0, "f_sh": 1}] * 4  # the zone alone
    twin = twins.FxSky(c)
    X, V, F = 2.0 ** 24, 2.0 ** 20, 2.0 ** 16
    for x_m, v_ms, want in ((0.030, 0.1, 0.0), (0.030, 0.25, 3000.0 * (0.0625 - 0.04)), (0.030, -0.5, 0.0),
                            (-0.030, -0.25, -3000.0 * (0.0625 - 0.04)), (-0.030, 0.5, 0.0), (0.040, 0.1, 3000.0 * 0.05)):
        f = twin.update(round(x_m * X), round(v_ms * V), 0) / F
        assert f == pytest.approx(want, abs=0.05), (x_m, v_ms)
