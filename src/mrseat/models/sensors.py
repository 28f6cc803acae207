"""What the seat's sensors read: accelerometers and the deflection sensor, with their errors.

A real seat measures (DOMAIN.md sections 4 and 8):

- the **cab-floor and seat accelerations** with MEMS accelerometers: a
  second-order Butterworth response of bandwidth ``accel_bandwidth`` [Hz],
  white noise of density ``accel_noise`` [(m/s^2)/sqrt(Hz)] ahead of it, and a
  bias: a constant offset drawn per run with standard deviation
  ``accel_bias`` [m/s^2] (what is left after zeroing at power-up) plus a
  first-order Gauss-Markov drift of standard deviation ``accel_drift``
  [m/s^2] and correlation time ``accel_drift_time`` [s];
- the **suspension deflection** with a potentiometer or LVDT on the scissor
  linkage read by an ADC: white noise ``deflection_noise`` [m] rms, then
  quantisation to ``deflection_lsb`` [m];
- the **relative velocity** as the seat's sensor electronics derive it from
  that deflection: the backward difference of the quantised reading through a
  second-order Butterworth low-pass of corner ``velocity_cutoff`` [Hz];
- the accelerometers' **full scale** ``accel_range`` [m/s^2]: beyond it a reading
  saturates at the range (a +-8 g part by default: the seat frame's
  accelerometer sees the damper's force steps and the end stops, several g); the reading says which signals
  it clipped (:data:`CLIP_BITS`), so a run can count them and the firmware's
  supervisor treats a reading at the end of scale as implausible.

The damper force (load cell, supervisor plausibility only) and the coil
current are read exactly.

Defaults (the realistic scenarios): bandwidth 500 Hz and noise 200 ug/sqrt(Hz)
(ADXL35x / LIS3DH-class parts lie at 0.5-1.5 kHz and 100-400 ug/sqrt(Hz)),
bias 0.05 m/s^2 (about 5 mg after zeroing) and a 0.02 m/s^2 drift with a 100 s
correlation time; deflection noise 0.02 mm and a 12-bit ADC over the 100 mm
stroke (0.0244 mm); velocity corner 40 Hz (4 degrees of lag at the 1.8 Hz seat
mode). Each error has its switch to the ideal (``SensorParams.ideal`` or
``with_ideal``), and ``SensorParams.ideal()`` reads the plant exactly: the
paper preset's sensors, bit for bit what the plant gives.

Every run draws its errors from its own seeded stream (``numpy`` default
generator on ``[seed, SENSOR_STREAM]``), so a run is reproducible and its
noise independent of the road's.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace

import numpy as np

from ..errors import InputError
from ..scenario_presets import IDEAL_PARTS  # the parts SensorChain can make ideal, in the scenario's words
from .plant import PlantOutput

SENSOR_STREAM = 0x5E5  # the second word of every run's sensor-noise seed
G = 9.80665  # m/s^2 per g
#: the bits of a reading's ``clipped`` field, one per signal that can reach its end of scale (the sensor's,
#: or over frames the SENSOR frame's field)
CLIP_BITS = {"x_rel": 1, "v_rel": 2, "a_seat": 4, "a_floor": 8}


@dataclass(frozen=True)
class SensorParams:
    """Sensor errors (SI units); a value of 0 turns that error off.

    Attributes
    ----------
    accel_bandwidth : float
        accelerometer -3 dB bandwidth [Hz] (0: flat)
    accel_noise : float
        accelerometer noise density [(m/s^2)/sqrt(Hz)]
    accel_bias : float
        standard deviation of the per-run bias [m/s^2]
    accel_drift : float
        standard deviation of the bias drift [m/s^2]
    accel_drift_time : float
        correlation time of the drift [s]
    deflection_noise : float
        deflection sensor noise [m] rms
    deflection_lsb : float
        deflection quantisation step [m] (0: none)
    velocity_cutoff : float
        corner of the relative-velocity low-pass [Hz]
        (0: the plant's exact relative velocity)
    accel_range : float
        the accelerometers' full scale [m/s^2]: a reading beyond it saturates there (0: none)
    """

    accel_bandwidth: float = 500.0
    accel_noise: float = 200e-6 * G
    accel_bias: float = 0.05
    accel_drift: float = 0.02
    accel_drift_time: float = 100.0
    deflection_noise: float = 0.02e-3
    deflection_lsb: float = 0.1 / 4096
    velocity_cutoff: float = 40.0
    accel_range: float = 8.0 * G

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise InputError(f"sensor parameter {f.name} must be a finite number >= 0, got {v!r}")
        if self.accel_drift > 0 and self.accel_drift_time <= 0:
            raise InputError("sensor parameter accel_drift_time must be > 0 when accel_drift is set")

    @classmethod
    def ideal(cls) -> "SensorParams":
        """Sensors that read the plant exactly."""
        return cls(accel_bandwidth=0.0, accel_noise=0.0, accel_bias=0.0, accel_drift=0.0,
                   deflection_noise=0.0, deflection_lsb=0.0, velocity_cutoff=0.0, accel_range=0.0)

    def with_ideal(self, part: str) -> "SensorParams":
        """These errors with one part made ideal: ``accel``, ``deflection`` or ``velocity``."""
        if part == "accel":
            return replace(self, accel_bandwidth=0.0, accel_noise=0.0, accel_bias=0.0, accel_drift=0.0, accel_range=0.0)
        if part == "deflection":
            return replace(self, deflection_noise=0.0, deflection_lsb=0.0)
        if part == "velocity":
            return replace(self, velocity_cutoff=0.0)
        raise InputError(f"unknown sensor part {part!r}; use one of {', '.join(IDEAL_PARTS)}")

    @property
    def is_ideal(self) -> bool:
        """Whether every sensor is ideal (no noise, bias, lag or quantisation)."""
        return self == SensorParams.ideal()

    def to_dict(self) -> dict:
        """The parameters as a dict (the form :meth:`from_dict` reads)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict, base: "SensorParams | None" = None) -> "SensorParams":
        """``base`` (default: the realistic defaults) with the fields of ``d`` changed; unknown keys refused."""
        known = {f.name for f in fields(cls)}
        bad = sorted(set(d) - known)
        if bad:
            raise InputError(f"unknown sensor parameter {bad[0]!r}; known: {', '.join(sorted(known))}")
        return replace(base or cls(), **{k: float(v) for k, v in d.items()})


