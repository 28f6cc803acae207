import numpy as np
import pytest
from mrseat.models import road
from scipy.signal import welch


def _band_ratios(z, fs, target, bands):
    f, P = welch(z, fs=fs, nperseg=int(40 * fs))
    out = []
    for lo, hi in bands:
        m = (f >= lo) & (f < hi)
        out.append(P[m].mean() / target(f[m]).mean())
    return out


BANDS = [(0.5, 1.0), (1.0, 2.0), (2.0, 4.0), (4.0, 7.0), (7.0, 10.0)]


@pytest.mark.parametrize("cls, speed", [("C", 10.0), ("A", 5.0), ("E", 20.0)])
def test_iso8608_psd_within_15_percent(cls, speed):
    fs = 200.0
    # average over seeds so the check tests the generator, not one realisation
    ratios = np.mean([_band_ratios(road.iso8608(cls, speed, 600, fs, seed=s).z0, fs,
                                   lambda f: road.iso8608_psd(f, cls, speed), BANDS) for s in range(3)], axis=0)
    assert np.all(np.abs(ratios - 1) < 0.15), ratios


def test_iso8608_class_c_level():
    # Gd(n0) = 256e-6 m^3: the paper's G0 = 2.56e-4
    assert road.ISO8608_GD["C"] == 2.56e-4
    assert road.iso8608_psd(1.0, "C", 10.0) == pytest.approx(2.56e-4 * 0.01 * 10 / (1 + 1e-4))


def test_iso8608_seeded():
    a = road.iso8608("C", 10, 5, 2000, seed=7).z0
    b = road.iso8608("C", 10, 5, 2000, seed=7).z0
    c = road.iso8608("C", 10, 5, 2000, seed=8).z0
    assert np.array_equal(a, b) and not np.array_equal(a, c)


@pytest.mark.parametrize("cls", [1, 2, 3])
def test_iso5007_psd(cls):
    fs = 200.0
    e = road.iso5007(cls, 600, fs, seed=1)
    a = e.acceleration()
    fhp, flp, _ = road.ISO5007_CLASSES[cls]
    r = _band_ratios(a, fs, lambda f: road.iso5007_psd(f, cls), [(fhp - 0.3, flp + 0.3)])
    assert abs(r[0] - 1) < 0.1


def test_sweep_and_bump():
    s = road.sine_sweep(0.01, 0.5, 5.0, 20.0, 1000)
    assert np.max(np.abs(s.z0)) <= 0.01 + 1e-12
    b = road.bump(0.05, 0.5, 2.0, 2.0, 1000, t_start=0.5)
    assert np.max(b.z0) == pytest.approx(0.05, rel=1e-3)
    assert b.z0[0] == 0.0 and b.z0[-1] == 0.0


def test_bad_inputs():
    with pytest.raises(ValueError, match="road class"):
        road.iso8608("Z", 10, 1, 100)
    with pytest.raises(ValueError, match="speed"):
        road.iso8608("C", -1, 1, 100)
    with pytest.raises(ValueError, match="floor class"):
        road.iso5007(4, 1, 100)
    with pytest.raises(ValueError, match="duration"):
        road.iso8608("C", 10, 0, 100)
