"""The whole firmware controller: bit-exact vectors, safety properties, accuracy against float."""
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from mrseat.fw import coefficients, binding, twins
from mrseat.models.bouc_wen import BoucWenParams, hysteresis_step
from mrseat.models.plant import current_for_force, force_envelope

VEC = Path(__file__).resolve().parents[1] / "vectors"
T = 5e-4
DP = BoucWenParams.preset()
Q = 2.0**16


def read_controller(name):
    rows, header = [], None
    for line in (VEC / name).read_text().splitlines():
        if line.startswith("#"):
            continue
        if header is None:
            header = line.split(",")
            continue
        rows.append([int(x) for x in line.split(",")])
    d = np.array(rows, dtype=np.int64)
    return {h: d[:, i] for i, h in enumerate(header)}


@pytest.mark.parametrize("law", ["adrc", "pid", "comfort", "sky"])
def test_controller_vectors_through_cffi(law):
    from tools.vectors import controller_vector_config

    v = read_controller(f"controller_{law}.csv")
    cfg = controller_vector_config(law)
    out = binding.Controller(cfg).run(v["x_rel"], v["v_rel"], v["a_seat"], v["a_floor"], v["force"],
                                        v["sample_age"], v["cmd_age"], v["enable"], monitor=v["monitor"],
                                        weight=v["weight"])
    for k in ("current", "f_demand", "f_desired", "faults", "state"):
        assert np.array_equal(out[k], v[k]), k
    # the file exercises every supervisor state and the main faults
    assert set(v["state"]) == {0, 1, 2}
    seen = int(np.bitwise_or.reduce(v["faults"]))
    for flag in ("STALE", "CMD_TIMEOUT", "X_RANGE", "V_RANGE", "A_RANGE", "F_RANGE", "MONITOR_STALE"):
        assert seen & getattr(binding.lib, f"MRS_FAULT_{flag}"), flag
    # and the twin gives the same rows one step at a time
    twin = twins.FxController(cfg)
    for k in range(0, len(v["x_rel"])):
        got = twin.step(*(int(v[n][k]) for n in ("x_rel", "v_rel", "a_seat", "a_floor", "force", "sample_age",
                                                  "cmd_age")), bool(v["enable"][k]), monitor=bool(v["monitor"][k]),
                         weight=int(v["weight"][k]))
        assert got == tuple(int(v[n][k]) for n in ("current", "f_demand", "f_desired", "faults", "state")), k
    if cfg["idle"]:  # the sky file's rows exercise the idle rule: without it some currents differ
        off = binding.Controller(dict(cfg, idle=0)).run(v["x_rel"], v["v_rel"], v["a_seat"], v["a_floor"], v["force"],
                                                         v["sample_age"], v["cmd_age"], v["enable"],
                                                         monitor=v["monitor"], weight=v["weight"])
        assert np.count_nonzero(off["current"] != v["current"]) >= 10


I32 = st.integers(-(2**31), 2**31 - 1)
SAMPLE = st.tuples(
    st.one_of(I32, st.integers(-(1 << 21), 1 << 21)),   # x_rel
    st.one_of(I32, st.integers(-(1 << 21), 1 << 21)),   # v_rel
    st.one_of(I32, st.integers(-(1 << 22), 1 << 22)),   # a_seat
    st.one_of(I32, st.integers(-(1 << 22), 1 << 22)),   # a_floor
    I32,                                                # force
    st.integers(0, 5), st.integers(0, 150), st.booleans())


def _sky_idle_cfg(slew):
    from tools.vectors import SKY_VECTOR_SETTINGS

    return coefficients.controller_config("sky", DP.with_(tau=0.010), T, sky=SKY_VECTOR_SETTINGS, lag_comp=True,
                                        play=0.06e-3, idle=True, slew=slew)


def _comfort_cfg(slew, tau=0.010):
    from mrseat.controllers.comfort import lqg_gains
    from mrseat.models.seat import SeatParams

    seat = SeatParams.preset("table4")
    return coefficients.controller_config("comfort", DP.with_(tau=tau), T, comfort=lqg_gains(seat, 1e-6, 100.0),
                                        seat=seat, lag_comp=True, play=0.06e-3, slew=slew)


@settings(max_examples=150)
@given(samples=st.lists(SAMPLE, min_size=1, max_size=60),
       law=st.sampled_from(["adrc", "pid", "passive", "comfort", "sky-idle"]), slew=st.sampled_from([0.05, 0.3, None]))
