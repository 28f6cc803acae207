"""The cab floor of an unsuspended tractor driven over an ISO 8608 road (DOMAIN.md section 8).

An agricultural tractor has no primary suspension: the road reaches the cab
floor (the seat base) through the tyres and the rigid chassis. This module
turns a road profile into that floor motion with a linear bounce-pitch model:

- **road**: an ISO 8608 random profile of class A-H (``road.ISO8608_GD``) in
  the temporal form of the paper's Eq. (26) at the tractor's speed, one-sided
  PSD Gd(n0) n0^2 v / (f0^2 + f^2) [m^2/Hz], f0 = 0.01 Hz (``road.iso8608_psd``);
  one track under both axles (no roll);
- **tyre enveloping**: each tyre averages the profile over its contact length
  Lc [m] (a moving average in space, ``sinc(f Lc / v)`` in frequency: a
  low-pass in wavenumber that removes what a tyre cannot follow);
- **wheelbase filter**: the rear tyre meets the profile ``wheelbase / speed``
  seconds after the front one;
- **tyres**: point contacts of stiffness k and viscous damping c per axle
  (both tyres of the axle together), always in contact (linear);
- **chassis**: a rigid body of mass m and pitch inertia I with bounce z and
  pitch theta (nose up positive), its centre of gravity a = (1 - w_f) L behind
  the front axle for a static front-axle load share w_f;
- **floor**: the vertical motion of the floor point under the seat,
  ``seat_ahead_of_rear`` metres ahead of the rear axle: z_floor = z - d theta
  with d the seat's distance behind the centre of gravity.

Equations (q = [z, theta], u_f and u_r the enveloped profile at each axle)::

    m z''      = F_f + F_r,    I theta'' = a F_f - b F_r,
    F_f = k_f (u_f - z - a theta) + c_f (u_f' - z' - a theta'),
    F_r = k_r (u_r - z + b theta) + c_r (u_r' - z' + b theta').

The model is linear and time invariant, so the floor is computed exactly in
the frequency domain: a random-phase, Gaussian-amplitude synthesis of the road
spectrum (seeded), multiplied by the road-to-floor transfer function
:meth:`TractorParams.floor_response`, one inverse FFT. The record is periodic
over its length (no start-up transient of the tractor; the seat still starts
from rest, which the scenario's settle time leaves out). The seat's reaction
on the chassis is neglected (90 kg on several tonnes) and the tyres never lose
contact; both are stated assumptions of this model, not checks.

Presets (``mrseat/data/tractor_*.json``, one per ISO 5007 tractor class):
light (3 t, class 1), medium (5.5 t, class 2), heavy (9 t, class 3). Their
values lie inside DOMAIN.md section 8's ranges: rolling radial tyre stiffness
of 200-380 kN/m per front tyre and 320-600 kN/m per rear tyre, damping ratio
0.08 of each axle's static load (Lines and Murphy, "The stiffness of
agricultural tractor tyres", J. Terramechanics 28, 1991; Crolla, Horton and
Stayner, "Effect of tyre modelling on tractor ride vibration predictions",
J. agric. Engng Res. 47, 1990, measured rolling stiffnesses in this range and
found damping decreasing with speed), a 40 % front-axle load share, a pitch
dynamic index I / (m a b) of 0.9, contact lengths 0.2 and 0.3 m, and the seat
0.3 m ahead of the rear axle. Bounce and pitch then sit at 2.4-3.1 Hz, where
the ISO 5007 classes put their floor peaks.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .. import presets
from ..errors import InputError
from .road import ISO8608_GD, ISO8608_N0, Excitation, iso8608_psd

TRACTOR_FORMAT = "mrseat-tractor/1"


@dataclass(frozen=True)
class TractorParams:
    """Bounce-pitch tractor parameters (SI units).

    Attributes
    ----------
    mass : float
        chassis mass on the tyres [kg]
    dynamic_index : float
        pitch inertia / (mass a b) [-]; 1 decouples the axles
    wheelbase : float
        front to rear axle [m]
    front_share : float
        static front-axle load share w_f [-] (0..1)
    k_front, k_rear : float
        radial stiffness of each axle's two tyres [N/m]
    zeta_tyre : float
        tyre damping ratio on each axle's static load [-]
    contact_front, contact_rear : float
        tyre contact length [m] (enveloping)
    seat_ahead_of_rear : float
        seat (floor point) ahead of the rear axle [m]
    name : str
    """

    mass: float = 5500.0
    dynamic_index: float = 0.9
    wheelbase: float = 2.6
    front_share: float = 0.4
    k_front: float = 560e3
    k_rear: float = 840e3
    zeta_tyre: float = 0.08
    contact_front: float = 0.2
    contact_rear: float = 0.3
    seat_ahead_of_rear: float = 0.3
    name: str = "medium"

    def __post_init__(self):
        for f in ("mass", "dynamic_index", "wheelbase", "k_front", "k_rear"):
            v = getattr(self, f)
            if not (v > 0 and math.isfinite(v)):
                raise InputError(f"tractor parameter {f} must be positive, got {v}")
        if not 0.0 < self.front_share < 1.0:
            raise InputError(f"tractor front_share must be in (0, 1), got {self.front_share}")
        for f in ("zeta_tyre", "contact_front", "contact_rear"):
            v = getattr(self, f)
            if not (v >= 0 and math.isfinite(v)):
                raise InputError(f"tractor parameter {f} must be >= 0, got {v}")
        if not (0.0 <= self.seat_ahead_of_rear <= self.wheelbase):
            raise InputError("tractor seat_ahead_of_rear must lie between the axles")

    @classmethod
    def preset(cls, name_or_path: str | Path = "medium") -> "TractorParams":
        """A shipped preset (``light``, ``medium``, ``heavy``) or a preset file."""
        data = presets.load("tractor", name_or_path, TRACTOR_FORMAT)
        origin = str(name_or_path)
        p = data.get("parameters", {})
        kw = {k: presets.number(p, k, origin) for k in (
            "mass", "dynamic_index", "wheelbase", "front_share", "k_front", "k_rear", "zeta_tyre",
            "contact_front", "contact_rear", "seat_ahead_of_rear")}
        try:
            return cls(**kw, name=str(data.get("name", origin)))
        except ValueError as exc:
            raise presets.PresetError(f"{origin}: {exc}") from None

    def with_(self, **changes) -> "TractorParams":
        """A copy with some fields changed."""
        return replace(self, **changes)

    # -- derived ---------------------------------------------------------------
    @property
    def a(self) -> float:
        """Centre of gravity behind the front axle [m]."""
        return (1.0 - self.front_share) * self.wheelbase

    @property
    def b(self) -> float:
        """Centre of gravity ahead of the rear axle [m]."""
        return self.front_share * self.wheelbase

    @property
    def pitch_inertia(self) -> float:
        """[kg m^2]"""
        return self.dynamic_index * self.mass * self.a * self.b

    @property
    def seat_behind_cg(self) -> float:
        """Seat floor point behind the centre of gravity [m]."""
        return self.b - self.seat_ahead_of_rear

    def damping(self) -> tuple[float, float]:
        """Axle damping (c_f, c_r) [N s/m] from the damping ratio on each axle's static load."""
        mf = self.front_share * self.mass
        mr = (1.0 - self.front_share) * self.mass
        return (2.0 * self.zeta_tyre * math.sqrt(self.k_front * mf),
                2.0 * self.zeta_tyre * math.sqrt(self.k_rear * mr))

    def _matrices(self):
        a, b = self.a, self.b
        kf, kr = self.k_front, self.k_rear
        cf, cr = self.damping()
        M = np.diag([self.mass, self.pitch_inertia])
        K = np.array([[kf + kr, kf * a - kr * b], [kf * a - kr * b, kf * a * a + kr * b * b]])
        C = np.array([[cf + cr, cf * a - cr * b], [cf * a - cr * b, cf * a * a + cr * b * b]])
        return M, C, K

    def natural_frequencies(self) -> tuple[float, float]:
        """Undamped bounce/pitch mode frequencies [Hz], ascending."""
        M, _, K = self._matrices()
        w2 = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
        return tuple(float(math.sqrt(x) / (2 * math.pi)) for x in w2)

    def floor_response(self, f_hz, speed: float) -> np.ndarray:
        """Complex transfer function from the road profile under the front axle to the floor
        displacement under the seat [m/m] at frequencies ``f_hz`` [Hz], speed [m/s].

        Includes the tyre enveloping of both axles and the wheelbase delay.
        """
        if not (speed > 0 and math.isfinite(speed)):
            raise InputError(f"speed must be positive, got {speed}")
        f = np.asarray(f_hz, dtype=float)
        w = 2.0 * math.pi * f
        a, b, d = self.a, self.b, self.seat_behind_cg
        kf, kr = self.k_front, self.k_rear
        cf, cr = self.damping()
        m, inertia = self.mass, self.pitch_inertia
        ef = np.sinc(f * self.contact_front / speed)
        er = np.sinc(f * self.contact_rear / speed) * np.exp(-1j * w * self.wheelbase / speed)
        tf = (kf + 1j * w * cf) * ef  # front tyre force per unit profile (chassis held)
        tr = (kr + 1j * w * cr) * er
        # 2x2 dynamic stiffness D q = [tf + tr, a tf - b tr] solved in closed form per frequency
        d11 = -w * w * m + 1j * w * (cf + cr) + (kf + kr)
        d12 = 1j * w * (cf * a - cr * b) + (kf * a - kr * b)
        d22 = -w * w * inertia + 1j * w * (cf * a * a + cr * b * b) + (kf * a * a + kr * b * b)
        r1 = tf + tr
        r2 = a * tf - b * tr
        det = d11 * d22 - d12 * d12
        z = (d22 * r1 - d12 * r2) / det
        theta = (d11 * r2 - d12 * r1) / det
        return z - d * theta


