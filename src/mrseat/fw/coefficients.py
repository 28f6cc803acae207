"""Fixed-point coefficient design for the firmware controllers.

From physical parameters (b0, w0, wc, T, signal ranges) this computes the
integer coefficients that ``firmware/include/mrs/*.h`` use, each a
:class:`Coef` ``(m, sh)`` with value ``m * 2**-sh``: the largest shift that
keeps ``|m| < 2**31`` (31 significant bits whatever the magnitude), so a
coefficient as small as ADRC's l3 = 7.6e-8 (Table 3 at 2 kHz) keeps its
precision. Signal formats are those of ``firmware/include/mrs/formats.h``.

:func:`quantisation_report` lists each coefficient's relative rounding error;
:func:`headroom_report` says how close each fixed-point state came to
saturation on a run (see :mod:`mrseat.fw.twins`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace

from .. import presets
from ..errors import InputError

# signal formats (fraction bits), mirrored from firmware/include/mrs/formats.h
POS_FRAC = 24
VEL_FRAC = 20
ACC_FRAC = 16
FORCE_FRAC = 16
CUR_FRAC = 16
STATE_FRAC = 31
V0_FRAC = 27

MAX_SHIFT = 62


class CoefficientError(InputError):
    """A configuration the fixed point cannot hold: a coefficient too large, too small or not finite, or a law's
    parameters it cannot be designed from (one line)."""


@dataclass(frozen=True)
class Coef:
    """A real multiplier as mantissa and right shift: value = m * 2**-sh."""

    m: int
    sh: int

    @property
    def value(self) -> float:
        """The real value m / 2^sh."""
        return self.m / 2.0**self.sh

    def as_tuple(self) -> tuple[int, int]:
        """(mantissa, shift), as the C structs hold them."""
        return (self.m, self.sh)


def coef(value: float, name: str = "coefficient") -> Coef:
    """Quantise ``value`` with the most fraction bits that fit 31 bits of mantissa."""
    if not math.isfinite(value):
        raise CoefficientError(f"{name} is not finite ({value})")
    if value == 0.0:
        return Coef(0, 0)
    a = abs(value)
    if a >= 2.0**31:
        raise CoefficientError(f"{name} = {value:g} is too large for a 31-bit mantissa with a right shift")
    # largest sh with |round(value * 2^sh)| <= 2^31 - 1
    sh = min(MAX_SHIFT, 30 - math.floor(math.log2(a)))
    while sh > 0 and abs(round(value * 2.0**sh)) > 2**31 - 1:
        sh -= 1
    m = int(round(value * 2.0**sh))
    if abs(m) > 2**31 - 1:
        raise CoefficientError(f"{name} = {value:g} cannot be represented")
    if sh == MAX_SHIFT and abs(m) < 2**16:
        raise CoefficientError(f"{name} = {value:g} is too small to keep 16 significant bits")
    return Coef(m, sh)


def coef_group(values, names, mant_bits: int = 31) -> list[Coef]:
    """Coefficients with one shift (``mrs_mul2_coef``: x1 c1 + x2 c2 rounded once; the ADRC law: three
    products): the shift of the largest, so that it keeps ``mant_bits`` bits (|m| < 2^mant_bits) and
    each smaller one loses the difference of their exponents."""
    cs = [coef(v, n) for v, n in zip(values, names)]
    shifts = [c.sh for c, v in zip(cs, values) if v != 0.0]
    if not shifts:
        return cs
    sh = min(shifts) - (31 - mant_bits)
    while sh > 0 and any(abs(round(v * 2.0**sh)) > 2**mant_bits - 1 for v in values):
        sh -= 1
    if sh < 0:
        raise CoefficientError(f"{', '.join(names)}: too large for {mant_bits}-bit mantissas with a right shift")
    out = []
    for v, name in zip(values, names):
        m = int(round(v * 2.0**sh))
        if abs(m) > 2**mant_bits - 1:
            raise CoefficientError(f"{name} = {v:g} cannot be represented with shift {sh}")
        out.append(Coef(m, sh))
    return out


def q(value: float, frac_bits: int) -> int:
    """Round a physical value to an int32 with ``frac_bits`` fraction bits (saturated)."""
    x = int(round(value * 2.0**frac_bits))
    return max(-(2**31), min(2**31 - 1, x))


# Bounds the ADRC state formats are sized for (see adrc_state_shifts)
ADRC_V_BOUND = 4.0  # |y'| [m/s]: the seat's absolute velocity, with margin
ADRC_A_PLANT = 100.0  # |f| beyond the control's own b0 u [m/s^2]: ~10 g of unmodelled acceleration


def adrc_state_shifts(b0: float, T: float, f_max: float, v_bound: float = ADRC_V_BOUND,
                      a_plant: float = ADRC_A_PLANT) -> tuple[int, int]:
    """The formats of the observer states xi2 = T y' and xi3 = T^2 f: (xi2_sh, xi3_sh).

    xi2 is Q(-s2).(31+s2) m with the largest s2 for which T v_bound < 2**-s2, and xi3 (with U = b0 T^2
    u) Q(-s3).(31+s3) m with the largest s3 for which T^2 a_bound < 2**-s3, where a_bound = 2 (|b0|
    f_max / 1000 + a_plant): the total disturbance f = y'' - b0 u contains the control's own b0 u
    whenever the applied force is not the demanded one (limiter, clipping), with a factor 2 for the
    observer's transients. s2 <= s3 <= 30 (firmware/include/mrs/adrc.h). At 2 kHz with Table 3 this
    gives s2 = 8 (+-3.9 mm, 4 % used on the paper's road) and s3 = 11.
    """
    a_bound = 2.0 * (abs(b0) * f_max / 1000.0 + a_plant)
    s2 = max(0, min(30, math.floor(math.log2(1.0 / (T * v_bound)))))
    s3 = max(s2, min(30, math.floor(math.log2(1.0 / (T * T * a_bound)))))
    return s2, s3


def adrc_coeffs(b0: float, w0: float, wc: float, T: float, zeta: float = 1.0, f_max: float = 5000.0,
                c_ref: float | None = None, gamma: float = 1.0) -> dict:
    """Coefficients of ``mrs_adrc_coeffs_t`` (see firmware/include/mrs/adrc.h).

    Parameters: b0 [(m/s^2)/kN], w0 and wc [rad/s], T [s], zeta [-],
    f_max [N] the demand limit (the float law's u_max = 5 kN). The state formats
    come from :func:`adrc_state_shifts`; the gains that write or read xi2 and xi3
    carry them. With ``c_ref`` [N s/m] the comfort target of
    :class:`mrseat.controllers.laws.ADRCLaw` (no position term, kd' = c_ref b0 T /
    1000, ``gamma`` of the disturbance cancelled): the same C, other gains.
    """
    if b0 == 0 or w0 <= 0 or wc <= 0 or T <= 0:
        raise CoefficientError("ADRC needs b0 != 0, w0 > 0, wc > 0 and T > 0")
    beta = math.exp(-w0 * T)
    bT2 = b0 * T * T  # U = b0 T^2 u, u in kN
    if c_ref is None:
        kp_s, kd_s, g3 = (wc * T) ** 2, 2.0 * zeta * wc * T, 1.0
    else:
        if not (c_ref >= 0 and math.isfinite(c_ref)):
            raise CoefficientError(f"ADRC c_ref must be >= 0, got {c_ref!r}")
        kp_s, kd_s, g3 = 0.0, c_ref * b0 * T / 1000.0, float(gamma)
    s2, s3 = adrc_state_shifts(b0, T, f_max)
    # U [m] in Q0.31 -> F [N] in Q15.16: F = -1000 U / bT2
    u_to_force = -1000.0 / bT2 * 2.0 ** (FORCE_FRAC - STATE_FRAC)
    force_to_u = -bT2 / 1000.0 * 2.0 ** (STATE_FRAC - FORCE_FRAC)
    return {
        "l1": coef(1.0 - beta**3, "l1"),
        "l2": coef(1.5 * (1.0 - beta) ** 2 * (1.0 + beta) * 2.0**s2, "l2"),
        "l3": coef((1.0 - beta) ** 3 * 2.0**s3, "l3"),
        # the law F = f_ep ep - f_xi2 xi2 - f_xi3 xi3 (kp, kd and U -> F folded), three products summed
        # exactly and rounded once: one shift, 30-bit mantissas so that the 64-bit sum cannot wrap
        **dict(zip(("f_ep", "f_xi2", "f_xi3"),
                   coef_group((kp_s * u_to_force, kd_s * u_to_force * 2.0**-s2,
                               g3 * u_to_force * 2.0**-s3), ("f_ep", "f_xi2", "f_xi3"), mant_bits=30))),
        "force_to_u": coef(force_to_u * 2.0**s3, "force_to_u"),
        "xi2_sh": s2,
        "xi3_sh": s3,
        "f_max": q(f_max, FORCE_FRAC),
    }


def absmotion_coeffs(f_corner: float, T: float) -> dict:
    """Coefficients of ``mrs_absmotion_coeffs_t``."""
    if f_corner <= 0 or T <= 0:
        raise CoefficientError("f_corner and T must be positive")
    wb = 2.0 * math.pi * f_corner
    e = math.exp(-wb * T)
    g = (1.0 - e) / wb
    # one shift for all three: each update sums its two products before rounding (mrs_mul2_coef)
    ce, cga, cgv = coef_group((e, g * 2.0 ** (V0_FRAC - ACC_FRAC), g * 2.0 ** (STATE_FRAC - V0_FRAC)),
                              ("e", "g_a", "g_v"))
    return {"e": ce, "g_a": cga, "g_v": cgv}


def pid_coeffs(kp: float, ki: float, kd: float, T: float, f_d: float = 50.0, t_t: float = 0.1,
               f_max: float = 5000.0) -> dict:
    """Coefficients of ``mrs_pid_coeffs_t``; gains in kN/m, kN/(m s), kN s/m (Table 3 units)."""
    if T <= 0 or f_d <= 0 or t_t <= 0:
        raise CoefficientError("T, f_d and t_t must be positive")
    s = 2.0 ** (FORCE_FRAC - STATE_FRAC)
    ad = math.exp(-2.0 * math.pi * f_d * T)
    return {
        "c_p": coef(1000.0 * kp * s, "c_p"),
        "c_i": coef(1000.0 * ki * T * s, "c_i"),
        "c_d": coef(1000.0 * kd / T * s, "c_d"),
        "c_filt": coef(1.0 - ad, "c_filt"),
        "c_aw": coef(T / t_t, "c_aw"),
        "f_max": q(f_max, FORCE_FRAC),
    }


def quantisation_report(coeffs: dict) -> list[tuple[str, float, float]]:
    """(name, value, relative rounding error) for every Coef in a design."""
    out = []
    for k, c in coeffs.items():
        if isinstance(c, Coef) and c.m != 0:
            out.append((k, c.value, 0.5 / abs(c.m)))
    return out


def headroom_report(peaks: dict[str, tuple[int, int]]) -> list[tuple[str, int, float, float]]:
    """(state, peak |value| in LSB, fraction of full scale, headroom in bits) per state.

    ``peaks`` maps a state name to (largest |value| on a run, full scale in
    LSB: 2**31 for an int32 state). A state at its
    limit has 0 bits of headroom and is reported as saturated.
    """
    out = []
    for k, (v, full) in peaks.items():
        frac = abs(v) / float(full)
        bits = -math.log2(frac) if frac > 0 else float("inf")
        out.append((k, abs(v), frac, bits))
    return out


def format_headroom(rows) -> str:
    """The rows of :func:`headroom_report` as a text table (peak, fraction of full scale, headroom in bits)."""
    lines = [f"{'state':22s} {'peak [LSB]':>21s} {'of full scale':>14s} {'headroom [bit]':>15s}"]
    for k, v, frac, bits in rows:
        # outputs (out.*) are measured against their configured clamp: reaching it is by design
        at_limit = "  at its limit" if k.startswith("out.") else "  SATURATED"
        flag = at_limit if frac >= 1.0 - 1e-12 else ("  < 2 bits" if bits < 2 else "")
        lines.append(f"{k:22s} {v:21d} {100 * frac:13.5f}% {bits:15.1f}{flag}")
    return "\n".join(lines)


def format_design(cfg: dict) -> str:
    """Every coefficient of a controller configuration: mantissa, shift, value, rounding error."""
    lines = [f"{'coefficient':22s} {'mantissa':>12s} {'shift':>6s} {'value':>16s} {'rel. rounding':>14s}"]

    def walk(prefix, d):
        for k, v in d.items():
            name = prefix + k
            if isinstance(v, dict):
                walk(name + ".", v)
            elif isinstance(v, list):
                for i, c in enumerate(v):
                    walk(f"{name}.", {str(i): c})
            elif isinstance(v, Coef):
                err = 0.5 / abs(v.m) if v.m else 0.0
                lines.append(f"{name:22s} {v.m:12d} {v.sh:6d} {v.value:16.9g} {err:14.2e}")
            elif v is None or isinstance(v, str):
                lines.append(f"{name:22s} {'(model: ' + v + ')' if v else '(none)':>12s}")
            else:
                lines.append(f"{name:22s} {int(v):12d} {'':6s} {'(integer)':>16s}")

    walk("", cfg)
    return "\n".join(lines)


def hysteresis_coeffs(p, play: float = 0.0) -> dict:
    """Coefficients of ``mrs_hyst_coeffs_t`` from BoucWenParams ``p`` (needs n = 1, gamma > beta) and the
    deflection's play [m] (0: none)."""
    if not (0.0 <= play < 0.01):
        raise CoefficientError(f"hysteresis play must be in [0, 10 mm), got {play!r} m")
    if p.n != 1.0:
        raise CoefficientError(f"the firmware hysteresis observer needs n = 1 (damper has n = {p.n:g})")
    if not p.gamma > p.beta:
        raise CoefficientError("the firmware hysteresis observer needs gamma > beta")
    k_with = (p.gamma + p.beta) * 1000.0  # 1/m
    k_against = (p.gamma - p.beta) * 1000.0
    rho = k_with / k_against
    if not rho < 2.0:
        raise CoefficientError(f"the firmware hysteresis observer needs (gamma + beta) / (gamma - beta) < 2 "
                          f"(Q2.30), i.e. gamma > 3 beta; this damper has {rho:.3f}")
    return {
        "k_with": coef(k_with, "k_with"),
        "k_against": coef(k_against, "k_against"),
        "rho": q(rho, 30),
        "inv_rho": coef(1.0 / rho, "inv_rho"),
        "play": q(play, POS_FRAC),
    }


COMFORT_GAINS = ("g_x", "g_v", "g_q", "g_b", "g_v0", "g_a0")


def comfort_coeffs(gains: dict | None, seat, T: float, f_max: float = 5000.0) -> dict:
    """Coefficients of ``mrs_comfort_coeffs_t`` (firmware/include/mrs/comfort.h) from the comfort law's gains
    (:func:`mrseat.controllers.comfort.lqg_gains` or ``skyhook_gains``; None: all zero) and the nominal
    seat (ms, ks, k1, c1) at the control period T [s]."""
    g = {k: 0.0 for k in COMFORT_GAINS} if gains is None else {k: float(gains[k]) for k in COMFORT_GAINS}
    seat = seat.design() if hasattr(seat, "design") else seat  # the 2-DOF view a law is designed on
    if T <= 0 or seat.c1 <= 0:
        raise CoefficientError("the comfort law needs T > 0 and a body damping c1 > 0")
    e_q = math.exp(-seat.k1 * T / seat.c1)
    pos_to_f = 2.0 ** (FORCE_FRAC - POS_FRAC)
    # b = ms a_seat + ks x + F_model folded into both dot products (comfort.h)
    gq_b = (1.0 - e_q) / seat.k1 * 2.0 ** (POS_FRAC - FORCE_FRAC)  # Q15.16 N -> Q7.24 m
    qv = (e_q, gq_b * seat.ms, gq_b * seat.ks * pos_to_f, gq_b)
    fv = ((g["g_x"] + g["g_b"] * seat.ks) * pos_to_f, g["g_v"] * 2.0 ** (FORCE_FRAC - VEL_FRAC), g["g_q"] * pos_to_f,
          g["g_b"] * seat.ms, g["g_b"], g["g_v0"] * 2.0 ** (FORCE_FRAC - V0_FRAC), g["g_a0"])
    qn, fn = ("q_q", "q_as", "q_x", "q_fm"), ("f_x", "f_v", "f_q", "f_as", "f_fm", "f_v0", "f_a0")
    qc = coef_group(qv, qn, mant_bits=28)
    # no gains (a law that is not the comfort law): zero mantissas with a valid shift
    fc = coef_group(fv, fn, mant_bits=28) if any(fv) else [Coef(0, 1)] * len(fn)
    for c, what in ((qc[0], "the compression sum"), (fc[0], "the force sum")):
        if not 1 <= c.sh <= 31:
            raise CoefficientError(f"the comfort law's {what} needs a shift in [1, 31], got {c.sh}: gains out of range")
    out = {k: c.m for k, c in zip(qn, qc)}
    out["q_sh"] = qc[0].sh
    out.update({k: c.m for k, c in zip(fn, fc)})
    out["f_sh"] = fc[0].sh
    out["f_max"] = q(f_max, FORCE_FRAC)
    return out


SKY_BANDS = 4  # sky.h MRS_SKY_BANDS
#: the deflection mean square's scale in sky.c: m^2 2^38
SKY_SEV_SCALE = 2.0**38
#: the end zone's scales in sky.c: -2 a_end Q.16 m/s^2 (|.| below 2^28: SKY_A2_LIMIT m/s^2), its excess squared
#: velocity rounded to Q.20 m^2/s^2
SKY_A2_FRAC, SKY_EX_FRAC = 16, 20
SKY_A2_LIMIT = 2.0 ** (28 - SKY_A2_FRAC)


def sky_coeffs(gain_sets: list | None = None, *, T: float, sev_edges=(), t_sev: float = 2.0, x_stop: float = 0.0,
               a_end: float = 0.0, g_end: float = 0.0, mass_scale=(1.0, 0.0), weight: float = 0.0,
               f_max: float = 5000.0) -> dict:
    """Coefficients of ``mrs_sky_coeffs_t`` (firmware/include/mrs/sky.h): one gain set per severity band
    (``g_x``, ``g_v``, ``g_v0`` [N/m, N s/m, N s/m], :mod:`mrseat.controllers.comfort`; None: all zero), the
    bands' edges [m of deflection rms] and the running rms's time constant [s], the end zone (``x_stop`` [m],
    ``a_end`` [m/s^2], ``g_end`` [kg/m]: :class:`mrseat.controllers.comfort.Adaptation`), the mass scale ``(w0, w1)``: the suspended mass over the gains'
    reference mass as w0 + w1 W for a weight setting W [kg] (``(1, 0)``: none), the default ``weight`` [kg]
    until one arrives over CAN, at the control period T [s]."""
    sets = list(gain_sets or [{"g_x": 0.0, "g_v": 0.0, "g_v0": 0.0}])
    edges = [float(e) for e in sev_edges]
    if len(edges) > SKY_BANDS - 1 or len(sets) not in (1, len(edges) + 1):
        raise CoefficientError(f"the adaptive skyhook takes up to {SKY_BANDS - 1} severity edges and a gain set per band")
    if len(sets) == 1:
        sets = sets * (len(edges) + 1)
    bands = []
    for g in sets + [sets[-1]] * (SKY_BANDS - len(sets)):
        vals = (g["g_x"] * 2.0 ** (FORCE_FRAC - POS_FRAC), g["g_v"] * 2.0 ** (FORCE_FRAC - VEL_FRAC),
                g["g_v0"] * 2.0 ** (FORCE_FRAC - V0_FRAC))
        cs = coef_group(vals, ("f_x", "f_v", "f_v0"), mant_bits=28) if any(vals) else [Coef(0, 1)] * 3
        sh = next((c.sh for c, v in zip(cs, vals) if v != 0.0), 1)
        if not 1 <= sh <= 31:
            raise CoefficientError(f"the adaptive skyhook's gains need a shift in [1, 31], got {sh}: gains out of range")
        bands.append({"f_x": cs[0].m, "f_v": cs[1].m, "f_v0": cs[2].m, "f_sh": sh})
    if edges and not t_sev > 0:
        raise CoefficientError("the severity's time constant must be positive")
    sev_a = 1.0 - math.exp(-T / t_sev) if edges else 0.0
    w0, w1 = mass_scale
    if not (0 <= weight <= 255):
        raise CoefficientError(f"the default weight setting must be 0..255 kg, got {weight:g}")
    if not 0 <= a_end < SKY_A2_LIMIT / 2.0:
        raise CoefficientError(f"the end zone's deceleration must be in [0, {SKY_A2_LIMIT / 2:g}) m/s^2, got {a_end:g}")
    return {"band": bands, "n_edges": len(edges), "sev_a": q(sev_a, 31),
            "sev_edge": [q(e * e * SKY_SEV_SCALE, 0) for e in edges] + [0] * (SKY_BANDS - 1 - len(edges)),
            "x_stop": q(x_stop, POS_FRAC), "na2_end": -q(2.0 * a_end, SKY_A2_FRAC),
            "g_end": coef(g_end * 2.0 ** (FORCE_FRAC - SKY_EX_FRAC) if x_stop > 0 else 0.0, "g_end"),
            "w0": q(w0, 29), "w1": q(w1, 29), "w_default": int(round(weight)), "f_max": q(f_max, FORCE_FRAC)}


def driver_coeffs(tau: float, T: float, on: bool = True) -> dict:
    """Coefficients of ``mrs_driver_coeffs_t`` (firmware/include/mrs/driver.h): the lag's inverse for a
    driver time constant ``tau`` [s] at the period ``T`` [s]; off when ``tau`` is 0 or ``on`` is false."""
    if not (tau >= 0 and math.isfinite(tau)) or T <= 0:
        raise CoefficientError(f"the driver model needs tau >= 0 and T > 0, got tau={tau!r}")
    if not on or tau == 0:
        return {"e": Coef(0, 0), "one_e": Coef(0, 0), "g": Coef(0, 0), "neg_ge": Coef(0, 0), "on": 0}
    e = math.exp(-T / tau)
    ce, c1e = coef_group((e, 1.0 - e), ("e", "one_e"))
    cg, cge = coef_group((1.0 / (1.0 - e), -e / (1.0 - e)), ("g", "neg_ge"))
    return {"e": ce, "one_e": c1e, "g": cg, "neg_ge": cge, "on": 1}


def damper_coeffs(p) -> dict:
    """Coefficients of ``mrs_damper_coeffs_t`` from BoucWenParams ``p`` (Table 2 units: mm, N)."""
    zsat = p.z_sat
    # c0_v[k] and alpha_z[k] share their shift: the firmware sums their two products before rounding
    pairs = [coef_group((c * 1000.0 * 2.0 ** (FORCE_FRAC - VEL_FRAC), a * zsat * 2.0 ** (FORCE_FRAC - 30)),
                        (f"c0_{k}", f"alpha_{k}"))
             for k, (c, a) in enumerate(zip(p.c0_poly, p.alpha_poly))]
    return {
        "c0_v": [cv for cv, _ in pairs],
        "alpha_z": [ca for _, ca in pairs],
        "k0_x": coef(p.k0 * 1000.0 * 2.0 ** (FORCE_FRAC - POS_FRAC), "k0_x"),
        "k0_x0": q(p.k0 * p.x0, FORCE_FRAC),
        "i_max": q(p.current_max, CUR_FRAC),
    }


#: supervisor defaults (SI); see firmware/include/mrs/supervisor.h and the README
SUPERVISOR_DEFAULTS = {
    "x_limit": 0.10,      # m: deflection range +-
    "v_max": 10.0,        # m/s: the paper's white base velocity peaks near 5 m/s at 2 kHz
    "a_max": 30000.0,     # m/s^2: likewise its floor acceleration reaches ~1e4 m/s^2
    "f_max": 20000.0,     # N
    "dx_max": 0.005,      # m per period (10 m/s at 2 kHz)
    "stale_limit": 2,     # periods
    "cmd_timeout": 100,   # periods
    "recover_count": 10,  # periods
    "monitor_timeout": 0.025,  # s: the FORCE frame's readings (100 Hz) may miss one frame, not two
    "i_failsafe": 0.3,    # A
    "slew": None,         # A per period; None: i_max (the driver's own bandwidth)
}


def supervisor_cfg(i_max: float, T: float, **overrides) -> dict:
    """The supervisor's configuration in the firmware's Q formats from ``i_max`` [A], the period ``T`` [s] and
    the settings of :data:`SUPERVISOR_DEFAULTS` (SI units) changed by ``overrides``; one-line
    :class:`CoefficientError` on a value out of range.
    """
    s = {**SUPERVISOR_DEFAULTS, **overrides}
    unknown = set(overrides) - set(SUPERVISOR_DEFAULTS)
    if unknown:
        raise CoefficientError(f"unknown supervisor settings: {', '.join(sorted(unknown))}")
    if not 0.0 <= s["i_failsafe"] <= i_max:
        raise CoefficientError(f"fail-safe current {s['i_failsafe']} A outside [0, {i_max}] A")
    slew = i_max if s["slew"] is None else s["slew"]
    if slew <= 0:
        raise CoefficientError("slew must be positive")
    for k in ("stale_limit", "cmd_timeout", "recover_count"):
        if not 0 <= int(s[k]) <= 65535:
            raise CoefficientError(f"{k} must be 0..65535 periods")
    if not s["monitor_timeout"] > 0:
        raise CoefficientError("monitor_timeout must be positive [s]")
    monitor_limit = int(round(s["monitor_timeout"] / T))
    if not 1 <= monitor_limit <= 65535:
        raise CoefficientError(f"monitor_timeout {s['monitor_timeout']} s is {monitor_limit} periods: must be 1..65535")
    return {
        "x_min": q(-s["x_limit"], POS_FRAC), "x_max": q(s["x_limit"], POS_FRAC),
        "v_max": q(s["v_max"], VEL_FRAC), "a_max": q(s["a_max"], ACC_FRAC), "f_max": q(s["f_max"], FORCE_FRAC),
        "dx_max": q(s["dx_max"], POS_FRAC),
        "stale_limit": int(s["stale_limit"]), "cmd_timeout": int(s["cmd_timeout"]),
        "recover_count": int(s["recover_count"]), "monitor_limit": monitor_limit,
        "i_max": q(i_max, CUR_FRAC), "i_failsafe": q(s["i_failsafe"], CUR_FRAC), "slew": q(slew, CUR_FRAC),
    }


#: the E2E receivers' defaults (firmware/include/mrs/e2e.h; DOMAIN.md section 9), SENSOR and FORCE alike:
#: a valid frame may follow the last one with one lost between (FORCE gets no check in the periods it
#: is not due, so its jump cannot grow), two frames in sequence resynchronise after a wrong sequence;
#: the state machine counts over the last 8 checks: VALID from INIT with 1 OK and at most 2 errors,
#: stays VALID with 1 OK and at most 2 errors, returns from INVALID with 3 OK and at most 1 error.
E2E_DEFAULTS = {
    "rx": {"max_delta_init": 1, "sync_frames": 2},
    "sm": {"window": 8, "min_ok_init": 1, "max_err_init": 2, "min_ok_valid": 1, "max_err_valid": 2,
           "min_ok_invalid": 3, "max_err_invalid": 1},
}
STATUS_RATE = 10.0  # Hz: the STATUS frame


def ecu_config(T: float, status_rate: float = STATUS_RATE, e2e: dict | None = None) -> dict:
    """The ECU's configuration besides the controller's (``mrs_ecu_cfg_t``: can, status_every) for a control
    period ``T`` [s]; ``e2e`` overrides :data:`E2E_DEFAULTS` per part (``{"sm": {"window": 4}}``)."""
    can = {k: dict(v) for k, v in E2E_DEFAULTS.items()}
    for part, vals in (e2e or {}).items():
        if part not in can:
            raise CoefficientError(f"unknown E2E setting group {part!r}: rx or sm")
        unknown = set(vals) - set(can[part])
        if unknown:
            raise CoefficientError(f"unknown E2E {part} settings: {', '.join(sorted(unknown))}")
        can[part].update({k: int(v) for k, v in vals.items()})
    rx, sm = can["rx"], can["sm"]
    if not (1 <= rx["max_delta_init"] <= 14 and 1 <= rx["sync_frames"] <= 14):
        raise CoefficientError("E2E max_delta_init and sync_frames must be 1..14")
    if not 1 <= sm["window"] <= 16 or any(not 0 <= sm[k] <= sm["window"] for k in sm if k != "window"):
        raise CoefficientError("E2E window must be 1..16 and its counts within it")
    if not (status_rate > 0 and math.isfinite(status_rate)):
        raise CoefficientError(f"status rate must be positive, got {status_rate} Hz")
    every = int(round(1.0 / (T * status_rate)))
    if not 1 <= every <= 65535:
        raise CoefficientError(f"a STATUS every {every} periods: the rate must give 1..65535 periods")
    return {"can": can, "status_every": every}


LAWS = {"passive": 0, "adrc": 1, "pid": 2, "comfort": 3, "sky": 4}
INVERSES = {"analytic": 0, "anfis": 1, "lookup": 2}


def controller_config(law: str, damper, T: float, adrc: dict | None = None, pid: dict | None = None,
                      f_corner: float = 0.2, passive_current: float = 0.0, inverse: str = "analytic",
                      comfort: dict | None = None, seat=None, lag_comp: bool = False, play: float = 0.0,
                      sky: dict | None = None, idle: bool = False, **supervisor) -> dict:
    """The whole ``mrs_controller_cfg_t`` as a nested dict.

    Parameters
    ----------
    law : {"passive", "adrc", "pid", "comfort", "sky"}
    damper : BoucWenParams
        the damper model (limiter, inverse, hysteresis observer; its tau for the driver)
    T : float  control period [s]
    adrc : dict
        b0, w0, wc (default: the tuned preset), or b0, w0, c_ref, gamma (the comfort target)
    pid : dict
        kp, ki, kd (default: Table 3)
    comfort : dict
        the comfort law's gains (``g_x`` ... ``g_a0``, :mod:`mrseat.controllers.comfort`)
    sky : dict
        the adaptive skyhook's settings (the arguments of :func:`sky_coeffs` but T)
    seat : SeatParams
        the nominal seat the comfort law rebuilds its state with (default: Table 4)
    lag_comp : bool
        invert the driver lag (damper.tau) in the firmware (driver.h)
    play : float
        the hysteresis observer's deflection play [m]
    idle : bool
        the idle rule (controller.h, :mod:`mrseat.controllers.chain`): 0 A unless the demand is dissipative and
        more than 0 A gives
    supervisor : overrides of SUPERVISOR_DEFAULTS
    """
    if law not in LAWS:
        raise CoefficientError(f"unknown law {law!r}; use one of {', '.join(LAWS)}")
    if inverse not in INVERSES:
        raise CoefficientError(f"unknown inverse {inverse!r}; use one of {', '.join(INVERSES)}")
    a = adrc or presets.gains("adrc-tuned")
    p = pid or presets.gains("pid-table3")
    if law == "comfort" and comfort is None:
        raise CoefficientError("the comfort law needs its gains")
    if seat is None:
        seat = _nominal_seat()
    return {
        "law": LAWS[law],
        "inverse": INVERSES[inverse],
        "idle": 1 if idle else 0,
        "passive_current": q(passive_current, CUR_FRAC),
        "adrc": adrc_coeffs(a["b0"], a["w0"], a.get("wc", 1.0), T, c_ref=a.get("c_ref"), gamma=a.get("gamma", 1.0)),
        "pid": pid_coeffs(p["kp"], p["ki"], p["kd"], T),
        "comfort": comfort_coeffs(comfort, seat, T),
        "sky": sky_coeffs(T=T, **(sky or {})),
        "driver": driver_coeffs(damper.tau, T, on=lag_comp),
        "est": absmotion_coeffs(f_corner, T),
        "hyst": hysteresis_coeffs(damper, play),
        "damper": damper_coeffs(damper),
        "sup": supervisor_cfg(damper.current_max, T, **supervisor),
        # the compiled models (pointers, set by mrseat.fw.binding) for the ANFIS and lookup inverses
        "anfis": "default" if inverse == "anfis" else None,
        "lookup": "default" if inverse == "lookup" else None,
    }


def _nominal_seat():
    """Table 4's seat from its data file (``seat_table4.json``): ms, ks, m1, k1, c1 in SI units, what the
    comfort coefficients need (read here, not through :mod:`mrseat.models.seat`, which sits a layer above)."""

    p = presets.load("seat", "table4", "mrseat-seat/1")["parameters"]
    return SimpleNamespace(**{k: float(presets.value(p, k, "seat_table4.json")) for k in ("m1", "ms", "c1", "k1", "ks")})