def test_output_always_in_range_and_slew_limited(samples, law, slew):
    cfg = (_comfort_cfg(slew) if law == "comfort" else _sky_idle_cfg(slew) if law == "sky-idle"
           else coefficients.controller_config(law, DP, T, slew=slew, passive_current=0.8))
    c = binding.Controller(cfg)
    twin = twins.FxController(cfg)
    imax, sl = cfg["sup"]["i_max"], cfg["sup"]["slew"]
    prev = cfg["sup"]["i_failsafe"]
    for smp in samples:
        out = c.step(*smp)
        assert tuple(out) == tuple(twin.step(*smp))
        assert 0 <= out[0] <= imax
        assert abs(out[0] - prev) <= sl
        prev = out[0]


def _quiet(c, n, **kw):
    outs = []
    for _ in range(n):
        outs.append(c.step(0, 0, 0, 0, 0, **kw))
    return outs


def test_failsafe_on_stale_samples_and_recovery():
    cfg = coefficients.controller_config("passive", DP, T, passive_current=1.2, i_failsafe=0.3, slew=None)
    c = binding.Controller(cfg)
    run = _quiet(c, 5)
    assert run[-1][4] == binding.lib.MRS_STATE_RUN and run[-1][0] == round(1.2 * Q)
    lim = cfg["sup"]["stale_limit"]
    ages = [c.step(0, 0, 0, 0, 0, sample_age=a) for a in range(1, lim + 2)]
    # the first sample older than the limit puts out the fail-safe current at once
    assert ages[lim - 1][0] == round(1.2 * Q) and ages[lim][0] == round(0.3 * Q)
    assert ages[lim][3] & binding.lib.MRS_FAULT_STALE
    rec = _quiet(c, cfg["sup"]["recover_count"])
    assert rec[-2][4] == binding.lib.MRS_STATE_FAILSAFE and rec[-1][4] == binding.lib.MRS_STATE_RUN


def test_failsafe_on_implausible_input_and_command_timeout():
    cfg = coefficients.controller_config("passive", DP, T, passive_current=1.0, slew=None)
    lib = binding.lib
    c = binding.Controller(cfg)
    _quiet(c, 3)
    out = c.step(0, 0, 0, 0, 0) and c.step(int(0.2 * 2**24), 0, 0, 0, 0)  # 200 mm: out of range
    assert out[4] == lib.MRS_STATE_FAILSAFE and out[3] & lib.MRS_FAULT_X_RANGE
    c = binding.Controller(cfg)
    _quiet(c, 3)
    out = c.step(int(0.01 * 2**24), 0, 0, 0, 0)  # a 10 mm step in 0.5 ms: implausible rate
    assert out[3] & lib.MRS_FAULT_X_RATE and out[0] == cfg["sup"]["i_failsafe"]
    c = binding.Controller(cfg)
    _quiet(c, 3)
    out = c.step(0, 0, 0, 0, 0, cmd_age=cfg["sup"]["cmd_timeout"] + 1)
    assert out[3] & lib.MRS_FAULT_CMD_TIMEOUT and out[4] == lib.MRS_STATE_FAILSAFE
    out = c.step(0, 0, 0, 0, 0, enable=False)
    assert out[0] == cfg["sup"]["i_failsafe"]


def test_monitor_readings_held_and_timed_out():
    """The force comes at the monitor rate: its range check holds until the next reading, and none for
    more than monitor_limit periods is a fault (counted from reset)."""
    lib = binding.lib
    cfg = coefficients.controller_config("passive", DP, T, passive_current=1.0, slew=None)
    lim, rec = cfg["sup"]["monitor_limit"], cfg["sup"]["recover_count"]
    assert lim == 50  # 25 ms at 2 kHz: one 100 Hz FORCE frame may be lost, not two
    c, twin = binding.Controller(cfg), twins.FxController(cfg)

    def step(**kw):
        a = c.step(0, 0, 0, 0, 0, monitor=False, **kw)
        assert a == twin.step(0, 0, 0, 0, 0, monitor=False, **kw)
        return a

    outs = [step() for _ in range(lim + 2)]
    assert outs[lim][4] == lib.MRS_STATE_RUN and not outs[lim][3] & lib.MRS_FAULT_MONITOR_STALE
    assert outs[lim + 1][3] & lib.MRS_FAULT_MONITOR_STALE and outs[lim + 1][0] == cfg["sup"]["i_failsafe"]
    # readings every 20 periods (100 Hz): recovery after recover_count good periods, then it stays
    for k in range(200):
        if k % 20 == 0:
            c.monitor(0)
            twin.monitor(0)
        o = step()
        if k == rec - 1:
            assert o[4] == lib.MRS_STATE_RUN and o[3] == 0
    assert o[4] == lib.MRS_STATE_RUN and o[3] == 0
    # an implausible force is raised every period until plausible readings come
    f_bad = cfg["sup"]["f_max"] + 1
    c.monitor(f_bad)
    twin.monitor(f_bad)
    assert all(step()[3] & lib.MRS_FAULT_F_RANGE for _ in range(15))
    c.monitor(0)
    twin.monitor(0)
    outs = [step() for _ in range(rec)]
    assert outs[-2][4] == lib.MRS_STATE_FAILSAFE and outs[-1][4] == lib.MRS_STATE_RUN
    with pytest.raises(coefficients.CoefficientError, match="monitor_timeout"):
        coefficients.controller_config("passive", DP, T, monitor_timeout=0.0)


