"""Base (cab-floor) excitations: ISO 8608 road, ISO 5007 floor, sine sweep, bump.

Every generator returns an :class:`Excitation`: the base displacement z0 [m]
sampled at ``fs`` [Hz]. Between samples the plant treats z0 as linear in time
(so the base velocity is piecewise constant), which is how a sampled profile
drives a continuous model.

ISO 8608 road (DOMAIN.md section 3, the corrected paper Eq. 26)::

    z' = -2 pi f0 z + 2 pi n0 sqrt(Gd(n0) v) w(t)

with n0 = 0.1 cycle/m, Gd(n0) the class geometric mean, v the speed [m/s] and
w white noise of one-sided PSD 1. Its temporal one-sided PSD is
Gd n0^2 v / (f0^2 + f^2), i.e. ISO's Gd(n0) n0^2 v / f^2 above the cut-off f0
(paper: 0.01 Hz). The exact discrete update with the noise held over a step Dt
is used: z[k+1] = e^(-a Dt) z[k] + (b/a)(1 - e^(-a Dt)) w[k],
w[k] ~ N(0, 1/(2 Dt)).

ISO 5007 floor (DOMAIN.md section 2, marked *check* there: implemented as
written, not verified against the standard's text): floor acceleration PSD
P |HP8(f_hp)|^2 |LP8(f_lp)|^2 [(m/s^2)^2/Hz], 8th-order Butterworth
magnitudes, synthesised by random-phase inverse FFT and integrated twice in
the frequency domain.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError

#: ISO 8608 geometric-mean Gd(n0) at n0 = 0.1 cycle/m [m^3]
ISO8608_GD = {
    "A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6,
    "E": 4096e-6, "F": 16384e-6, "G": 65536e-6, "H": 262144e-6,
}
ISO8608_N0 = 0.1  # reference spatial frequency [cycle/m]

#: ISO 5007 floor input classes: (f_hp [Hz], f_lp [Hz], P [(m/s^2)^2/Hz])
ISO5007_CLASSES = {1: (3.0, 3.5, 9.25), 2: (2.1, 2.6, 7.22), 3: (1.95, 2.45, 5.85)}


@dataclass
class Excitation:
    """A sampled base displacement.

    Attributes
    ----------
    z0 : ndarray
        base displacement [m], sample k at time k/fs
    fs : float
        sample rate [Hz]
    name : str
        short description for reports
    meta : dict
        generator parameters
    moving_start : bool
        the floor is already moving at t = 0 (a floor record, a synthesised floor spectrum): the plant starts
        with the seat moving with it (:meth:`start_velocity`), so nothing jumps at the first sample; False
        for an input that starts from rest or has no meaningful velocity at a sample (the ISO 8608 road fed
        to the seat base: a white velocity)
    """

    z0: np.ndarray
    fs: float
    name: str = "excitation"
    meta: dict = field(default_factory=dict)
    moving_start: bool = False

    def __post_init__(self):
        self.z0 = np.ascontiguousarray(self.z0, dtype=float)
        if self.z0.ndim != 1 or len(self.z0) < 2:
            raise InputError("an excitation needs at least two samples")
        if not np.all(np.isfinite(self.z0)):
            raise InputError("excitation contains non-finite samples")
        if self.fs <= 0:
            raise InputError("excitation sample rate must be positive")

    @property
    def duration(self) -> float:
        """Length [s] (time of the last sample)."""
        return (len(self.z0) - 1) / self.fs

    def start_velocity(self) -> float:
        """The floor's velocity at t = 0 [m/s]: that of the first interval when :attr:`moving_start`, else 0."""
        return float((self.z0[1] - self.z0[0]) * self.fs) if self.moving_start else 0.0

    def velocity(self) -> np.ndarray:
        """Piecewise-constant base velocity [m/s] of each interval (length N-1)."""
        return np.diff(self.z0) * self.fs

    def acceleration(self) -> np.ndarray:
        """Base acceleration [m/s^2] at the inner samples (length N-2), central difference."""
        return np.diff(self.z0, 2) * self.fs**2


