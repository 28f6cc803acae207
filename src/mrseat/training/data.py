"""Training and checking data for the ANFIS inverse, generated from the Bouc-Wen plant (paper Sect. 3.2).

``white_noise_set``: displacement = Gaussian white noise band-limited to
0-13 Hz and scaled to +-20 mm peak; current = Gaussian white noise
band-limited to 0-2 Hz, 0.75 A +- 0.5 A (1 sd), clipped to 0-1.5 A; 2 kHz for
10 s; the first half trains, the second half checks. ``sweep_set``: a sine
sweep 0.1-2 Hz whose amplitude grows from 10 to 40 mm over 30 s at 100 Hz,
with five random current arrays (15 000 points). Velocity is the analytic
derivative of the band-limited displacement; force from the Bouc-Wen model
(:func:`mrseat.models.bouc_wen.simulate_force`).

Inputs (paper): x(k) [m], x'(k) [m/s], x'(k-1) [m/s], f(k) [N], f(k-1) [N];
output I(k) [A]. With ``hysteresis_input=True`` the third input is the
hysteresis state z(k) [mm] observed from the displacement (as the firmware's
observer gives it) instead of x'(k-1) -- beyond the paper.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..models.bouc_wen import BoucWenParams, simulate_force
from ..records import read_columns

INPUT_NAMES = ("x [m]", "v [m/s]", "v(k-1) [m/s]", "f [N]", "f(k-1) [N]")
INPUT_NAMES_Z = ("x [m]", "v [m/s]", "z [mm]", "f [N]", "f(k-1) [N]")


@dataclass
class DataSet:
    """Inputs U (N, 5), target current y (N,), and the motion behind them."""

    U: np.ndarray
    y: np.ndarray
    x: np.ndarray  # m
    v: np.ndarray  # m/s
    z: np.ndarray  # mm, hysteresis state
    f: np.ndarray  # N
    fs: float
    names: tuple

    def split(self, frac: float = 0.5):
        """Two data sets: the first ``frac`` of the samples and the rest (training, checking)."""
        k = int(len(self.y) * frac)
        sl = [slice(None, k), slice(k, None)]
        return [DataSet(self.U[s], self.y[s], self.x[s], self.v[s], self.z[s], self.f[s], self.fs, self.names)
                for s in sl]

    def save(self, path):
        """Write the set to an ``.npz`` file (:func:`load_dataset` reads it back)."""
        np.savez(path, U=self.U, y=self.y, x=self.x, v=self.v, z=self.z, f=self.f, fs=self.fs,
                 names=np.array(self.names))


def load_dataset(path) -> DataSet:
    """A data set from an ``.npz`` file of :meth:`DataSet.save`."""
    z = np.load(path, allow_pickle=False)
    return DataSet(z["U"], z["y"], z["x"], z["v"], z["z"], z["f"], float(z["fs"]), tuple(z["names"].tolist()))


def _bandlimited(rng, n, fs, f_hi, f_lo=0.0):
    """Gaussian white noise, brick-wall band-limited to [f_lo, f_hi] by FFT, unit standard deviation."""
    spec = np.fft.rfft(rng.standard_normal(n))
    f = np.fft.rfftfreq(n, 1.0 / fs)
    spec[(f > f_hi) | (f < f_lo)] = 0.0
    spec[0] = 0.0
    x = np.fft.irfft(spec, n)
    return x / x.std(), spec, f


def build(p: BoucWenParams, x: np.ndarray, v: np.ndarray, current: np.ndarray, fs: float,
          hysteresis_input: bool = False) -> DataSet:
    """Force from the plant and the 5 inputs at each sample k >= 1."""
    F, z = simulate_force(p, 1000.0 * x, 1000.0 * v, current)
    third = z[1:] if hysteresis_input else v[:-1]
    U = np.column_stack([x[1:], v[1:], third, F[1:], F[:-1]])
    return DataSet(U, np.asarray(current, float)[1:], x[1:], v[1:], z[1:], F[1:], fs,
                   INPUT_NAMES_Z if hysteresis_input else INPUT_NAMES)


def white_noise_set(p: BoucWenParams, seed: int = 0, fs: float = 2000.0, duration: float = 10.0,
                    x_peak: float = 0.020, f_x: float = 13.0, f_i: float = 2.0,
                    hysteresis_input: bool = False) -> DataSet:
    """The paper's white-noise set: 20 000 points at 2 kHz (split in halves for training/checking)."""
    rng = np.random.default_rng(seed)
    n = int(round(duration * fs)) + 1
    xs, spec, f = _bandlimited(rng, n, fs, f_x)
    k = x_peak / np.max(np.abs(xs))
    x = xs * k
    v = np.fft.irfft(spec * (2j * np.pi * f), n) / np.fft.irfft(spec, n).std() * k
    ci, _, _ = _bandlimited(rng, n, fs, f_i)
    current = np.clip(0.75 + 0.5 * ci, 0.0, p.current_max)
    return build(p, x, v, current, fs, hysteresis_input)


