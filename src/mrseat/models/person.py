"""The seated person as measured: a mass on a spring and damper at about 5 Hz, and a mass that moves with the seat.

Fairley and Griffin (1989, "The apparent mass of the seated human body: vertical vibration", J. Biomech.
22, 81-94; the model as Griffin gives it in the Biomedical Engineering and Design Handbook, ch. 11) measured
the apparent mass of 60 people (24 men, 24 women, 12 children) on a rigid seat, legs moving with it, and
represented it, normalised by its value at 0.5 Hz, by one mass on a spring and damper with a natural
frequency of 5 Hz (31.4 rad/s) and a damping ratio of 0.475, plus a second mass on the seat platform: the
part of the torso and legs that does not move relative to the seat. (DOMAIN.md section 10; Table 4's body,
k1 105 kN/m and c1 550 N s/m on 80 kg, is a 5.8 Hz mode with a damping ratio of 0.095, five times less damped.)

The model here (a person preset, ``mrseat/data/person_<name>.json``, format ``mrseat-person/1``), for an
operator of body mass M [kg]:

- the **supported mass** on the seat, ``supported_fraction`` M: what the apparent mass is at 0.5 Hz (the rest
  of the body, the lower legs and feet, rests on the floor); 0.75 by default, the usual share for an upright
  posture with the feet on the cab floor -- an assumption, stated in the file;
- of it, ``rigid_fraction`` moves with the seat surface (m0): 0.15 by default, the share that makes the
  normalised apparent mass fall to about 0.27 at 20 Hz and peak at about 1.4 near 5 Hz, the shape of Fairley
  and Griffin's mean (an assumption fitted to that shape, stated in the file);
- the rest (m1) on a spring and damper of natural frequency ``frequency`` [Hz] and damping ratio
  ``damping_ratio`` [-]: k1 = m1 (2 pi f)^2, c1 = 2 zeta m1 (2 pi f).

Every operator mass scales the masses, stiffness and damping together (the same normalised apparent mass),
as :meth:`mrseat.models.seat.SeatParams.with_operator_mass` does. :func:`apparent_mass` and :func:`transmissibility`
give the model's frequency response for the checks (``tests/models/test_person.py``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import presets
from ..errors import InputError

PERSON_FORMAT = "mrseat-person/1"


@dataclass(frozen=True)
class PersonParams:
    """A seated-person model (module docstring); masses follow the operator.

    Attributes
    ----------
    supported_fraction : float
        the share of the body mass the seat carries [-]
    rigid_fraction : float
        the share of the supported mass that moves with the seat surface [-]
    frequency : float
        the body mode's natural frequency [Hz]
    damping_ratio : float
        the body mode's damping ratio [-]
    name : str
        preset name
    """

    supported_fraction: float = 0.75
    rigid_fraction: float = 0.15
    frequency: float = 5.0
    damping_ratio: float = 0.475
    name: str = "seated"

    def __post_init__(self):
        checks = (("supported_fraction", 0.3, 1.0), ("rigid_fraction", 0.0, 0.8), ("frequency", 1.0, 20.0),
                  ("damping_ratio", 0.01, 2.0))
        for f, lo, hi in checks:
            v = getattr(self, f)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi):
                raise InputError(f"person parameter {f} must be in [{lo:g}, {hi:g}], got {v!r}")

    @classmethod
    def preset(cls, name_or_path: str | Path = "seated") -> "PersonParams":
        """A shipped person preset (``seated``) or a preset file."""
        data = presets.load("person", name_or_path, PERSON_FORMAT)
        origin = str(name_or_path)
        p = data.get("parameters", {})
        n = lambda k: presets.number(p, k, origin)  # noqa: E731
        try:
            return cls(supported_fraction=n("supported_fraction"), rigid_fraction=n("rigid_fraction"),
                       frequency=n("frequency"), damping_ratio=n("damping_ratio"), name=str(data.get("name", origin)))
        except InputError as exc:
            raise presets.PresetError(f"{origin}: {exc}") from None

    def parts(self, mass: float) -> tuple[float, float, float, float]:
        """``(m0, m1, k1, c1)`` for an operator of ``mass`` [kg]: [kg, kg, N/m, N s/m]."""
        if not (isinstance(mass, (int, float)) and math.isfinite(mass) and mass > 0):
            raise InputError(f"operator mass must be positive, got {mass!r}")
        sup = self.supported_fraction * mass
        m0 = self.rigid_fraction * sup
        m1 = sup - m0
        w = 2.0 * math.pi * self.frequency
        return m0, m1, m1 * w * w, 2.0 * self.damping_ratio * m1 * w


def apparent_mass(m0: float, m1: float, k1: float, c1: float, f_hz) -> np.ndarray:
    """The complex apparent mass [kg] F/a of the model on a rigid seat moving at ``f_hz`` [Hz]:
    m0 + m1 (k1 + j w c1) / (k1 - w^2 m1 + j w c1)."""
    w = 2.0 * np.pi * np.asarray(f_hz, dtype=float)
    return m0 + m1 * (k1 + 1j * w * c1) / (k1 - w * w * m1 + 1j * w * c1)


def transmissibility(m1: float, k1: float, c1: float, f_hz) -> np.ndarray:
    """The complex transmissibility [-] from the seat to the body mass m1: (k1 + j w c1) / (k1 - w^2 m1 + j w c1)."""
    w = 2.0 * np.pi * np.asarray(f_hz, dtype=float)
    return (k1 + 1j * w * c1) / (k1 - w * w * m1 + 1j * w * c1)