def _butter2(fc: float, fs: float):
    """Second-order Butterworth low-pass (bilinear, pre-warped) as (b0, b1, b2, a1, a2)."""
    k = math.tan(math.pi * fc / fs)
    q = math.sqrt(2.0)
    norm = 1.0 / (1.0 + q * k + k * k)
    b0 = k * k * norm
    return b0, 2.0 * b0, b0, 2.0 * (k * k - 1.0) * norm, (1.0 - q * k + k * k) * norm


class _Biquad:
    __slots__ = ("c", "z1", "z2")

    def __init__(self, coeffs):
        self.c = coeffs
        self.z1 = self.z2 = 0.0

    def prime(self, x: float):
        """Start in steady state at a constant input ``x`` (no start-up transient)."""
        b0, b1, b2, a1, a2 = self.c
        # transposed direct form II at rest with input x and output x (unit DC gain)
        self.z1 = x - b0 * x
        self.z2 = b2 * x - a2 * x

    def __call__(self, x: float) -> float:
        b0, b1, b2, a1, a2 = self.c
        y = b0 * x + self.z1
        self.z1 = b1 * x - a1 * y + self.z2
        self.z2 = b2 * x - a2 * y
        return y


class SensorChain:
    """The sensors of one run: ``read(out)`` gives what the controller sees of ``out``.

    Call it once per control sample, in order (the state of the filters and
    the noise streams advance with each call). With ideal parameters it
    returns ``out`` itself.

    Parameters
    ----------
    params : SensorParams
    fs : float
        sample rate of the readings [Hz]
    seed : int
        the run's seed
    """

    BLOCK = 4096

    def __init__(self, params: SensorParams, fs: float, seed: int):
        self.p = params
        self.fs = float(fs)
        self.ideal = params.is_ideal
        self.rng = np.random.default_rng([int(seed) & 0xFFFFFFFF, SENSOR_STREAM])
        p = params
        ny = 0.45 * self.fs
        self._acc_lp = p.accel_bandwidth > 0
        if self._acc_lp:
            c = _butter2(min(p.accel_bandwidth, ny), self.fs)
            self._lp_floor, self._lp_seat = _Biquad(c), _Biquad(c)
        self._vel_lp = p.velocity_cutoff > 0
        if self._vel_lp:
            self._lp_vel = _Biquad(_butter2(min(p.velocity_cutoff, ny), self.fs))
        # white noise ahead of the sensor's response: density rho over the Nyquist band fs/2
        self._acc_sd = p.accel_noise * math.sqrt(self.fs / 2.0)
        bias = self.rng.standard_normal(2) * p.accel_bias
        self._bias = [float(bias[0]), float(bias[1])]
        self._drift = [0.0, 0.0]
        if p.accel_drift > 0:
            d = self.rng.standard_normal(2) * p.accel_drift  # start in the drift's stationary law
            self._drift = [float(d[0]), float(d[1])]
            self._phi = math.exp(-1.0 / (self.fs * p.accel_drift_time))
            self._drift_sd = p.accel_drift * math.sqrt(1.0 - self._phi**2)
        self._buf = None
        self._k = self.BLOCK
        self._x_prev = None
        self.first = True

    def _noise(self):
        if self._k >= self.BLOCK:
            self._buf = self.rng.standard_normal((self.BLOCK, 5)).tolist()
            self._k = 0
        row = self._buf[self._k]
        self._k += 1
        return row

    def noise_rows(self, n: int) -> np.ndarray:
        """The next ``n`` samples' noise rows [n, 5], drawn from the run's stream in the blocks :meth:`read`
        draws them in (so the compiled chain reads what the reference would); the stream moves past them."""
        rest = np.array(self._buf[self._k:]) if self._buf is not None and self._k < self.BLOCK else np.zeros((0, 5))
        # whole blocks after the rest, drawn in one call into one array: the stream is the same normals in the
        # same order as block by block, without concatenating copies of them
        blocks = -(-max(n - len(rest), 0) // self.BLOCK)
        out = np.empty((len(rest) + blocks * self.BLOCK, 5))
        out[:len(rest)] = rest
        self.rng.standard_normal(out=out[len(rest):])
        self._buf, self._k = None, self.BLOCK
        return out[:max(n, 1)] if len(out) else np.zeros((1, 5))

    def _quantise(self, x: float) -> float:
        q = self.p.deflection_lsb
        return round(x / q) * q if q > 0 else x

    def read(self, out: PlantOutput) -> PlantOutput:
        """The readings of one sample (a new PlantOutput; the simulation truth fields are kept)."""
        if self.ideal:
            return out
        p = self.p
        n_af, n_as, n_x, d_f, d_s = self._noise()
        if p.accel_drift > 0:
            phi, sd = self._phi, self._drift_sd
            self._drift[0] = phi * self._drift[0] + sd * d_f
            self._drift[1] = phi * self._drift[1] + sd * d_s
        af = out.a_floor + self._acc_sd * n_af
        as_ = out.a_seat + self._acc_sd * n_as
        if self._acc_lp:
            if self.first:
                self._lp_floor.prime(af)
                self._lp_seat.prime(as_)
            af = self._lp_floor(af)
            as_ = self._lp_seat(as_)
        af += self._bias[0] + self._drift[0]
        as_ += self._bias[1] + self._drift[1]
        clipped = 0
        r = p.accel_range
        if r > 0.0:
            if abs(af) >= r:
                af = r if af > 0 else -r
                clipped |= 8
            if abs(as_) >= r:
                as_ = r if as_ > 0 else -r
                clipped |= 4
        x = self._quantise(out.x_rel + p.deflection_noise * n_x)
        if self._vel_lp:
            if self._x_prev is None:
                self._x_prev = x
                self._lp_vel.prime(out.v_rel)
            v = self._lp_vel((x - self._x_prev) * self.fs)
            self._x_prev = x
        else:
            v = out.v_rel
        self.first = False
        return PlantOutput(out.t, x, v, as_, af, out.force, out.current, out.z1, out.zs, out.v1, out.vs,
                           out.a1, out.z0, out.v0, out.hyst_z, out.stop_hits, out.e_damper, out.e_in, out.a_surface,
                           clipped)
