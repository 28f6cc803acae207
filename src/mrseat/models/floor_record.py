"""A measured cab-floor record as the seat's base input (``mrseat simulate --input FILE.csv``).

What a test engineer brings: a CSV of time [s] and vertical floor acceleration
[m/s^2], optionally the floor displacement [m]. Columns are found by their
header names (case-insensitive; ``t``/``time``/``time_s``, ``a``/``a_floor``/
``acc``/``acceleration``/``floor_acc``, ``z``/``z0``/``z_floor``/
``displacement``), or taken in that order when the file has no header. SI
units throughout. Lines starting with ``#`` are comments.

Checks, each refused with one line naming the line of the file:

- every value a finite number (NaN, inf and text are refused);
- time strictly increasing and uniformly sampled: a step more than 1.5x the
  median is a gap, a step below half of it a repeated or jittered sample;
- a rate of at least ``MIN_RATE`` = 100 Hz (the seat's dynamics and the Wk
  weighting's main band, 0.5-20 Hz, need it with margin; ISO 8041 instruments
  sample faster) and at least ``MIN_DURATION`` = 2 s of data.

Processing: the record's displacement is resampled to the simulation rate
by band-limited interpolation in the frequency domain (``scipy.signal.
resample`` after removing the straight line between its end points): an
ideal anti-aliasing and anti-imaging filter, so the plant's second
differences see no images (a polyphase filter's -50 dB images, amplified by
(2 pi f)^2, would dominate the acceleration). Without a displacement column the
displacement is the acceleration integrated twice in the frequency domain
with a 0.1 Hz high-pass (a 4th-order Butterworth magnitude), which removes
the integration drift and the record's static offset; the seat's relative
motion, which is what the simulation is driven by, does not depend on what
lies below it. With a displacement column, that displacement drives the seat
and the acceleration column is only compared with its second derivative (a
warning when they disagree by more than 20 % rms in 0.5-20 Hz).
"""
from __future__ import annotations

import math
from fractions import Fraction
from pathlib import Path

import numpy as np

from ..errors import InputError
from .road import Excitation

MIN_RATE = 100.0  # Hz
MIN_DURATION = 2.0  # s
HIGHPASS = 0.1  # Hz, for the double integration
_NAMES = {
    "t": ("t", "time", "time_s", "t_s"),
    "a": ("a", "a_floor", "acc", "acceleration", "floor_acc", "a_z", "az"),
    "z": ("z", "z0", "z_floor", "displacement", "floor_disp"),
}


class FloorRecordError(InputError):
    """A floor record that cannot be used as it is; the message names the file and the line."""


def _parse(path: Path):
    try:
        text = path.read_text()
    except UnicodeDecodeError:
        raise FloorRecordError(f"{path}: not a text CSV file") from None
    except OSError as exc:
        raise FloorRecordError(f"{path}: cannot read ({exc.strerror or exc})") from None
    header = None
    rows, lines = [], []
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        cells = [c.strip() for c in line.replace(";", ",").split(",")]
        if header is None and not rows:
            try:
                [float(c) for c in cells]
            except ValueError:
                header = [c.lower() for c in cells]
                continue
        try:
            vals = [float(c) for c in cells]
        except ValueError:
            raise FloorRecordError(f"{path}: line {lineno}: not a number in {line!r}") from None
        if not all(math.isfinite(v) for v in vals):
            raise FloorRecordError(f"{path}: line {lineno}: a value is not finite (NaN or inf)")
        rows.append(vals)
        lines.append(lineno)
    if not rows:
        raise FloorRecordError(f"{path}: no data rows")
    width = len(rows[0])
    for vals, ln in zip(rows, lines):
        if len(vals) != width:
            raise FloorRecordError(f"{path}: line {ln}: {len(vals)} columns, the first data row has {width}")
    return header, np.array(rows, dtype=float), np.array(lines)


