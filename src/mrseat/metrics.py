"""Ride-comfort and suspension metrics (ISO 2631-1, ISO 5007, EU 2002/44/EC).

Frequency weighting Wk (vertical, seated), DOMAIN.md section 2:
band limiting (0.4 Hz high-pass, 100 Hz low-pass, Butterworth, Q = 1/sqrt 2),
acceleration-velocity transition (f3 = f4 = 12.5 Hz, Q4 = 0.63) and upward
step (f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91).

- :func:`wk_weighting` -- the magnitude |Wk(j 2 pi f)| of the analog weighting;
- :func:`wk_filter` -- the time-domain filter: the same analog filter mapped by
  the bilinear transform, each corner frequency pre-warped so that it lands
  exactly where it should; within 1 % of :func:`wk_weighting` over the whole
  Wk band (0.5-100 Hz) at fs >= 2 kHz, and up to 63 Hz at 1 kHz (tested). A sample rate below 400 Hz is
  refused: Wk's 100 Hz band edge would not fit.

Metrics (acceleration in m/s^2 unless stated):

- ``aw`` weighted rms; ``vdv`` (int a_w^4 dt)^(1/4) [m/s^1.75];
- ``mtvv`` maximum of the 1 s running rms of a_w (linear averaging, ISO 2631-1
  Eq. 3 with tau = 1 s as a rectangular window);
- ``crest_factor`` max|a_w| / a_w (the basic method is valid up to 9);
- ``seat_factor`` SEAT = a_w,seat / a_w,floor (a ratio; x 100 for %);
- ``band_rms`` unweighted rms inside a stated band (default 0.4-100 Hz, the Wk
  band limits; 4th-order Butterworth, zero phase), so it does not grow with the
  sample rate as a white-velocity base input would make the raw rms do;
- suspension travel rms and peak, end-stop hits, damper force rms, mean
  current, coil power (mean I^2 R);
- the damper's power balance: ``damper_power`` the mean power it takes from
  the seat (net, positive when it dissipates) and ``damper_power_in`` the mean
  power it puts in (the integral of max(0, -F v_rel), from the plant's
  integration sub-steps); a damper can only return what its accumulator
  spring and hysteresis stored, an ideal force actuator can inject.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from .errors import InputError


def _signal():
    """scipy.signal, imported on first use: about 1 s of a process's start (it imports scipy.stats), which a
    process that imports this module but filters nothing (the HIL's ECU node, ``mrseat hil ecu``) never pays."""
    # on first use: the docstring says why
    from scipy import signal

    return signal


# (f [Hz], Q) of the Wk stages
_F1, _Q1 = 0.4, 1 / math.sqrt(2)
_F2, _Q2 = 100.0, 1 / math.sqrt(2)
_F3 = 12.5
_F4, _Q4 = 12.5, 0.63
_F5, _Q5 = 2.37, 0.91
_F6, _Q6 = 3.35, 0.91

#: EU 2002/44/EC whole-body exposure values
A8_ACTION, A8_LIMIT = 0.5, 1.15  # m/s^2
VDV_ACTION, VDV_LIMIT = 9.1, 21.0  # m/s^1.75


def wk_stages(f1=_F1, f2=_F2, f3=_F3, f4=_F4, f5=_F5, f6=_F6):
    """The four Wk stages as (numerator, denominator) polynomials in s; ``f1``, ``f2``, ``f3``, ``f4``, ``f5``,
    ``f6`` [Hz] the filters' corner frequencies (ISO 2631-1's for Wk by default)."""
    w1, w2, w3, w4, w5, w6 = (2 * math.pi * f for f in (f1, f2, f3, f4, f5, f6))
    hp = ([1.0, 0.0, 0.0], [1.0, w1 / _Q1, w1**2])
    lp = ([w2**2], [1.0, w2 / _Q2, w2**2])
    # acceleration-velocity transition (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)
    av = ([1.0 / w3, 1.0], [1.0 / w4**2, 1.0 / (_Q4 * w4), 1.0])
    # upward step (1 + s/(Q5 w5) + s^2/w5^2)/(1 + s/(Q6 w6) + s^2/w6^2) * (w5/w6)^2
    k = (w5 / w6) ** 2
    us = ([k / w5**2, k / (_Q5 * w5), k], [1.0 / w6**2, 1.0 / (_Q6 * w6), 1.0])
    return hp, lp, av, us


def wk_weighting(f_hz) -> np.ndarray:
    """|Wk(j 2 pi f)|, the ISO 2631-1 vertical weighting magnitude at f [Hz] (gain 1)."""
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    s = 2j * math.pi * f
    h = np.ones_like(s)
    for b, a in wk_stages():
        h = h * np.polyval(b, s) / np.polyval(a, s)
    return np.abs(h)


def _wk_zpk(f1=_F1, f2=_F2, f3=_F3, f4=_F4, f5=_F5, f6=_F6):
    """Analog zeros, poles and gain of Wk, stage by stage (well conditioned)."""
    zeros, poles, gain = [], [], 1.0
    for b, a in wk_stages(f1, f2, f3, f4, f5, f6):
        z, p, k = _signal().tf2zpk(b, a)
        zeros.extend(z)
        poles.extend(p)
        gain *= k
    return np.array(zeros), np.array(poles), gain


def wk_sos(fs: float) -> np.ndarray:
    """Digital Wk filter as second-order sections for sample rate ``fs`` [Hz].

    Bilinear transform of the analog zeros and poles with every corner
    frequency pre-warped (designed once per rate).
    """
    return _wk_sos(float(fs)).copy()


@functools.lru_cache(maxsize=16)
def _wk_sos(fs: float) -> np.ndarray:
    if fs < 400.0:
        raise InputError(f"Wk weighting needs a sample rate of at least 400 Hz, got {fs:g} Hz")
    warp = lambda f: fs / math.pi * math.tan(math.pi * f / fs)  # noqa: E731
    z, p, k = _wk_zpk(*(warp(f) for f in (_F1, _F2, _F3, _F4, _F5, _F6)))
    zd, pd, kd = _signal().bilinear_zpk(z, p, k, fs)
    return _signal().zpk2sos(zd, pd, kd)


def wk_filter(a, fs: float) -> np.ndarray:
    """Wk-weighted acceleration (causal, as a measuring instrument would filter)."""
    return _signal().sosfilt(wk_sos(fs), np.asarray(a, dtype=float))


def rms(x) -> float:
    """Root mean square of ``x`` (in its unit); nan for an empty array."""
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x))) if x.size else float("nan")


