"""Reading measured records: the named columns of a CSV file (a rig test, a floor record, a damper
measurement) as float arrays with their sample rate, every row checked (numeric, finite, complete).
Used by the identification (:mod:`mrseat.identify`) and the ANFIS training on measured data
(:mod:`mrseat.training.data`)."""
from __future__ import annotations

import csv
import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError

#: fewest samples a record may have by default
MIN_SAMPLES = 200


class RecordError(InputError):
    """A record file cannot be read, or a column or row of it is wrong (the message says which)."""


def _floats(path, rows, cols):
    out = []
    for lineno, r in rows:
        try:
            out.append([float(r[c]) for c in cols])
        except (ValueError, IndexError):
            raise RecordError(f"{path}:{lineno}: non-numeric or short row") from None
        if not all(math.isfinite(v) for v in out[-1]):
            raise RecordError(f"{path}:{lineno}: a value is not finite")
    return np.array(out)


def read_columns(path, cols: list[str], t_col: str | None = "t", fs: float | None = None,
                 min_samples: int = MIN_SAMPLES, window: tuple[float, float] | None = None,
                 screen_cols: list[str] | None = None, strict: bool = False):
    """The named columns of a CSV as float arrays (a dict) and the sample rate.

    The rate comes from ``fs``, else from an ``fs`` column's first row, else from the median step of
    the time column ``t_col`` (``t_col=None``: the rate may stay unknown, NaN). ``window`` (t0, t1) [s]
    keeps the samples from t0 to t1 after the record's first sample. The columns in ``screen_cols``
    are screened (:func:`screen`): each finding is a :class:`RecordWarning` (``strict``: a
    RecordError). Raises RecordError with the file and line on a missing column, a non-numeric row or
    fewer than ``min_samples``. Also read by :func:`mrseat.training.data.from_csv`.
    """
    path = Path(path)
    rows = _csv_rows(path)
    header = [h.strip() for h in rows[0]]
    has_fs_col = "fs" in header
    need = list(cols) + ([t_col] if fs is None and not has_fs_col and t_col is not None else [])
    for c in need:
        if c is None or c not in header:
            raise RecordError(f"{path}: no column {c!r} (columns: {', '.join(h for h in header if h)})"
                                + ("; give --fs or a time column" if c == t_col else ""))
    body = [(i + 2, r) for i, r in enumerate(rows[1:]) if any(c.strip() for c in r)]
    a = _floats(path, body, [header.index(c) for c in need])
    if len(a) < min_samples:
        raise RecordError(f"{path}: only {len(a)} samples; need at least {min_samples}")
    fs = _rate(path, header, body, a[:, len(cols)] if a.shape[1] > len(cols) else None, fs, t_col, window)
    whole = {c: a[:, j] for j, c in enumerate(cols)}
    k0, k1 = (0, len(a)) if window is None else _window(path, window, fs, len(a), min_samples)
    out = {c: v[k0:k1] for c, v in whole.items()}
    # screened over the whole record, on its own scale (a window's short stretch would call an ordinary step a
    # jump); what falls inside the window is reported, in the record's time
    findings = [Finding(c, f.kind, max(f.first, k0), min(f.last, k1 - 1), fs)
                for c in (screen_cols or []) for f in screen(whole[c], fs, c) if f.last >= k0 and f.first < k1]
    if findings:
        text = "; ".join(str(f) for f in findings[:6]) + (f"; and {len(findings) - 6} more" if len(findings) > 6 else "")
        cut = _cut_before(findings, k0, k1, fs)
        if strict:
            raise RecordError(f"{path}: {text} (drop --strict to fit anyway, or {cut or '--window'} to leave them out)")
        for f in findings:
            warnings.warn(f"{path}: {f}", RecordWarning, stacklevel=2)
        if cut:
            warnings.warn(f"{path}: {cut} keeps the record up to its first finding", RecordWarning, stacklevel=2)
    return out, float(fs)


def _csv_rows(path: Path) -> list[list[str]]:
    """The rows of the CSV file at ``path`` (a :class:`RecordError` line for an unreadable, non-UTF-8, non-CSV or
    empty file)."""
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except OSError as e:
        raise RecordError(f"cannot read {path}: {e.strerror}") from None
    except UnicodeDecodeError as e:
        raise RecordError(f"{path}: not a UTF-8 text file (byte {e.start}: {e.reason}); a record is CSV text") from None
    except csv.Error as e:
        raise RecordError(f"{path}: not a CSV file ({e})") from None
    if not rows:
        raise RecordError(f"{path}: empty file")
    return rows