def floor_psd(tractor: TractorParams, road_class: str, speed: float, f_hz) -> np.ndarray:
    """One-sided PSD of the floor acceleration [(m/s^2)^2/Hz] for an ISO 8608 road."""
    f = np.asarray(f_hz, dtype=float)
    h = np.abs(tractor.floor_response(f, speed)) ** 2
    return (2 * math.pi * f) ** 4 * h * iso8608_psd(f, road_class, speed)


def tractor_floor(tractor: TractorParams, road_class: str, speed: float, duration: float, fs: float,
                  seed: int = 0, f0: float = 0.01, n0: float = ISO8608_N0) -> Excitation:
    """The cab-floor displacement under the seat [m] for ``tractor`` at ``speed`` [m/s] on an ISO 8608
    road of ``road_class``, ``duration`` [s] sampled at ``fs`` [Hz] (seeded, see the module docstring)."""
    key = str(road_class).strip().upper()
    if key not in ISO8608_GD:
        raise InputError(f"unknown ISO 8608 road class {road_class!r}; use one of {', '.join(ISO8608_GD)}")
    if not (speed > 0 and math.isfinite(speed)):
        raise InputError(f"speed must be positive, got {speed}")
    if not (duration > 0 and math.isfinite(duration)) or not (fs > 0 and math.isfinite(fs)):
        raise InputError("duration and sample rate must be positive")
    n = int(round(duration * fs)) + 1
    rng = np.random.default_rng(seed)
    f = np.fft.rfftfreq(n, 1.0 / fs)
    df = fs / n
    g = iso8608_psd(f, key, speed, f0=f0, n0=n0)
    # Gaussian complex amplitudes X = sqrt(S df) (g1 + j g2): the component |X| cos(2 pi f t + arg X)
    # then has the mean square E|X|^2 / 2 = S df that the one-sided PSD S asks for (x n/2: irfft's scaling)
    spec = np.sqrt(g * df) * (rng.standard_normal(len(f)) + 1j * rng.standard_normal(len(f)))
    spec[0] = 0.0
    spec *= tractor.floor_response(f, speed)
    z = np.fft.irfft(spec * (n / 2.0), n)
    z -= z[0]
    return Excitation(z, fs, name=f"{tractor.name} tractor, ISO 8608 class {key} at {speed:g} m/s",
                      meta={"kind": "tractor", "tractor": tractor.name, "class": key, "speed": speed,
                            "seed": seed, "f0": f0, "n0": n0, "Gd": ISO8608_GD[key],
                            "modes_hz": list(tractor.natural_frequencies())}, moving_start=True)