def aw(a, fs: float) -> float:
    """Weighted rms acceleration a_w [m/s^2]."""
    return rms(wk_filter(a, fs))


def vdv(a, fs: float, weighted: bool = True) -> float:
    """Vibration dose value (int a_w^4 dt)^(1/4) [m/s^1.75]."""
    x = wk_filter(a, fs) if weighted else np.asarray(a, dtype=float)
    return float((np.sum(x**4) / fs) ** 0.25)


def mtvv(a, fs: float, window: float = 1.0, weighted: bool = True) -> float:
    """Maximum transient vibration value: max of the ``window``-second running rms."""
    x = wk_filter(a, fs) if weighted else np.asarray(a, dtype=float)
    n = max(1, int(round(window * fs)))
    if len(x) < n:
        return rms(x)
    c = np.concatenate([[0.0], np.cumsum(x * x)])
    run = (c[n:] - c[:-n]) / n
    return float(np.sqrt(np.max(run)))


def crest_factor(a, fs: float) -> float:
    """max |a_w| / a_w [-]."""
    x = wk_filter(a, fs)
    r = rms(x)
    return float(np.max(np.abs(x)) / r) if r > 0 else float("nan")


def seat_factor(a_seat, a_floor, fs: float) -> float:
    """SEAT = a_w,seat / a_w,floor [-]."""
    d = aw(a_floor, fs)
    return aw(a_seat, fs) / d if d > 0 else float("nan")


def band_rms(x, fs: float, band: tuple[float, float] = (0.4, 100.0), order: int = 4) -> float:
    """Unweighted rms inside ``band`` [Hz] (zero-phase Butterworth band-pass)."""
    return rms(_signal().sosfiltfilt(_band_sos(float(band[0]), float(band[1]), float(fs), int(order)),
                                            np.asarray(x, dtype=float)))


@functools.lru_cache(maxsize=16)
def _band_sos(lo: float, hi: float, fs: float, order: int) -> np.ndarray:
    return _signal().butter(order, [lo, min(hi, 0.45 * fs)], btype="bandpass", fs=fs, output="sos")


def a8(aw_value: float, exposure_hours: float) -> float:
    """Daily exposure A(8) [m/s^2] for a_w held over ``exposure_hours``."""
    return aw_value * math.sqrt(exposure_hours / 8.0)


def stop_hits(x_rel, limit: float) -> int:
    """Entries of |x_rel| into the region beyond ``limit`` [m]."""
    out = np.abs(np.asarray(x_rel)) > limit
    return int(np.count_nonzero(out[1:] & ~out[:-1]) + (1 if out.size and out[0] else 0))


def coil_power(current, resistance: float) -> float:
    """Mean electrical coil power I^2 R [W]."""
    i = np.asarray(current, dtype=float)
    return float(np.mean(i * i) * resistance)


#: metric name -> unit, for results.json and the report table
METRIC_UNITS = {
    "a_rms_operator": "m/s^2", "aw_operator": "m/s^2", "vdv_operator": "m/s^1.75",
    "mtvv_operator": "m/s^2", "crest_operator": "1",
    "a_rms_seat": "m/s^2", "aw_seat": "m/s^2", "vdv_seat": "m/s^1.75", "aw_floor": "m/s^2",
    "seat_factor": "1", "aw_surface": "m/s^2", "vdv_surface": "m/s^1.75", "seat_factor_surface": "1",
    "travel_rms": "m", "travel_peak": "m", "stop_hits": "1",
    "force_rms": "N", "current_mean": "A", "coil_power": "W", "damper_power": "W", "damper_power_in": "W",
    "clipped_share": "1", "range_fault_share": "1",
}
#: the firmware supervisor's input range faults (supervisor.h: MRS_FAULT_X_RANGE | V_RANGE | A_RANGE)
RANGE_FAULTS = 0x0007