def _check_duration_fs(duration: float, fs: float):
    if not (duration > 0 and math.isfinite(duration)):
        raise InputError(f"duration must be positive, got {duration}")
    if not (fs > 0 and math.isfinite(fs)):
        raise InputError(f"sample rate must be positive, got {fs}")


def iso8608_psd(f_hz, road_class: str, speed: float, f0: float = 0.01, n0: float = ISO8608_N0):
    """One-sided temporal PSD of the road displacement [m^2/Hz] at frequency f [Hz]."""
    gd = ISO8608_GD[_road_class(road_class)]
    f = np.asarray(f_hz, dtype=float)
    return gd * n0**2 * speed / (f0**2 + f**2)


def _road_class(c: str) -> str:
    key = str(c).strip().upper()
    if key not in ISO8608_GD:
        raise InputError(f"unknown ISO 8608 road class {c!r}; use one of {', '.join(ISO8608_GD)}")
    return key


def iso8608(road_class: str, speed: float, duration: float, fs: float, seed: int = 0,
            f0: float = 0.01, n0: float = ISO8608_N0) -> Excitation:
    """ISO 8608 random road of class A-H at ``speed`` [m/s], filtered white noise.

    Parameters
    ----------
    road_class : {'A', ..., 'H'}
    speed : float
        vehicle speed [m/s], > 0
    duration : float
        [s]
    fs : float
        sample rate [Hz]
    seed : int
        seed of numpy's default generator
    f0 : float
        low cut-off [Hz] (paper: 0.01 Hz)
    n0 : float
        reference spatial frequency [cycle/m]
    """
    key = _road_class(road_class)
    if not (speed > 0 and math.isfinite(speed)):
        raise InputError(f"speed must be positive, got {speed}")
    _check_duration_fs(duration, fs)
    n = int(round(duration * fs)) + 1
    dt = 1.0 / fs
    a = 2 * math.pi * f0
    b = 2 * math.pi * n0 * math.sqrt(ISO8608_GD[key] * speed)
    ea = math.exp(-a * dt)
    gain = (b / a) * (1.0 - ea)
    w = np.random.default_rng(seed).standard_normal(n - 1) * math.sqrt(1.0 / (2 * dt))
    # z[k+1] = ea z[k] + gain w[k]: a first-order IIR filter
    from scipy.signal import lfilter

    z = np.empty(n)
    z[0] = 0.0
    z[1:] = lfilter([gain], [1.0, -ea], w)
    return Excitation(z, fs, name=f"ISO 8608 class {key} at {speed:g} m/s",
                      meta={"kind": "iso8608", "class": key, "speed": speed, "seed": seed,
                            "f0": f0, "n0": n0, "Gd": ISO8608_GD[key]})


def _butter_mag2(f, fc, order, kind):
    r = (f / fc) ** (2 * order)
    return r / (1.0 + r) if kind == "hp" else 1.0 / (1.0 + r)


def iso5007_psd(f_hz, floor_class: int):
    """ISO 5007 floor acceleration PSD [(m/s^2)^2/Hz] for class 1, 2 or 3."""
    fhp, flp, P = ISO5007_CLASSES[_floor_class(floor_class)]
    f = np.asarray(f_hz, dtype=float)
    return P * _butter_mag2(f, fhp, 8, "hp") * _butter_mag2(f, flp, 8, "lp")


def _floor_class(c) -> int:
    try:
        k = int(c)
    except (TypeError, ValueError):
        k = -1
    if k not in ISO5007_CLASSES:
        raise InputError(f"unknown ISO 5007 floor class {c!r}; use 1, 2 or 3")
    return k


