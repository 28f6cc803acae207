"""The exact inverse and the limits: a damper only dissipates; the preview limit is not beaten."""
import numpy as np
import pytest
from mrseat.controllers import make
from mrseat.controllers.optimal import lqr_gain, wk_state_space
from mrseat.metrics import wk_weighting
from mrseat.models.seat import SeatParams
from mrseat.scenario import Scenario
from mrseat.simulate import compare, evaluate_run, run_closed_loop

SEMI_ACTIVE = ("passive", "passive-1.5", "skyhook", "skyhook-exact", "groundhook-exact", "hybrid", "pid-exact",
               "adrc-tuned", "adrc-tuned-exact", "onoff-skyhook", "fw-adrc", "fw-pid")


@pytest.mark.parametrize("preset", ["tractor", "paper", "iso5007-2"])
def test_the_damper_dissipates_for_every_controller(preset):
    """Net power from the seat into the damper over a run is positive for every semi-active controller,
    with the exact inverse too (it picks the current, the damper's own physics does the rest)."""
    sc = Scenario.from_preset(preset, duration=3.0).validate()
    for name in SEMI_ACTIVE + ("clipped-lqr",):
        m = evaluate_run(sc, run_closed_loop(sc, make(name), 7))
        assert m["damper_power"] > 0.0, (preset, name, m["damper_power"])


def test_an_ideal_actuator_can_put_power_in():
    sc = Scenario.paper(duration=3.0).validate()
    m = evaluate_run(sc, run_closed_loop(sc, make("active-skyhook"), 7))
    assert m["damper_power_in"] > 5.0  # W: the active bound injects; a damper cannot


def test_exact_inverse_bypasses_the_driver_lag():
    sc = Scenario.from_preset("tractor", duration=0.5, ideal=("sensors",)).validate()
    h_exact = run_closed_loop(sc, make("skyhook-exact"), 0)
    h_an = run_closed_loop(sc, make("skyhook"), 0)
    # with a 10 ms lag the analytic chain's fluid current trails its command; the exact one's does not
    assert np.allclose(h_exact["current"][1:], np.clip(h_exact["current"][1:], 0, 1.5))
    assert not np.array_equal(h_exact["current"], h_an["current"])


def test_wk_state_space_is_the_weighting():
    A, B, C, D = wk_state_space()
    f = np.array([0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 40.0])
    s = 2j * np.pi * f
    h = np.array([(C @ np.linalg.solve(si * np.eye(len(A)) - A, B))[0, 0] + D for si in s])
    assert np.allclose(np.abs(h), wk_weighting(f), rtol=1e-9)


def test_lqr_gain_stabilises_and_refuses_bad_weights():
    K = lqr_gain(SeatParams(), 1e-6, 100.0)
    assert K.shape == (12,) and np.all(np.isfinite(K))
    assert lqr_gain(SeatParams(), 1e-6, 100.0, floor_hz=2.5, floor_zeta=0.1).shape == (14,)
    with pytest.raises(ValueError, match="LQR weights"):
        lqr_gain(SeatParams(), 0.0, 1.0)


@pytest.mark.slow
@pytest.mark.parametrize("preset", ["tractor", "iso5007-2"])
def test_no_semi_active_row_beats_the_preview_limit(preset):
    """The preview limit (the current profile optimised knowing the floor, through the plant itself) is at least
    as good as every semi-active row on the same floor, the tuned clipped LQR included, up to 2 %: a local
    optimiser's best over windows is a lower estimate of the true limit (measured: on ISO 5007 class 2 the
    clipped LQR tuned for the case comes 1.7 % below it; docs/seat.md)."""
    sc = Scenario.from_preset(preset, duration=6.0, seeds=1)
    rows = ["passive", "passive-best", "passive-max", "skyhook-lc", "sky-adapt", "fw-sky-adapt", "clipped-lqr"]
    res, _, _ = compare(sc, rows + ["preview-limit"], jobs=2, progress=False)
    lim = res["preview-limit"]["aw_operator"]["mean"]
    assert res["preview-limit"]["stop_hits"]["mean"] == 0
    for n in rows:
        assert lim <= 1.02 * res[n]["aw_operator"]["mean"], (preset, n, lim, res[n]["aw_operator"]["mean"])