#: what a tuning run is judged by (passive-best's sweep, the bounds' grid): a third of the full evaluation's cost
TUNING_METRICS = ("aw_operator", "travel_rms", "stop_hits")


def evaluate(hist, fs: float, *, travel_limit: float, coil_resistance: float,
             band: tuple[float, float] = (0.4, 100.0), settle: float = 0.0, tuning: bool = False) -> dict[str, float]:
    """All standard metrics of one closed-loop time history (only :data:`TUNING_METRICS` with ``tuning``).

    Parameters
    ----------
    hist : mapping with arrays ``a1`` (operator), ``a_seat`` (the suspended frame), ``a_floor``,
        ``x_rel``, ``force``, ``current``, all sampled at ``fs``, and optionally ``a_surface`` (the seat surface,
        where ISO 10326-1 puts the pad: the cushion's top; the frame's without one), ``e_damper`` and ``e_in``
        (cumulative damper work [J], see :mod:`mrseat.models.plant`).
    fs : float
        sample rate [Hz]
    travel_limit : float
        free travel each side [m] (end-stop hits count entries beyond it)
    coil_resistance : float
        for the coil power [ohm]
    band : (float, float)
        the unweighted rms's band [Hz]
    settle : float
        Initial time [s] left out (start-up transient).
    tuning : bool
        only what a tuning run is judged by
    """
    k = int(round(settle * fs))
    if tuning:
        x = np.asarray(hist["x_rel"])[k:]
        return {"aw_operator": rms(wk_filter(np.asarray(hist["a1"])[k:], fs)), "travel_rms": rms(x),
                "stop_hits": float(stop_hits(x, travel_limit))}
    g = {key: np.asarray(v)[k:] for key, v in hist.items()}
    a1, a_s, a_f = g["a1"], g["a_seat"], g["a_floor"]
    wa1, was, waf = wk_filter(a1, fs), wk_filter(a_s, fs), wk_filter(a_f, fs)
    aw1, aws, awf = rms(wa1), rms(was), rms(waf)
    wsu = wk_filter(g["a_surface"], fs) if "a_surface" in g else was
    awu = rms(wsu)
    return {
        "a_rms_operator": band_rms(a1, fs, band),
        "aw_operator": aw1,
        "vdv_operator": float((np.sum(wa1**4) / fs) ** 0.25),
        "mtvv_operator": mtvv(wa1, fs, weighted=False),
        "crest_operator": float(np.max(np.abs(wa1)) / aw1) if aw1 > 0 else float("nan"),
        "a_rms_seat": band_rms(a_s, fs, band),
        "aw_seat": aws,
        "vdv_seat": float((np.sum(was**4) / fs) ** 0.25),
        "aw_floor": awf,
        "seat_factor": aws / awf if awf > 0 else float("nan"),
        # SEAT where ISO 10326-1 measures it: at the seat surface, between the cushion and the person
        "aw_surface": awu,
        "vdv_surface": float((np.sum(wsu**4) / fs) ** 0.25),
        "seat_factor_surface": awu / awf if awf > 0 else float("nan"),
        "travel_rms": rms(g["x_rel"]),
        "travel_peak": float(np.max(np.abs(g["x_rel"]))),
        "stop_hits": float(stop_hits(g["x_rel"], travel_limit)),
        "force_rms": rms(g["force"]),
        "current_mean": float(np.mean(g["current"])),
        "coil_power": coil_power(g["current"], coil_resistance),
        "damper_power": _power(hist, "e_damper", k, fs),
        "damper_power_in": _power(hist, "e_in", k, fs),
        # over the whole run, the first second included: a reading at its end of scale is never settled away
        "clipped_share": _share(hist.get("clipped"), lambda c: c != 0),
        "range_fault_share": _share(hist.get("faults"), lambda f: (f & RANGE_FAULTS) != 0),
    }


def _share(x, pred) -> float:
    """The share of samples [-] for which ``pred`` holds (0 without the channel)."""
    if x is None or not len(x):
        return 0.0
    x = np.asarray(x)
    return float(np.count_nonzero(pred(x))) / len(x)


def _power(hist, key: str, k: int, fs: float) -> float:
    """Mean power [W] over the evaluated window from a cumulative energy [J] channel."""
    e = hist.get(key)
    if e is None or len(e) < 2:
        return float("nan")
    e = np.asarray(e, dtype=float)
    k = min(max(k - 1, 0), len(e) - 2)
    return float((e[-1] - e[k]) / ((len(e) - 1 - k) / fs))
