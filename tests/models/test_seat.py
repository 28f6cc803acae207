import math

import numpy as np
import pytest
from mrseat.models.seat import SeatParams


def analytic_frequencies(m1, ms, k1, ks):
    # det(K - w^2 M) = 0 for the 2-DOF chain ground-ks-ms-k1-m1
    a = m1 * ms
    b = -(k1 * ms + (k1 + ks) * m1)
    c = k1 * ks
    d = math.sqrt(b * b - 4 * a * c)
    w2 = sorted(((-b - d) / (2 * a), (-b + d) / (2 * a)))
    return [math.sqrt(x) / (2 * math.pi) for x in w2]


def test_table4_preset():
    s = SeatParams.preset("table4")
    assert (s.m1, s.ms, s.c1, s.k1, s.ks) == (80.0, 10.0, 550.0, 105000.0, 12350.0)
    assert not s.end_stops


def test_natural_frequencies_against_closed_form():
    s = SeatParams()
    f1, f2 = s.natural_frequencies()
    e1, e2 = analytic_frequencies(s.m1, s.ms, s.k1, s.ks)
    assert f1 == pytest.approx(e1, rel=1e-10)
    assert f2 == pytest.approx(e2, rel=1e-10)
    assert 1.7 < f1 < 1.9  # about 1.8 Hz seat mode


def test_free_vibration_frequency_from_discrete_model():
    # undamped free vibration through the exact discrete model; FFT peak = analytic mode
    s = SeatParams(c1=0.0)
    fs = 1000.0
    Phi, *_ = s.discretize(1 / fs)
    x = np.array([0.01, 0.01, 0.0, 0.0])
    out = []
    for _ in range(2**16):
        x = Phi @ x
        out.append(x[1])
    spec = np.abs(np.fft.rfft(np.array(out) * np.hanning(len(out))))
    f = np.fft.rfftfreq(len(out), 1 / fs)
    peak = f[np.argmax(spec)]
    assert peak == pytest.approx(analytic_frequencies(s.m1, s.ms, s.k1, s.ks)[0], abs=2 * fs / len(out))


@pytest.mark.parametrize("m", [55.0, 80.0, 98.0])
def test_operator_mass_presets_keep_body_mode(m):
    s = SeatParams().with_operator_mass(m)
    assert s.m1 == m
    assert math.sqrt(s.k1 / s.m1) == pytest.approx(math.sqrt(105000 / 80), rel=1e-12)


def test_discretize_consistency():
    # a held force over two half steps equals one full step
    s = SeatParams()
    P1, Gz1, Gv1, Gf1 = s.discretize(1e-3)
    P2, Gz2, Gv2, Gf2 = s.discretize(5e-4)
    x = np.array([0.001, 0.002, 0.1, -0.2])
    z0, v0, F = 0.003, 0.5, 120.0
    one = P1 @ x + Gz1 * z0 + Gv1 * v0 + Gf1 * F
    half = P2 @ x + Gz2 * z0 + Gv2 * v0 + Gf2 * F
    two = P2 @ half + Gz2 * (z0 + v0 * 5e-4) + Gv2 * v0 + Gf2 * F
    assert np.allclose(one, two, rtol=1e-10, atol=1e-13)


def test_bad_seat():
    with pytest.raises(ValueError):
        SeatParams(m1=-1)
    with pytest.raises(ValueError):
        SeatParams().with_operator_mass(0)


def test_expm_exact_matches_scipy():
    from mrseat.models.seat import expm_exact
    from scipy.linalg import expm

    rng = np.random.default_rng(0)
    for scale in (1e-3, 0.3, 3.0, 40.0):
        M = rng.normal(0, scale, (7, 7))
        assert np.allclose(expm_exact(M), expm(M), rtol=1e-12, atol=1e-14 * np.abs(expm(M)).max())
    A, _ = SeatParams().state_space()
    assert np.allclose(expm_exact(A * 2.5e-4), expm(A * 2.5e-4), rtol=1e-13, atol=1e-16)