def test_slew_limit_toward_failsafe():
    cfg = coefficients.controller_config("passive", DP, T, passive_current=1.5, i_failsafe=0.0, slew=0.1)
    c = binding.Controller(cfg)
    cur = [o[0] for o in _quiet(c, 20)]
    assert cur[0] == round(0.1 * Q) and cur[-1] == round(1.5 * Q)
    cur = [o[0] for o in _quiet(c, 20, enable=False)]
    assert cur[0] == round(1.4 * Q) and cur[-1] == 0


def test_bad_configuration_is_refused():
    cfg = coefficients.controller_config("adrc", DP, T)
    cfg["sup"]["i_failsafe"] = cfg["sup"]["i_max"] + 1
    with pytest.raises(binding.FirmwareError, match="configuration is invalid"):
        binding.Controller(cfg)
    with pytest.raises(coefficients.CoefficientError, match="fail-safe"):
        coefficients.controller_config("adrc", DP, T, i_failsafe=3.0)
    with pytest.raises(coefficients.CoefficientError, match="n = 1"):
        coefficients.controller_config("adrc", DP.with_(n=2.0), T)
    # rho = (gamma + beta) / (gamma - beta) is Q2.30: 2 or more is refused, not clamped
    with pytest.raises(coefficients.CoefficientError, match="gamma > 3 beta"):
        coefficients.controller_config("adrc", DP.with_(beta=DP.gamma / 2), T)
    cfg = coefficients.controller_config("adrc", DP, T)
    cfg["hyst"]["rho"] = 0
    with pytest.raises(binding.FirmwareError, match="configuration is invalid"):
        binding.Controller(cfg)


def test_exp_and_log_tables_accuracy():
    xs = np.linspace(0, 20, 4001)
    e = np.array([binding.lib.mrs_exp_neg_q30(int(round(x * 2**24))) for x in xs]) / 2**30
    assert np.max(np.abs(e - np.exp(-xs))) < 3e-6
    ts = np.linspace(0, 1, 2001)
    lg = np.array([binding.lib.mrs_log1p_q30(int(round(t * 2**30))) for t in ts]) / 2**30
    assert np.max(np.abs(lg - np.log1p(ts))) < 3e-6
    for x in (0.0, 1.5, 7.25):
        assert binding.lib.mrs_exp_neg_q30(int(x * 2**24)) == twins.exp_neg_q30(int(x * 2**24))


def test_hysteresis_observer_fixed_matches_float():
    rng = np.random.default_rng(5)
    v = np.cumsum(rng.normal(0, 0.02, 20000))
    x = np.cumsum(np.clip(v, -2, 2)) * T  # m, random motion with many reversals
    x = np.clip(x - np.mean(x), -0.05, 0.05)
    c = coefficients.hysteresis_coeffs(DP)
    s = binding.ffi.new("mrs_hyst_t *")
    cc = binding._fill(binding.ffi.new("mrs_hyst_coeffs_t *"), c)
    z_f, z_x = 0.0, []
    zs = []
    prev = None
    for xm in x:
        xq = int(round(xm * 2**24))
        zq = binding.lib.mrs_hyst_update(s, cc, xq)
        if prev is not None:
            z_f = hysteresis_step(DP, z_f, 1000.0 * (xq - prev) / 2**24)
        prev = xq
        z_x.append(zq / 2**30 * DP.z_sat)
        zs.append(z_f)
    assert np.max(np.abs(np.array(z_x) - np.array(zs))) < 1e-3 * DP.z_sat