def iso5007(floor_class: int, duration: float, fs: float, seed: int = 0) -> Excitation:
    """ISO 5007 tractor-floor vertical input of class 1-3 (random phase synthesis)."""
    k = _floor_class(floor_class)
    _check_duration_fs(duration, fs)
    n = int(round(duration * fs)) + 1
    rng = np.random.default_rng(seed)
    f = np.fft.rfftfreq(n, 1.0 / fs)
    df = fs / n
    psd = iso5007_psd(f, k)
    # one-sided PSD S: a component of amplitude sqrt(2 S df) has variance S df
    amp = np.sqrt(2.0 * psd * df)
    phase = rng.uniform(0, 2 * np.pi, len(f))
    spec_a = amp * np.exp(1j * phase) * (n / 2.0)
    spec_a[0] = 0.0
    w = 2 * np.pi * f
    spec_z = np.zeros_like(spec_a)
    spec_z[1:] = -spec_a[1:] / w[1:] ** 2
    z = np.fft.irfft(spec_z, n)
    return Excitation(z, fs, name=f"ISO 5007 floor class {k}",
                      meta={"kind": "iso5007", "class": k, "seed": seed}, moving_start=True)


def sine_sweep(amplitude: float, f_start: float, f_end: float, duration: float, fs: float,
               method: str = "log") -> Excitation:
    """Constant-displacement-amplitude sine sweep [m] from f_start to f_end [Hz] (equal: a sine)."""
    _check_duration_fs(duration, fs)
    if f_start <= 0 or f_end <= 0:
        raise InputError("sweep frequencies must be positive")
    # scipy on first use: about 0.3 s to import, which most callers of this module never need
    from scipy.signal import chirp

    t = np.arange(int(round(duration * fs)) + 1) / fs
    method_s = {"log": "logarithmic", "linear": "linear"}.get(method)
    if method_s is None:
        raise InputError("sweep method must be 'log' or 'linear'")
    if f_start == f_end:  # a stationary sine (a stepped-sine test's step), faded in and out as a sweep
        method_s = "linear"
    z = amplitude * chirp(t, f_start, duration, f_end, method=method_s, phi=-90)
    # fade in and out over one start period to avoid a velocity step
    ramp = np.clip(t * f_start, 0, 1) * np.clip((duration - t) * f_start, 0, 1)
    return Excitation(z * ramp, fs, name=f"sine sweep {f_start:g}-{f_end:g} Hz, {amplitude * 1e3:g} mm",
                      meta={"kind": "sweep", "amplitude": amplitude, "f_start": f_start,
                            "f_end": f_end, "method": method})


def sine(amplitude: float, freq: float, duration: float, fs: float) -> Excitation:
    """Stationary sine z0 = amplitude sin(2 pi f t) [m]."""
    _check_duration_fs(duration, fs)
    t = np.arange(int(round(duration * fs)) + 1) / fs
    return Excitation(amplitude * np.sin(2 * np.pi * freq * t), fs,
                      name=f"sine {freq:g} Hz, {amplitude * 1e3:g} mm",
                      meta={"kind": "sine", "amplitude": amplitude, "freq": freq})


def bump(height: float, length: float, speed: float, duration: float, fs: float,
         t_start: float = 0.5) -> Excitation:
    """A single (1 - cos) bump of ``height`` [m] and ``length`` [m] crossed at ``speed`` [m/s]."""
    _check_duration_fs(duration, fs)
    if length <= 0 or speed <= 0:
        raise InputError("bump length and speed must be positive")
    t = np.arange(int(round(duration * fs)) + 1) / fs
    tb = length / speed
    u = (t - t_start) / tb
    inside = (u >= 0) & (u <= 1)
    z = np.where(inside, 0.5 * height * (1 - np.cos(2 * np.pi * u)), 0.0)
    return Excitation(z, fs, name=f"bump {height * 1e3:g} mm x {length:g} m at {speed:g} m/s",
                      meta={"kind": "bump", "height": height, "length": length, "speed": speed})