def sweep_set(p: BoucWenParams, seed: int = 0, fs: float = 100.0, duration: float = 30.0,
              arrays: int = 5, hysteresis_input: bool = False) -> DataSet:
    """The paper's sweep set: 0.1-2 Hz, 10-40 mm, five random current arrays (15 000 points)."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(round(duration * fs)) + 1) / fs  # one extra: the k-1 inputs drop the first
    f0, f1 = 0.1, 2.0
    phase = 2 * np.pi * (f0 * t + 0.5 * (f1 - f0) / duration * t**2)
    amp = 0.010 + 0.030 * t / duration
    x = amp * np.sin(phase)
    dphase = 2 * np.pi * (f0 + (f1 - f0) / duration * t)
    v = amp * np.cos(phase) * dphase + 0.030 / duration * np.sin(phase)
    parts = []
    for _ in range(arrays):
        # random current levels held for random spells (0.1-1 s), 0-1.5 A
        cur = np.empty_like(t)
        k = 0
        while k < len(t):
            m = int(rng.uniform(0.1, 1.0) * fs)
            cur[k:k + m] = rng.uniform(0.0, p.current_max)
            k += m
        parts.append(build(p, x, v, cur, fs, hysteresis_input))
    return DataSet(*(np.concatenate([getattr(d, a) for d in parts]) for a in ("U", "y", "x", "v", "z", "f")),
                   fs, parts[0].names)


def outside_training_range(train: DataSet, check: DataSet) -> dict:
    """How much of the checking set lies outside the training set's range, per input and in all."""
    lo, hi = train.U.min(0), train.U.max(0)
    out = (check.U < lo) | (check.U > hi)
    res = {name: float(np.mean(out[:, j])) for j, name in enumerate(train.names)}
    res["any input"] = float(np.mean(out.any(1)))
    res["current above training max"] = float(np.mean(check.y > train.y.max()))
    zero_train = float(np.mean(train.y <= 1e-9))
    res["current at 0 A (train / check)"] = (zero_train, float(np.mean(check.y <= 1e-9)))
    return res


def active_span(d: DataSet, window: float = 0.25, frac: float = 0.05) -> slice:
    """The active part of a record: from the first to the last window of ``window`` seconds whose velocity
    rms exceeds ``frac`` of the largest window's (a rig record's quiet ends, before the excitation starts and
    after it stops, would otherwise pad the figures with easy samples). The whole record when its rate is
    unknown or it is shorter than two windows."""
    if not (d.fs > 0) or len(d.v) < 2 * max(1, int(window * d.fs)):
        return slice(0, len(d.v))
    w = max(1, int(round(window * d.fs)))
    n = len(d.v) // w
    rms = np.sqrt(np.mean((d.v[: n * w] - np.median(d.v)).reshape(n, w) ** 2, axis=1))
    on = np.flatnonzero(rms > frac * rms.max())
    if len(on) == 0:
        return slice(0, len(d.v))
    return slice(int(on[0] * w), int(min(len(d.v), (on[-1] + 1) * w)))


def take(d: DataSet, sl) -> DataSet:
    """The rows ``sl`` (a slice or index array) of a data set."""
    return DataSet(d.U[sl], d.y[sl], d.x[sl], d.v[sl], d.z[sl], d.f[sl], d.fs, d.names)


def from_csv(path, x_col: str = "D", v_col: str = "V", f_col: str = "F", u_col: str = "Y",
             x_scale: float = 0.01, v_scale: float = 0.01, f_scale: float = 1.0, stride: int = 1,
             t_col: str | None = None, fs: float | None = None, window: tuple[float, float] | None = None,
             strict: bool = False) -> DataSet:
    """A data set from measured test-rig data (the inverse's inputs and the command it should give).

    Defaults read ``../shared/data/dyke-mr-damper/ranran_50.csv``: displacement D and
    velocity V in cm (scaled to m), force F in N, the driver voltage Y as the command.
    The hysteresis state is not measured: ``z`` is zero (train with the paper's inputs).
    ``fs`` [Hz], an ``fs`` column or the time column ``t_col`` give the rate; the displacement and force are
    screened as identification's are (clipped, stuck, jumping samples: :func:`mrseat.records.screen`, a warning
    each, ``strict`` an error; not the command, which a switched drive steps by design) and ``window`` (t0, t1)
    [s] keeps part of the record.
    """

    c, fs = read_columns(path, [x_col, v_col, f_col, u_col], t_col=t_col, fs=fs, min_samples=100, window=window,
                         screen_cols=[x_col, f_col], strict=strict)  # as identify: a switched command steps
    arr = np.column_stack([c[x_col], c[v_col], c[f_col], c[u_col]])[::stride]
    fs = fs / stride
    x, v, f, u = arr[:, 0] * x_scale, arr[:, 1] * v_scale, arr[:, 2] * f_scale, arr[:, 3]
    U = np.column_stack([x[1:], v[1:], v[:-1], f[1:], f[:-1]])
    return DataSet(U, u[1:], x[1:], v[1:], np.zeros(len(u) - 1), f[1:], fs, INPUT_NAMES)