def _columns(path: Path, header, width: int) -> dict[str, int]:
    if header is None:
        if width < 2:
            raise FloorRecordError(f"{path}: needs at least two columns (time [s], floor acceleration [m/s^2])")
        cols = {"t": 0, "a": 1}
        if width >= 3:
            cols["z"] = 2
        return cols
    cols = {}
    for key, names in _NAMES.items():
        for i, h in enumerate(header):
            base = h.split("[")[0].split("(")[0].strip()
            if base in names:
                cols[key] = i
                break
    if "t" not in cols or ("a" not in cols and "z" not in cols):
        raise FloorRecordError(
            f"{path}: header {', '.join(header)!s}: needs a time column ({'/'.join(_NAMES['t'])}) and a floor "
            f"acceleration ({'/'.join(_NAMES['a'])}) or displacement ({'/'.join(_NAMES['z'])}) column")
    return cols


def _integrate_twice(a: np.ndarray, fs: float) -> np.ndarray:
    n = len(a)
    spec = np.fft.rfft(a - np.mean(a))
    f = np.fft.rfftfreq(n, 1.0 / fs)
    w = 2 * np.pi * f
    r = (f / HIGHPASS) ** 8
    hp = np.sqrt(r / (1.0 + r))
    out = np.zeros_like(spec)
    out[1:] = -spec[1:] * hp[1:] / w[1:] ** 2
    return np.fft.irfft(out, n)