def test_limiter_and_inverse_fixed_match_float():
    """Envelope and inverse against the float model on 20 000 random motions and forces in the envelope.

    The inverse is compared by the force its current makes (near the vertex, dF/dI ~ 0, the current
    itself is ill-conditioned): the 20-bit closed form leaves 0.04 N at most, 0.007 N typically (half
    a Q15.16 current LSB times dF/dI). (The inverse before the bracketed solve sometimes took a
    spurious root at the edge of [0, i_max], 2 N off: this many samples shows that.)
    """
    c = coefficients.damper_coeffs(DP)
    cc = binding._fill(binding.ffi.new("mrs_damper_coeffs_t *"), c)
    rng = np.random.default_rng(9)
    worst_f = 0.0
    errs = []
    for _ in range(20000):
        x, v = rng.uniform(-0.03, 0.03), rng.uniform(-1, 1)
        zeta = float(np.clip(np.sign(v) * rng.uniform(0.5, 1.0) if rng.random() < 0.8 else rng.uniform(-1, 1), -1, 1))
        xq, vq, zq = int(round(x * 2**24)), int(round(v * 2**20)), int(round(zeta * 2**30))
        z = zq / 2**30 * DP.z_sat
        q = binding.lib.mrs_damper_motion(cc, xq, vq, zq)
        X, V = 1000 * xq / 2**24, 1000 * vq / 2**20
        lo, hi = force_envelope(DP, X, V, z)
        lo_q, hi_q = binding.ffi.new("int32_t *"), binding.ffi.new("int32_t *")
        qp = binding.ffi.new("mrs_damper_quad_t *", q)
        binding.lib.mrs_damper_envelope(cc, qp, lo_q, hi_q)
        worst_f = max(worst_f, abs(lo_q[0] / Q - lo), abs(hi_q[0] / Q - hi))
        f = rng.uniform(lo, hi)
        i_fx = binding.lib.mrs_damper_inverse(cc, qp, int(round(f * Q))) / Q
        i_fl = current_for_force(DP, f, X, V, z)
        errs.append(abs(DP.force(X, V, z, i_fx) - DP.force(X, V, z, i_fl)))
    errs = np.array(errs)
    assert worst_f < 0.05  # N
    assert errs.max() < 0.06 and np.quantile(errs, 0.99) < 0.04 and np.median(errs) < 0.01, \
        (errs.max(), np.quantile(errs, 0.99), np.median(errs))


def test_closed_loop_fw_adrc_within_1_percent_of_float():
    from mrseat.simulate import Scenario, compare

    sc = Scenario(duration=30.0, seeds=1)
    res, _, _ = compare(sc, ["adrc-tuned", "fw-adrc"], progress=False, jobs=2)
    for m in ("aw_operator", "travel_rms"):
        a, b = res["adrc-tuned"][m]["mean"], res["fw-adrc"][m]["mean"]
        assert abs(b - a) <= 0.01 * a, (m, a, b)


def test_cli_design_and_headroom():
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "mrseat", "firmware", "design", "--law", "adrc", "--preset", "table3"],
                       capture_output=True, text=True)
    assert r.returncode == 0 and "adrc.l3" in r.stdout and "1374101802" in r.stdout
    r = subprocess.run([sys.executable, "-m", "mrseat", "firmware", "headroom", "--duration", "2"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    for state in ("adrc.xi3", "est.v0", "hyst.zeta", "out.current"):
        assert state in r.stdout
    r = subprocess.run([sys.executable, "-m", "mrseat", "firmware", "design", "--preset", "warp"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "unknown ADRC preset" in r.stderr


@given(q=st.tuples(st.integers(-(2**30), 2**30), st.integers(-(2**30), 2**30), st.integers(-(2**30), 2**30)),
       f=st.integers(-(2**31), 2**31 - 1))
@settings(max_examples=400, deadline=None)
def test_range_and_inverse_match_the_python_twin(q, f):
    """damper.c's range, limiter and inverse (normalised closed forms, exact divisions) equal fxcontrol's on any
    quadratic."""
    c = coefficients.damper_coeffs(DP)
    cc = binding._fill(binding.ffi.new("mrs_damper_coeffs_t *"), c)
    qq = binding.ffi.new("mrs_damper_quad_t *", q)
    rg = binding.ffi.new("mrs_damper_range_t *")
    binding.lib.mrs_damper_range(cc, qq, rg)
    want = twins.damper_range(c, q)
    assert (rg.lo, rg.hi, rg.i_lo, rg.i_hi, rg.f_imax) == want
    assert binding.lib.mrs_damper_inverse(cc, qq, f) == twins.damper_inverse(c, q, f)
    assert binding.lib.mrs_damper_inverse_in(cc, qq, rg, f) == twins.damper_inverse_in(c, q, want, f)
    assert 0 <= binding.lib.mrs_damper_inverse(cc, qq, f) <= c["i_max"]


@given(st.lists(st.integers(-(2**20), 2**20), min_size=2, max_size=400))
@settings(max_examples=200, deadline=None)
def test_hysteresis_state_stays_within_one(steps):
    """|zeta| <= 1 on any path (the with-branch's 32-bit relaxation relies on it), C equal to the twin."""
    c = coefficients.hysteresis_coeffs(DP)
    s = binding.ffi.new("mrs_hyst_t *")
    cc = binding._fill(binding.ffi.new("mrs_hyst_coeffs_t *"), c)
    twin = twins.FxHyst(c)
    x = 0
    for dx in steps:
        x = max(-(2**31), min(2**31 - 1, x + dx))
        z = binding.lib.mrs_hyst_update(s, cc, x)
        assert z == twin.update(x)
        assert -(2**30) <= z <= 2**30
