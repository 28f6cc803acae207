"""The seated person against measured people (issue 26, DOMAIN.md section 10).

Fairley and Griffin (1989, J. Biomech. 22, 81-94; in M. J. Griffin's chapter of the Biomedical Engineering and
Design Handbook, vol. 1, ch. 11): the mean normalised apparent mass of 60 seated people (legs moving with the
seat) is unity at 0.5 Hz, peaks at about 1.4-1.5 between 4 and 5 Hz with a phase lag of some 30-50 degrees there,
and falls to below half of its static value by 20 Hz; one mass on a spring and damper at 5 Hz with a damping
ratio of 0.475, plus a mass moving with the seat, represents it. The checks below compute the shipped model's
apparent mass and transmissibility over 0.5-20 Hz and hold them to those values, for the three operators of the
studies; and they show Table 4's body (80 kg on 105 kN/m and 550 N s/m) is not a measured person.
"""
import json

import numpy as np
import pytest
from mrseat.errors import InputError
from mrseat.models.person import PersonParams, apparent_mass, transmissibility
from mrseat.models.seat import SeatParams

F = np.linspace(0.5, 20.0, 391)  # [Hz], 0.05 Hz apart


def _normalised(m0, m1, k1, c1):
    m = apparent_mass(m0, m1, k1, c1, F)
    return np.abs(m) / np.abs(m[0]), np.degrees(np.angle(m))


@pytest.mark.parametrize("mass", [55.0, 80.0, 98.0])
def test_apparent_mass_is_that_of_measured_people(mass):
    p = PersonParams.preset("seated")
    m0, m1, k1, c1 = p.parts(mass)
    n, phase = _normalised(m0, m1, k1, c1)
    k = int(np.argmax(n))
    assert 4.0 <= F[k] <= 5.0, F[k]  # the peak between 4 and 5 Hz
    assert 1.3 <= n[k] <= 1.6, n[k]  # of about 1.4-1.5 times the static value
    at5 = int(np.searchsorted(F, 5.0))
    assert -50.0 <= phase[at5] <= -30.0, phase[at5]
    assert n[-1] < 0.5  # below half by 20 Hz
    assert abs(phase[0]) < 5.0  # the body moves with the seat at 0.5 Hz
    # the static value is the supported mass: 75 % of the body
    assert np.abs(apparent_mass(m0, m1, k1, c1, [0.0]))[0] == pytest.approx(0.75 * mass)


def test_the_body_mode_is_5_hz_with_a_damping_ratio_of_0_475():
    p = PersonParams.preset("seated")
    _, m1, k1, c1 = p.parts(80.0)
    assert np.sqrt(k1 / m1) / (2 * np.pi) == pytest.approx(5.0)
    assert c1 / (2 * np.sqrt(k1 * m1)) == pytest.approx(0.475)
    t = np.abs(transmissibility(m1, k1, c1, F))
    k = int(np.argmax(t))
    assert 4.0 <= F[k] <= 5.0 and 1.4 <= t[k] <= 1.6, (F[k], t[k])  # a well-damped mode
    assert t[-1] < 0.5


def test_table4_body_is_not_a_measured_person():
    n, _ = _normalised(0.0, 80.0, 105e3, 550.0)
    assert n.max() > 3.0  # rings: five times less damped
    assert 5.5 < F[int(np.argmax(n))] < 6.0


def test_the_seat_carries_the_person_model():
    m0, m1, k1, c1 = PersonParams.preset("seated").parts(98.0)
    seat = SeatParams.preset("air").with_person(m0, m1, k1, c1, 98.0, "seated")
    assert seat.m1 == pytest.approx(m1) and seat.k1 == pytest.approx(k1) and seat.c1 == pytest.approx(c1)
    assert seat.suspended_mass() == pytest.approx(seat.ms + seat.cushion_mass + 0.75 * 98.0)  # the supported body


@pytest.mark.parametrize("field, value", [("damping_ratio", 0.0), ("frequency", "five"), ("rigid_fraction", 1.5),
                                          ("supported_fraction", float("nan"))])
def test_a_bad_person_file_is_refused_in_one_line(tmp_path, field, value):
    doc = {"format": "mrseat-person/1", "name": "bad", "parameters": {
        "supported_fraction": {"value": 0.75}, "rigid_fraction": {"value": 0.15}, "frequency": {"value": 5.0},
        "damping_ratio": {"value": 0.475}}}
    doc["parameters"][field] = {"value": value}
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc, allow_nan=True))
    with pytest.raises(InputError) as e:
        PersonParams.preset(str(path))
    assert "\n" not in str(e.value) and field in str(e.value)