def _rate(path: Path, header: list[str], body: list, t, fs: float | None, t_col: str | None, window) -> float:
    """The record's sample rate [Hz] (:func:`read_columns`): ``fs`` when given, else the ``fs`` column's first
    row of ``body`` (line number, cells), else from the time column's values ``t`` [s] (``t_col`` None: NaN,
    unknown, which a ``window`` in seconds refuses)."""
    if fs is None and "fs" in header and body and header.index("fs") < len(body[0][1]):
        try:  # a rate column (the Dyke records: the rate on the first row only) beats a rounded time column
            fs = float(body[0][1][header.index("fs")])
        except ValueError:
            fs = None
    if fs is None and t_col is None:
        if window is not None:
            raise RecordError(f"{path}: a window in seconds needs the sample rate: give --fs, or a time or fs column")
        fs = float("nan")  # unknown: the record is screened without it
    elif fs is None:
        if t is None:  # an fs column whose first row is no number, and no time column read
            raise RecordError(f"{path}: the fs column's first row is not a number: give --fs or a time column")
        dt = np.diff(t)
        if np.any(dt <= 0):
            raise RecordError(f"{path}: the time column {t_col!r} does not increase")
        fs = 1.0 / float(np.median(dt))
    if not (fs > 0 and math.isfinite(fs)) and not (t_col is None and math.isnan(fs)):
        raise RecordError(f"the sample rate must be positive, got {fs}")
    return fs


def _window(path: Path, window: tuple[float, float], fs: float, n: int, min_samples: int) -> tuple[int, int]:
    """The samples [k0, k1) of a record of ``n`` samples at ``fs`` [Hz] from t0 to t1 [s] (``window``) after its
    first; a :class:`RecordError` line when that holds fewer than ``min_samples``."""
    t0, t1 = window
    k0, k1 = int(math.ceil(t0 * fs - 1e-9)), min(n, int(math.floor(t1 * fs + 1e-9)) + 1)
    if not (0 <= k0 < k1):
        raise RecordError(f"{path}: the window {t0:g}:{t1:g} s holds no samples (the record is {n / fs:g} s)")
    if k1 - k0 < min_samples:
        raise RecordError(f"{path}: the window {t0:g}:{t1:g} s holds {k1 - k0} samples; need at least {min_samples}")
    return k0, k1


def _cut_before(findings: list, k0: int, k1: int, fs: float) -> str | None:
    """The ``--window`` that keeps the kept part up to its first finding (a corrupt tail cut off), when that
    leaves at least half of it; else None."""
    first = min(f.first for f in findings)
    if not math.isfinite(fs) or first - k0 < 0.5 * (k1 - k0):
        return None
    return f"--window {k0 / fs:.6g}:{(first - 1) / fs:.6g}"


class RecordWarning(UserWarning):
    """A record's samples look wrong (clipped, stuck or jumping) but the caller asked to go on."""


@dataclass
class Finding:
    """Samples of one column that look like a measurement fault: ``kind`` is ``clipped`` (a run at the
    column's extreme value: an ADC or amplifier at its limit), ``stuck`` (a run of one value elsewhere)
    or ``jump`` (a step far beyond the column's usual sample-to-sample change)."""

    column: str
    kind: str
    first: int  # sample index (0 = the record's first sample)
    last: int
    fs: float

    def __str__(self) -> str:
        n = self.last - self.first + 1
        if not math.isfinite(self.fs):  # a record without its rate: samples only
            return f"{self.column}: {n} {self.kind} sample(s), samples {self.first}-{self.last}"
        return (f"{self.column}: {n} {self.kind} sample(s) from t = {self.first / self.fs:.4g} s to "
                f"{self.last / self.fs:.4g} s (samples {self.first}-{self.last})")


#: a run of this many equal samples (and at least this long in time) is a finding
MIN_RUN, MIN_RUN_S = 8, 2e-3
#: a step larger than this many robust standard deviations of the column's steps is a jump (an MR damper's force
#: at a velocity reversal steps by about 30 of them on the Dyke record: physics, not a fault)
JUMP_SIGMAS = 100.0


def screen(x: np.ndarray, fs: float, column: str = "x") -> list[Finding]:
    """Clipped, stuck and jumping samples of one column (see :class:`Finding`). A run counts when it has
    at least :data:`MIN_RUN` equal samples lasting :data:`MIN_RUN_S`; a jump when a step exceeds
    :data:`JUMP_SIGMAS` times 1.4826 x the median absolute step (a robust scale that ignores the jumps)."""
    x = np.asarray(x, float)
    out: list[Finding] = []
    if len(x) < 3:
        return out
    need = max(MIN_RUN, int(math.ceil(MIN_RUN_S * fs)) if math.isfinite(fs) else MIN_RUN)
    lo, hi = (float(q) for q in np.percentile(x, [0.1, 99.9]))  # the extremes, a glitch beyond them aside
    same = np.concatenate([[False], np.diff(x) == 0.0])
    k = 0
    n = len(x)
    while k < n:
        if k + 1 < n and same[k + 1]:
            j = k + 1
            while j + 1 < n and same[j + 1]:
                j += 1
            if j - k + 1 >= need:
                kind = "clipped" if (x[k] >= hi or x[k] <= lo) else "stuck"
                out.append(Finding(column, kind, k, j, fs))
            k = j + 1
        else:
            k += 1
    d = np.abs(np.diff(x))
    scale = 1.4826 * float(np.median(d))
    if scale > 0:
        big = np.flatnonzero(d > JUMP_SIGMAS * scale)
        if len(big):
            groups = np.split(big, np.flatnonzero(np.diff(big) > 1) + 1)
            out += [Finding(column, "jump", int(g[0]), int(g[-1]) + 1, fs) for g in groups]
    return out