def _resample(x: np.ndarray, rate_in: float, rate_out: float) -> np.ndarray:
    """Band-limited resampling of a displacement: the straight line between its end points removed, the rest
    (zero at both ends) zero-padded to a whole number of output samples and resampled in the frequency domain
    (an ideal anti-aliasing and anti-imaging filter: no images for the plant's second differences to
    amplify), the line added back."""
    # scipy on first use: about 0.3 s to import, which most callers of this module never need
    from scipy.signal import resample

    if abs(rate_out / rate_in - 1.0) < 1e-12:
        return x.copy()
    frac = Fraction(rate_out / rate_in).limit_denominator(10000)
    p, q = frac.numerator, frac.denominator
    n_in = len(x)
    line = x[0] + (x[-1] - x[0]) * np.arange(n_in) / (n_in - 1)
    n_pad = -(-n_in // q) * q
    y = resample(np.concatenate([x - line, np.zeros(n_pad - n_in)]), n_pad * p // q)
    n_out = int(np.floor((n_in - 1) * p / q + 1e-9)) + 1
    t = np.arange(n_out) * (q / p) / (n_in - 1)  # the output times as a fraction of the record
    return y[:n_out] + x[0] + (x[-1] - x[0]) * t


def _uniform_step(path: Path, t: np.ndarray, lines: list[int]) -> float:
    """The sample step [s] of the time column ``t`` (read from the file's ``lines``): a
    :class:`FloorRecordError` line where time does not increase or steps other than uniformly."""
    dt = np.diff(t)
    bad = np.flatnonzero(dt <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        raise FloorRecordError(f"{path}: line {lines[k]}: time does not increase (t = {t[k]:g} s after {t[k - 1]:g} s)")
    step = float(np.median(dt))
    gaps = np.flatnonzero(dt > 1.5 * step)
    if gaps.size:
        k = int(gaps[0]) + 1
        raise FloorRecordError(f"{path}: line {lines[k]}: a gap of {dt[k - 1]:g} s in the time column at "
                               f"t = {t[k - 1]:g} s (the record's step is {step:g} s); records must be "
                               "uniformly sampled")
    short = np.flatnonzero(dt < 0.5 * step)
    if short.size:
        k = int(short[0]) + 1
        raise FloorRecordError(f"{path}: line {lines[k]}: a time step of {dt[k - 1]:g} s at t = {t[k - 1]:g} s "
                               f"(the record's step is {step:g} s); records must be uniformly sampled")
    return step


def _displacement(data: np.ndarray, cols: dict, step: float, warnings: list) -> tuple[np.ndarray, str]:
    """The floor displacement [m] of the record's columns ``data`` (``cols``: column kind -> index) at the sample
    step ``step`` [s], and where it came from; a warning appended to ``warnings`` when the displacement and the
    acceleration columns disagree."""
    rate = 1.0 / step
    if "z" in cols:
        z_in = data[:, cols["z"]]
        source = "displacement column"
        if "a" in cols:
            a_in = data[:, cols["a"]]
            a_z = np.gradient(np.gradient(z_in, step), step)
            # scipy on first use: about 0.3 s to import, which most callers of this module never need
            from scipy.signal import butter, sosfiltfilt

            sos = butter(4, [0.5, min(20.0, 0.45 * rate)], btype="bandpass", fs=rate, output="sos")
            ea = sosfiltfilt(sos, a_in)
            ez = sosfiltfilt(sos, a_z)
            ref = float(np.sqrt(np.mean(ea**2)))
            if ref > 0 and float(np.sqrt(np.mean((ea - ez) ** 2))) > 0.2 * ref:
                warnings.append("the displacement column's second derivative differs from the acceleration "
                                "column by more than 20 % rms in 0.5-20 Hz; the displacement drives the seat")
    else:
        z_in = _integrate_twice(data[:, cols["a"]], rate)
        source = f"acceleration integrated twice (high-pass {HIGHPASS:g} Hz)"
    return z_in, source


def load(path: str | Path, fs: float, duration: float | None = None) -> tuple[Excitation, dict]:
    """Read, check and resample a floor record; returns ``(excitation, info)``.

    ``duration`` [s] takes the first part of the record (None: all of it);
    longer than the record is refused. ``info`` says what was read and done,
    for the report, with any warnings under ``"warnings"``.
    """
    path = Path(path)
    header, data, lines = _parse(path)
    cols = _columns(path, header, data.shape[1])
    t = data[:, cols["t"]]
    if len(t) < 3:
        raise FloorRecordError(f"{path}: only {len(t)} samples")
    step = _uniform_step(path, t, lines)
    rate = 1.0 / step
    if rate < MIN_RATE:
        raise FloorRecordError(f"{path}: sample rate {rate:g} Hz is below {MIN_RATE:g} Hz, too low for the seat's "
                               "response and the Wk weighting")
    length = float(t[-1] - t[0])
    if length < MIN_DURATION:
        raise FloorRecordError(f"{path}: {length:g} s of data; at least {MIN_DURATION:g} s are needed")
    if duration is not None:
        if duration > length + 0.5 * step:
            raise FloorRecordError(f"{path}: --duration {duration:g} s is longer than the record ({length:g} s)")
        length = duration
    warnings = []
    motion = data[:, cols["z"] if "z" in cols else cols["a"]]
    if not np.any(motion != motion[0]):  # a constant column is no floor motion: every ratio to it is 0/0
        what = "displacement" if "z" in cols else "acceleration"
        raise FloorRecordError(f"{path}: the floor {what} is {motion[0]:g} throughout: a record of no motion "
                               "(nothing to isolate, every ratio to the floor undefined)")
    z_in, source = _displacement(data, cols, step, warnings)
    z = _resample(z_in - z_in[0], rate, fs)
    n = int(round(length * fs)) + 1
    z = z[:n]
    if len(z) < n:
        z = np.concatenate([z, np.full(n - len(z), z[-1])])
    info = {"kind": "csv", "file": str(path), "rate_hz": rate, "samples": int(len(t)),
            "record_s": float(t[-1] - t[0]), "used_s": length, "displacement": source, "warnings": warnings,
            "columns": {k: (header[i] if header else i) for k, i in cols.items()}}
    return Excitation(z, fs, name=f"measured floor {path.name}", meta=info, moving_start=True), info
