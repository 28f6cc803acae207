"""The cab floor of the tractor model: spectrum, modes, wheelbase filter, independence from the synthesis rate."""
import math

import numpy as np
import pytest
from mrseat import metrics
from mrseat.models.tractor import TractorParams, floor_psd, tractor_floor
from scipy import signal


@pytest.mark.parametrize("name", ["light", "medium", "heavy"])
def test_presets_are_in_the_documented_ranges(name):
    t = TractorParams.preset(name)
    f_bounce, f_pitch = t.natural_frequencies()
    assert 2.0 < f_bounce < 4.0 and 2.0 < f_pitch < 4.0  # DOMAIN.md section 8: bounce 2-4 Hz
    assert 2.0 <= t.wheelbase <= 3.0 and 0.2 <= t.contact_front <= 0.3
    assert 2000 <= t.mass <= 9000


def test_floor_spectrum_matches_the_model():
    """Welch PSD of the synthesised floor acceleration against the analytic road-to-floor PSD."""
    t = TractorParams.preset("medium")
    fs = 500.0
    ex = tractor_floor(t, "C", 4.0, 600.0, fs, seed=3)
    a = np.diff(ex.z0, 2) * fs * fs
    f, S = signal.welch(a, fs=fs, nperseg=int(20 * fs))
    band = (f > 1.0) & (f < 8.0)
    ratio = np.sum(S[band]) / np.sum(floor_psd(t, "C", 4.0, f[band]))
    assert ratio == pytest.approx(1.0, abs=0.08)


def test_floor_does_not_depend_on_the_synthesis_rate():
    t = TractorParams.preset("medium")
    aw = []
    for fs in (1000.0, 4000.0):
        vals = []
        for seed in range(4):
            ex = tractor_floor(t, "D", 3.0, 60.0, fs, seed=seed)
            vals.append(metrics.aw(np.diff(ex.z0, 2) * fs * fs, fs))
        aw.append(np.mean(vals))
    assert aw[1] == pytest.approx(aw[0], rel=0.05)
    assert 1.0 < aw[0] < 2.5  # a realistic floor (DOMAIN.md section 8: ISO 5007 floors 1-2 m/s^2)


def test_wheelbase_filter_has_its_notches():
    """With the seat over the centre of gravity and equal axles, bounce alone moves the floor: the
    response vanishes where the wheelbase is an odd number of half wavelengths."""
    t = TractorParams.preset("medium").with_(front_share=0.5, k_front=700e3, k_rear=700e3,
                                              contact_front=0.0, contact_rear=0.0, seat_ahead_of_rear=1.3)
    v = 3.0
    f_notch = v / (2 * t.wheelbase)
    h = np.abs(t.floor_response([f_notch, 1.5 * f_notch], v))
    assert h[0] < 1e-9 * h[1]


def test_bad_parameters_are_refused():
    with pytest.raises(ValueError, match="front_share"):
        TractorParams(front_share=1.2)
    with pytest.raises(ValueError, match="mass"):
        TractorParams(mass=-1)
    with pytest.raises(ValueError, match="road class"):
        tractor_floor(TractorParams(), "Z", 3.0, 1.0, 1000.0)
    with pytest.raises(ValueError, match="speed"):
        TractorParams().floor_response([1.0], math.nan)
