import math

import pytest
from hypothesis import given
from hypothesis import strategies as st
from mrseat.controllers import ControlContext, UnknownControllerError, make, names
from mrseat.controllers.laws import ADRCLaw
from mrseat.controllers.limiter import SemiActiveLimiter
from mrseat.models.bouc_wen import BoucWenParams
from mrseat.models.seat import SeatParams

DP = BoucWenParams.preset()


@given(f=st.floats(-5000, 5000), x=st.floats(-0.03, 0.03), v=st.floats(-0.5, 0.5),
       z=st.floats(-20.25, 20.25))
def test_limiter_is_dissipative_and_inside_envelope(f, x, v, z):
    lim = SemiActiveLimiter(DP)
    out = lim.limit(f, x, v, z)
    lo, hi = lim.envelope(x, v, z)
    assert lo - 1e-9 <= out <= hi + 1e-9
    # a demand that opposes the motion is achievable only as the minimum force
    if f * v <= 0:
        assert out == pytest.approx(min(max(0.0, lo), hi))


class _S:
    """Minimal sensor reading for a law."""

    def __init__(self, **kw):
        self.__dict__.update(kw)


def test_adrc_observer_tracks_double_integrator_with_disturbance():
    # y'' = f + b0 u with a constant f, u = 0: the observer finds f
    T = 5e-4
    law = ADRCLaw(b0=100.0, w0=200.0, wc=20.0, sensing="ideal")
    law.reset(ControlContext(T, DP, SeatParams()))
    f_true = 3.0  # m/s^2
    y, v = 0.0, 0.0
    for _ in range(4000):
        law.demand(_S(zs=y, vs=v))
        law.commit(0.0)  # no control reaches the plant
        y += v * T + 0.5 * f_true * T * T
        v += f_true * T
    assert law.disturbance == pytest.approx(f_true, rel=1e-3)


def test_adrc_closed_loop_regulates_ideal_plant():
    # with an unconstrained actuator the ADRC makes y'' = -kp y - kd y' despite the disturbance
    T = 5e-4
    law = ADRCLaw(b0=100.0, w0=200.0, wc=20.0, sensing="ideal")
    law.reset(ControlContext(T, DP, SeatParams()))
    y, v = 0.01, 0.0
    for k in range(8000):
        F = law.demand(_S(zs=y, vs=v))
        law.commit(F)
        u = -F / 1000.0
        acc = 2.0 + 100.0 * u  # disturbance 2 m/s^2, true b = 100
        y += v * T + 0.5 * acc * T * T
        v += acc * T
    assert abs(y) < 1e-4


def test_pid_antiwindup_keeps_integrator_bounded():
    from mrseat.controllers.laws import PIDLaw

    law = PIDLaw(sensing="ideal")
    law.reset(ControlContext(5e-4, DP, SeatParams()))
    for _ in range(20000):  # constant offset for 10 s, the limiter lets nothing through
        law.demand(_S(zs=0.02, vs=0.0))
        law.commit(0.0)
    # without anti-windup the integrator would hold ki * 0.02 * 10 = 12 kN; back-calculation
    # settles where ki e = (u - u_applied) / Tt, i.e. the unsaturated output u = Tt ki e
    assert law._u == pytest.approx(law.t_t * law.ki * -0.02, rel=1e-3)
    assert abs(law._i) < 3.0


@pytest.mark.parametrize("name", [n for n in names() if n not in ("passive-<I>", "passive-best", "passive-ref", "preview-limit")] + ["passive-0.7"])
def test_every_named_controller_runs(name):
    from mrseat.models.plant import Plant
    from mrseat.models.road import iso8608

    c = make(name)
    ctx = ControlContext(5e-4, DP, SeatParams())
    c.reset(ctx)
    p = Plant(iso8608("C", 10, 0.5, 2000, seed=0))
    s = p.state_output()
    for _ in range(900):
        cmd = c.step(s)
        assert 0.0 <= cmd.current <= DP.current_max
        s = p.step(cmd.current, 5e-4, cmd.force)
    assert math.isfinite(s.a1)


def test_unknown_controller():
    with pytest.raises(UnknownControllerError, match="unknown controller 'nope'"):
        make("nope")
    with pytest.raises(UnknownControllerError, match="current must be in"):
        make("passive-9")
