"""Generate the bit-exact vector files shared by the Python and C tests.

``python -m tools.vectors [--check] [--out DIR]`` writes (or, with
``--check``, compares against) the files in ``tests/vectors/``:

- ``fixed_ops.csv``: the arithmetic of ``fixed.h``, columns ``op,a,b,c,d,expected``
  (unused inputs 0); read by ``firmware/tests/test_vectors.c`` and
  ``tests/firmware/test_fixedpoint.py``;
- ``adrc_<preset>.csv``, ``pid_table3.csv``, ``absmotion.csv``: controller
  sequences. Lines ``#coef NAME M SH`` and ``#int NAME V`` give the
  coefficients; then a header row and one row a sample: the inputs, then the
  expected outputs of the bit-exact integer model (:mod:`mrseat.fw.twins`).
  Read by ``firmware/tests/test_controllers.c`` and ``tests/firmware/test_fxcontrol.py``;
- ``controller_<law>.csv``: the whole ``mrs_controller_step`` with injected faults
  (stale samples, implausible values, a command timeout, a disabled spell); the
  nested configuration as ``#coef adrc.l1 M SH`` lines.

Inputs come from Python's seeded Mersenne Twister with integer arithmetic
only, so every file regenerates byte-identically; CI fails on a stale file.
"""
from __future__ import annotations

import hashlib
import math
import random
import sys
from importlib import resources
from pathlib import Path

import numpy as np
from mrseat.anfis.inverse import end_current
from mrseat.anfis.model import load
from mrseat.can import frames
from mrseat.can.frames import frame_values
from mrseat.controllers.comfort import lqg_gains, skyhook_gains
from mrseat.controllers.laws import ADRC_PRESETS, PID_PRESETS
from mrseat.fw import coefficients, twins
from mrseat.fw import fixedpoint as fx
from mrseat.fw.binding import Ecu
from mrseat.fw.coefficients import Coef, ecu_config
from mrseat.gen.anfis import lookup_table
from mrseat.gen.config import T_CONTROL, c_initialiser, default_config
from mrseat.gen.contract import generator_main
from mrseat.models.bouc_wen import BoucWenParams
from mrseat.models.plant import Plant
from mrseat.models.seat import SeatParams
from mrseat.scenario import Scenario
from mrseat.training.data import white_noise_set

GENERATOR_VERSION = 2
SEED = 20250214

#: op name -> (function, number of inputs used)
OPS = {
    "add": (fx.add_sat_s32, 2),
    "sub": (fx.sub_sat_s32, 2),
    "neg": (fx.neg_sat_s32, 1),
    "mul_shift": (fx.mul_shift_s32, 3),
    "mul_coef": (fx.mul_shift_s32, 3),  # mrs_mul_coef(a, {b, c}): the same value, computed by words
    "mul_q31": (fx.mul_q31, 2),
    "mul_q15": (fx.mul_q15, 2),
    "shl": (fx.shl_sat_s32, 2),
    "shr_round": (fx.shr_round_s32, 2),
    "clamp": (fx.clamp_s32, 3),
    "mac_shift": (fx.mac_shift_s32, 4),
    "add_s64": (fx.add_sat_s64, 2),
    "sub_s64": (fx.sub_sat_s64, 2),
    "scale_s64": (fx.scale_s64, 2),
    "hi_s64": (fx.hi_s64, 1),
    "isqrt_u64": (math.isqrt, 1),
    "isqrt_u32": (math.isqrt, 1),
    "div_s64": (lambda n, d: (abs(n) // abs(d)) * (1 if (n < 0) == (d < 0) else -1), 2),  # C: toward zero
}

_EDGE32 = [0, 1, -1, 2, -2, fx.INT32_MAX, fx.INT32_MIN, fx.INT32_MAX - 1, fx.INT32_MIN + 1,
           1 << 30, -(1 << 30), (1 << 15), -(1 << 15), 12345678, -12345678]
_EDGE16 = [0, 1, -1, fx.INT16_MAX, fx.INT16_MIN, 1 << 14, -(1 << 14), 3, -3]


def _rand32(rng: random.Random) -> int:
    # mix of full-range and small magnitudes so rounding ties and saturation both occur
    k = rng.randrange(4)
    if k == 0:
        return rng.randint(fx.INT32_MIN, fx.INT32_MAX)
    bits = rng.choice([4, 12, 20, 28, 31])
    return rng.randint(-(1 << bits), (1 << bits) - 1)


def _arith_rows(rng: random.Random) -> list:
    """Rows of the 32-bit operations: every pair of edge values, rounding ties, random operands."""
    rows = []
    for a in _EDGE32:
        for b in _EDGE32:
            rows.append(("add", a, b, 0, 0))
            rows.append(("sub", a, b, 0, 0))
            rows.append(("mul_q31", a, b, 0, 0))
            for sh in (0, 1, 15, 31, 32, 47, 62):
                rows.append(("mul_shift", a, b, sh, 0))
        rows.append(("neg", a, 0, 0, 0))
        for sh in (0, 1, 2, 15, 16, 30, 31):
            rows.append(("shl", a, sh, 0, 0))
            rows.append(("shr_round", a, sh, 0, 0))
    for a in _EDGE16:
        for b in _EDGE16:
            rows.append(("mul_q15", a, b, 0, 0))
    # exact rounding ties: odd multiples of 2^(shift-1)
    for sh in (1, 4, 16, 31):
        for m in (-3, -1, 1, 3):
            x = m * (1 << (sh - 1))
            if fx.INT32_MIN <= x <= fx.INT32_MAX:
                rows.append(("shr_round", x, sh, 0, 0))
    for _ in range(2000):
        a, b, c = _rand32(rng), _rand32(rng), _rand32(rng)
        rows.append(("add", a, b, 0, 0))
        rows.append(("sub", a, b, 0, 0))
        rows.append(("mul_shift", a, b, rng.randrange(0, 63), 0))
        rows.append(("mul_q31", a, b, 0, 0))
        rows.append(("mul_q15", fx.sat_s16(a >> 16), fx.sat_s16(b >> 16), 0, 0))
        rows.append(("shl", a, rng.randrange(0, 32), 0, 0))
        rows.append(("shr_round", a, rng.randrange(0, 32), 0, 0))
        lo, hi = sorted((b, c))
        rows.append(("clamp", a, lo, hi, 0))
        rows.append(("mac_shift", a, b, c, rng.randrange(0, 63)))
    return rows


def _root_rows(rng: random.Random) -> list:
    """Rows of the integer square roots (64 and 32 bits): edges, squares and their neighbours, random."""
    rows = []
    # integer square root over the int64 range the inverse uses (its discriminant is >= 0): edges,
    # squares and their neighbours (where a root estimate is most easily off by one), random magnitudes
    for x in (0, 1, 2, 3, 4, 15, 16, 17, (1 << 32) - 1, 1 << 32, (1 << 32) + 1, (1 << 62) - 1, 1 << 62,
              (1 << 63) - 1, ((1 << 31) + 1) ** 2, ((1 << 31) + 1) ** 2 - 1):
        rows.append(("isqrt_u64", x, 0, 0, 0))
    for _ in range(1500):
        r = rng.randrange(0, 1 << 31) | (1 << rng.randrange(0, 31))
        for x in (r * r - 1, r * r, r * r + 1, r * r + 2 * r):
            if 0 <= x < (1 << 63):
                rows.append(("isqrt_u64", x, 0, 0, 0))
        rows.append(("isqrt_u64", rng.randrange(0, 1 << rng.randrange(1, 64)) >> 1, 0, 0, 0))
    # the 32-bit root (table seed, one Newton step): every seed interval's ends and middle, squares
    for i in range(64, 256):
        for x in ((i << 24), (i << 24) + (1 << 23), ((i + 1) << 24) - 1):
            for sh in (0, 2, 8, 16, 30):
                if (x >> sh) > 0:
                    rows.append(("isqrt_u32", x >> sh, 0, 0, 0))
    for x in (0, 1, 2, 3, 4, 0xFFFFFFFF, 0xFFFE0001, 0xFFFE0000):
        rows.append(("isqrt_u32", x, 0, 0, 0))
    for _ in range(1000):
        r = rng.randrange(1, 1 << 16)
        for x in (r * r - 1, r * r):
            rows.append(("isqrt_u32", x, 0, 0, 0))
    return rows


def _div_rows(rng: random.Random) -> list:
    """Rows of the 64-bit division: the firmware's dividends and divisors at their edges, random."""
    rows = []
    # 64-bit division as the firmware uses it (dividends up to ~2^58, divisors of 1..33 bits, both signs)
    for n in (0, 1, -1, 65535, -65536, (1 << 47) - 1, -(1 << 47), (1 << 62) + 12345, -(1 << 62) - 7):
        for dv in (1, -1, 3, -7, 65536, (1 << 31) - 1, -(1 << 31), (1 << 32) - 1, 1 << 32, -(1 << 33) - 1):
            rows.append(("div_s64", n, dv, 0, 0))
    for _ in range(3000):
        n = rng.randint(-(1 << 62), 1 << 62) >> rng.randrange(0, 62)
        dv = (rng.randint(-(1 << 33), 1 << 33) >> rng.randrange(0, 33)) or 1
        rows.append(("div_s64", n, dv, 0, 0))
    return rows


def _coef_rows(rows: list) -> list:
    """Rows of ``mrs_mul_coef``: every mul_shift row of ``rows`` again, and the words' edges at every shift."""
    # mrs_mul_coef computes mul_shift on the product's two 32-bit words (fixed.h): the same value on
    # every mul_shift row, and on every shift 0..62 at the words' edges (rounding carry, saturation)
    out = [("mul_coef",) + r[1:] for r in rows if r[0] == "mul_shift"]
    for sh in range(63):
        for a in (fx.INT32_MAX, fx.INT32_MIN, 1 << 30, -(1 << 30) - 1, 46341, -3):
            for m in (fx.INT32_MAX, fx.INT32_MIN + 1, fx.INT32_MIN, 1 << 30, -1, 1 << 16):
                out.append(("mul_coef", a, m, sh, 0))
    return out


def _s64_rows(rng: random.Random) -> list:
    """Rows of the observer's 64-bit sums and scalings: the edges, random operands."""
    rows = []
    # the 64-bit sums and scalings of the observer (overflow-checked adds, shifts on the two words)
    e64 = [0, 1, -1, fx.INT64_MAX, fx.INT64_MIN, fx.INT64_MAX - 1, fx.INT64_MIN + 1, 1 << 62, -(1 << 62),
           (1 << 32) - 1, -(1 << 32), 0x7FFFFFFF80000000, -0x7FFFFFFF80000000]
    for a in e64:
        for b in e64:
            rows.append(("add_s64", a, b, 0, 0))
            rows.append(("sub_s64", a, b, 0, 0))
    for a in e64 + [(1 << 31) - 1, 1 << 31, -(1 << 31), -(1 << 31) - 1, fx.INT64_MAX - (1 << 31),
                    fx.INT64_MAX - (1 << 31) + 1, (5 << 32) + (1 << 31), -(5 << 32) + (1 << 31)]:
        rows.append(("hi_s64", a, 0, 0, 0))
    for a in (0, 1, -1, (1 << 62) - 1, -(1 << 62), 3 << 40, -(3 << 40) - 1, 0x1234567890AB, fx.INT64_MAX,
              fx.INT64_MIN):
        for n in range(-31, 63):
            if n > 0 and abs(a) >= (1 << 62):
                continue  # a rounding right shift needs |x| < 2^62 (fixed.h)
            rows.append(("scale_s64", a, n, 0, 0))
    for _ in range(2000):
        a = rng.randint(fx.INT64_MIN, fx.INT64_MAX) >> rng.randrange(0, 63)
        b = rng.randint(fx.INT64_MIN, fx.INT64_MAX) >> rng.randrange(0, 3)
        rows.append(("add_s64", a, b, 0, 0))
        rows.append(("sub_s64", a, b, 0, 0))
        x = rng.randint(-(1 << 62) + 1, (1 << 62) - 1) >> rng.randrange(0, 40)
        rows.append(("scale_s64", x, rng.randrange(-31, 63), 0, 0))
        rows.append(("hi_s64", a, 0, 0, 0))
    return rows


def _cases(rng: random.Random):
    """Every row of ``fixed_ops.csv`` with its result from the twin (:mod:`mrseat.fw.fixedpoint`), in the file's
    order (``rng`` draws the random operands)."""
    rows = _arith_rows(rng) + _root_rows(rng) + _div_rows(rng)
    rows += _coef_rows(rows)
    rows += _s64_rows(rng)
    out = []
    for op, a, b, c, d in rows:
        fn, n = OPS[op]
        args = (a, b, c, d)[:n]
        out.append((op, a, b, c, d, fn(*args)))
    return out


def render() -> str:
    """The full text of ``fixed_ops.csv``."""
    rng = random.Random(SEED)
    body = ["op,a,b,c,d,expected"]
    body += [",".join(str(v) for v in row) for row in _cases(rng)]
    text = "\n".join(body) + "\n"
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    banner = (
        "# Generated by tools.vectors (generator version "
        f"{GENERATOR_VERSION}, seed {SEED}); do not edit.\n"
        "# Regenerate: python -m tools.vectors\n"
        f"# rows: {len(body) - 1}, body sha256: {digest}\n"
    )
    return banner + text


# -- controller sequences -------------------------------------------------------
#: control period of the vector sequences [s] (the paper's 2 kHz)
T_VEC = 5e-4
N_SEQ = 4000


def _walk(rng: random.Random, n: int, step_bits: int, lim: int, spikes: bool = True) -> list[int]:
    """A bounded integer random walk with occasional jumps to the int32 extremes."""
    out, x, v = [], 0, 0
    for k in range(n):
        v += rng.randint(-(1 << step_bits), 1 << step_bits)
        v -= v >> 6  # mild damping keeps it wandering, not drifting
        x = max(-lim, min(lim, x + v))
        val = x
        if spikes and rng.random() < 0.004:
            val = rng.choice([fx.INT32_MAX, fx.INT32_MIN, fx.INT32_MAX - 7, fx.INT32_MIN + 3])
        out.append(val)
    return out


def _banner(kind: str, extra: str) -> str:
    return (f"# Generated by tools.vectors (generator version {GENERATOR_VERSION}, seed {SEED}); "
            "do not edit.\n# Regenerate: python -m tools.vectors\n"
            f"# {kind}: {extra}\n")


def _coef_lines(coeffs: dict) -> str:
    lines = []
    for k, v in coeffs.items():
        if isinstance(v, Coef):
            lines.append(f"#coef {k} {v.m} {v.sh}")
        else:
            lines.append(f"#int {k} {int(v)}")
    return "\n".join(lines) + "\n"


def render_adrc(preset: str) -> str:
    p = ADRC_PRESETS[preset]
    c = coefficients.adrc_coeffs(p["b0"], p["w0"], p["wc"], T_VEC)
    rng = random.Random(SEED + hash_name(preset))
    y = _walk(rng, N_SEQ, 14, 1 << 27)  # up to 62 mm, steps of tens of um
    r = [0 if rng.random() < 0.9 else rng.randint(-(1 << 24), 1 << 24) for _ in range(N_SEQ)]
    m = twins.FxADRC(c)
    rows = ["y,r,f_applied,f_out,xi1,xi2,xi3"]
    for k in range(N_SEQ):
        f = m.update(y[k], r[k])
        # a semi-active limiter passes the demand, clips it, or lets nothing through
        u = rng.random()
        fa = f if u < 0.5 else 0 if u < 0.8 else fx.clamp_s32(f, -(300 << 16), 300 << 16)
        m.predict(fa)
        rows.append(f"{y[k]},{r[k]},{fa},{f},{m.xi1},{m.xi2},{m.xi3}")
    extra = f"ADRC preset {preset} {p}, T = {T_VEC} s, {N_SEQ} samples"
    return _banner("adrc", extra) + _coef_lines(c) + "\n".join(rows) + "\n"


def render_pid() -> str:
    p = PID_PRESETS["table3"]
    c = coefficients.pid_coeffs(p["kp"], p["ki"], p["kd"], T_VEC)
    rng = random.Random(SEED + 7)
    y = _walk(rng, N_SEQ, 13, 1 << 27)
    m = twins.FxPID(c)
    rows = ["y,f_applied,f_out,f_i,dq"]
    for k in range(N_SEQ):
        f = m.update(y[k])
        u = rng.random()
        fa = f if u < 0.5 else 0 if u < 0.8 else fx.clamp_s32(f, -(300 << 16), 300 << 16)
        m.commit(fa)
        rows.append(f"{y[k]},{fa},{f},{m.f_i},{m.dq}")
    return _banner("pid", f"PID table3 {p}, T = {T_VEC} s, {N_SEQ} samples") + _coef_lines(c) + "\n".join(rows) + "\n"


def render_absmotion() -> str:
    c = coefficients.absmotion_coeffs(0.2, T_VEC)
    rng = random.Random(SEED + 11)
    v = _walk(rng, N_SEQ, 12, 1 << 21)  # relative velocity, Q11.20: up to 2 m/s
    a = _walk(rng, N_SEQ, 13, 1 << 22)  # floor acceleration, Q15.16: up to 64 m/s^2
    m = twins.FxAbsMotion(c)
    rows = ["v_rel,a_floor,v0,vs,zs"]
    for k in range(N_SEQ):
        m.update(v[k], a[k])
        rows.append(f"{v[k]},{a[k]},{m.v0},{m.vs},{m.zs}")
    return _banner("absmotion", f"f_corner = 0.2 Hz, T = {T_VEC} s, {N_SEQ} samples") + _coef_lines(c) + "\n".join(rows) + "\n"


#: ``controller_sky.csv``'s adaptive skyhook: four bands, a short severity time constant (the walk's deflection
#: crosses the edges within the file), the end zone (x_stop 62 mm, a_end 50 m/s^2: the walk's deflection and rates
#: cross its edge both ways; the zone's arithmetic unsaturated is also tested on any input in test_fxcontrol), gains
#: scaled by the weight setting (0.4 + 0.0075 W: 1 at 80 kg)
SKY_VECTOR_SETTINGS = {
    "gain_sets": [skyhook_gains(c) for c in (300.0, 800.0, 1500.0, 2500.0)], "sev_edges": (25e-3, 40e-3, 50e-3),
    "t_sev": 0.1, "x_stop": 0.062, "a_end": 50.0, "g_end": 1000.0, "mass_scale": (0.4, 0.0075), "weight": 80}


def controller_vector_config(law: str) -> dict:
    """The configuration of ``controller_<law>.csv``: the law on the Table 2 damper at T_VEC with a 0.25 A
    slew limit; ``comfort``: the lqg gains of the shipped preset on the Table 4 seat, the 10 ms driver's
    lag inverse and a 0.06 mm deflection play; ``sky``: :data:`SKY_VECTOR_SETTINGS` with the same driver and play
    and the idle rule (the shipped chain's; the comfort vectors run without it)."""

    if law == "sky":
        return coefficients.controller_config("sky", BoucWenParams.preset("table2").with_(tau=0.010), T_VEC,
                                            sky=SKY_VECTOR_SETTINGS, lag_comp=True, play=0.06e-3, idle=True, slew=0.25)
    if law != "comfort":
        return coefficients.controller_config(law, BoucWenParams.preset("table2"), T_VEC, slew=0.25)
    seat = SeatParams.preset("table4")
    gains = lqg_gains(seat, 1e-6, 100.0)
    return coefficients.controller_config("comfort", BoucWenParams.preset("table2").with_(tau=0.010), T_VEC,
                                        comfort=gains, seat=seat, lag_comp=True, play=0.06e-3, slew=0.25)


#: the weight settings the controller vectors send with the monitor readings [kg] (0: none), 1 000 rows each
WEIGHTS = (0, 98, 55, 130, 80)


def _seat_walk(rng: random.Random, n: int, idle: bool) -> tuple[list[int], list[int]]:
    """The controller rows' relative velocity (Q11.20 m/s, a walk up to 2 m/s; with ``idle``, reversing every
    10 ms at up to 0.5 m/s) and the deflection that follows it (Q7.24 m, within 62.5 mm), ``n`` samples."""
    v = _walk(rng, n, 11, 1 << 21, spikes=False)  # Q11.20 m/s, up to 2 m/s
    if idle:  # a reversal every 10 ms, at up to 0.5 m/s: the hysteresis still opposes the motion, and the
        sign = 1     # idle rule decides (25 rows where the current without it would be above 0 A)
        for k in range(n):
            sign = -sign if k % 20 == 19 else sign
            v[k] = (v[k] >> 2) * sign
    x, xs = 0, []
    for k in range(n):  # deflection follows the velocity (Q7.24 = Q11.20 << 4, times T)
        x = max(-(1 << 20), min(1 << 20, x + ((v[k] << 4) >> 11)))
        xs.append(x)
    return v, xs


def render_controller(law: str) -> str:
    """The whole mrs_controller_step: sensor walks with injected faults. The seat acceleration is part of
    every sample; the force of a row with monitor = 1 goes to mrs_controller_monitor before its step (every
    4th row, none for 120 rows from 3200: the monitor timeout)."""

    cfg = controller_vector_config(law)
    rng = random.Random(SEED + hash_name("controller-" + law))
    n = N_SEQ
    v, xs = _seat_walk(rng, n, cfg["idle"])
    af = _walk(rng, n, 14, 1 << 24, spikes=False)
    aseat = _walk(rng, n, 13, 1 << 23, spikes=False)
    rows = ["x_rel,v_rel,a_seat,a_floor,force,monitor,weight,sample_age,cmd_age,enable,current,f_demand,f_desired,"
            "faults,state"]
    m = twins.FxController(cfg)
    age = cmd = 0
    for k in range(n):
        xr, vr, a1, a0, fm = xs[k], v[k], aseat[k], af[k], rng.randint(-(1 << 26), 1 << 26)
        ev = rng.random()
        if ev < 0.01:  # a burst of stale samples
            age = rng.randint(1, 6)
        age = max(0, age - 1) if ev >= 0.01 else age
        mon = k % 4 == 0 and not 3200 <= k < 3320
        if ev > 0.995:  # an implausible value
            which = rng.randrange(6)
            if which == 0:
                xr = 1 << 30
            elif which == 1:
                vr = -(1 << 31)
            elif which == 2:
                a0 = (1 << 31) - 1
            elif which == 3:
                xr = xs[k] + (1 << 23)  # a 0.5 m jump
            elif which == 4:
                fm, mon = cfg["sup"]["f_max"] + 1, True  # an implausible force, held until the next readings
            else:
                a1, mon = -cfg["sup"]["a_max"] - 1, True
        cmd = cmd + 1 if 1500 <= k < 1700 else 0  # a command timeout spell
        enable = not (k < 5 or 2500 <= k < 2600)  # starts disabled: the INIT state
        weight = WEIGHTS[(k // 1000) % len(WEIGHTS)] if mon else 0  # the weight adjustment's setting [kg]
        out = m.step(xr, vr, a1, a0, fm, age, cmd, enable, monitor=mon, weight=weight)
        rows.append(",".join(str(int(w)) for w in (xr, vr, a1, a0, fm, int(mon), weight, age, cmd, int(enable)) + out))
    return (_banner("controller", f"law {law}, T = {T_VEC} s, {n} samples, faults injected")
            + _config_lines(cfg) + "\n".join(rows) + "\n")


def _config_lines(cfg: dict) -> str:
    """The nested configuration as '#coef a.b.c M SH' and '#int a.b V' lines."""

    lines = []

    def walk(prefix, d):
        for k, v in d.items():
            name = f"{prefix}{k}"
            if isinstance(v, dict):
                walk(name + ".", v)
            elif isinstance(v, list):
                for i, c in enumerate(v):
                    if isinstance(c, dict):
                        walk(f"{name}.{i}.", c)
                    elif isinstance(c, Coef):
                        lines.append(f"#coef {name}.{i} {c.m} {c.sh}")
                    else:
                        lines.append(f"#int {name}.{i} {int(c)}")
            elif isinstance(v, Coef):
                lines.append(f"#coef {name} {v.m} {v.sh}")
            elif v is None or isinstance(v, str):
                continue  # a model pointer (None, or the name of a generated table the C test links)
            else:
                lines.append(f"#int {name} {int(v)}")

    walk("", cfg)
    return "\n".join(lines) + "\n"


def render_lookup() -> str:
    """The lookup-compiled loop inverse (mrs_anfis_lookup_default) on random motions and interior demands:
    the damper quadratic of the motion, the demand, the twin's current (exact: C must equal it)."""

    p = BoucWenParams.preset("table2")
    dc = coefficients.damper_coeffs(p)
    t = lookup_table(load(resources.files("mrseat") / "data" / "anfis_loop.npz"),
                     p.current_max)
    rng = random.Random(SEED + hash_name("lookup"))
    rows = ["a,b,c,f_desired,current"]
    while len(rows) <= N_SEQ:
        x, v, zeta = rng.gauss(0, 0.01), rng.gauss(0, 0.1), rng.uniform(-1, 1)
        if rng.random() < 0.05:  # near rest: the envelope's span vanishes
            v, zeta = rng.gauss(0, 1e-4), rng.gauss(0, 1e-3)
        qd = twins.damper_motion(dc, round(x * 2**24), round(v * 2**20), round(zeta * 2**30))
        lo, hi = sorted((qd[2], twins.damper_force(qd, dc["i_max"])))
        if hi - lo < 2:
            continue
        f = rng.randint(lo + 1, hi - 1)
        if end_current(p, x, v, zeta * p.z_sat, f / 2**16) is not None and rng.random() < 0.9:
            continue
        rows.append(",".join(str(w) for w in (*qd, f, twins.lookup_inverse(t, qd, twins.damper_force(qd, dc["i_max"]),
                                                                           dc["i_max"], f))))
    return (_banner("lookup", f"mrs_anfis_lookup_default (anfis_loop.npz), {N_SEQ} interior demands on random motions")
            + f"#int i_max {dc['i_max']}\n" + "\n".join(rows) + "\n")


def render_anfis() -> str:
    """The compiled default ANFIS on the paper's checking set: inputs in Q formats, the Python model's current."""

    p = BoucWenParams.preset("table2")
    m = load(resources.files("mrseat") / "data" / "anfis_paper.npz")
    _, ck = white_noise_set(p, seed=0).split()
    gains = np.array([2.0**24, 2.0**20, 2.0**20, 2.0**16, 2.0**16])
    Uq = np.round(ck.U * gains).astype(np.int64)
    y = np.round(m.predict(Uq / gains) * 2**16).astype(np.int64)
    rows = ["x,v,v_prev,f,f_prev,current"] + [",".join(str(int(v)) for v in (*u, yy)) for u, yy in zip(Uq, y)]
    return (_banner("anfis", f"default model anfis_paper.npz on the whole checking set ({len(y)} rows); "
                    "tolerance 2e-3 A (C tables vs float model)") + "#int tolerance 131\n" + "\n".join(rows) + "\n")


def render_fuzz_config() -> str:
    """C initialisers of mrs_controller_cfg_t (the image's, without the ANFIS pointer) and of the receivers'
    mrs_canio_cfg_t (the image's) for the fuzz target."""

    return ("/* fuzz_config.h: generated by tools.vectors; do not edit.\n"
            " * Regenerate: python -m tools.vectors\n"
            " * The configuration of the fuzz target: the image's controller (fw-lqg), analytic inverse, 2 kHz,\n"
            " * and the image's E2E receivers. */\n"
            "#ifndef MRS_FUZZ_CONFIG_H\n#define MRS_FUZZ_CONFIG_H\n\n#include \"mrs/canio.h\"\n#include \"mrs/controller.h\"\n\n"
            "static const mrs_controller_cfg_t MRS_FUZZ_CFG = " + c_initialiser(default_config())[:-1]
            + ", .anfis = NULL, .lookup = NULL};\n\n"
            "static const mrs_canio_cfg_t MRS_FUZZ_CAN_CFG = " + c_initialiser(ecu_config(T_CONTROL)["can"])
            + ";\n\n#endif /* MRS_FUZZ_CONFIG_H */\n")


ECU_PERIODS = 1200  # 0.6 s at 2 kHz
ECU_STATUS_EVERY = 200


def _ecu_faults(k: int) -> tuple[str, str]:
    """What happens to period k's SENSOR frame, and the FORCE frame sent after it when one is due, on the
    way to the ECU: 'ok', 'drop', 'crc', 'repeat' (the last frame again), 'replay' (the frame itself, then
    the one of two periods before), 'short' (7 bytes), 'remote' (a remote frame on the identifier, no
    data), 'extended' (the frame with a 29-bit identifier), 'stranger' (the frame, then a frame on an
    identifier the ECU does not receive). Two FORCE frames lost in a row (300, 320) outlast the monitor
    timeout (50 periods): fail-safe, then recovery; a silence of 6 periods (800-805): stale, fail-safe,
    recovery; replays after every genuine frame (900-940) leave the genuine ones usable."""
    sensor = {300: "drop", 301: "drop", 420: "crc", 560: "repeat", 700: "drop", 150: "short", 151: "remote",
              152: "extended", 153: "stranger", 1000: "crc", 1001: "crc", 1002: "crc"}.get(k, "ok")
    force = {300: "drop", 320: "drop", 480: "crc", 640: "repeat", 160: "short"}.get(k, "ok")
    if 800 <= k < 806:
        sensor = force = "drop"
    if 900 <= k < 940:
        sensor = "replay"
    return sensor, force


def _faulted(data: bytes, past: list, fault: str | None) -> list:
    """What reaches the ECU of one frame ``data`` with ``fault`` on the way (:func:`_ecu_faults`), as (prefix,
    bytes) pairs: nothing, a bad CRC, an older frame of ``past`` (the sender's frames so far, ``data`` last),
    a short frame, a remote or extended one, a stranger's beside it, or the frame itself."""
    if fault == "drop":
        return []
    if fault == "crc":
        return [("", bytes([data[0] ^ 0x5A]) + data[1:])]
    if fault == "repeat" and len(past) > 1:
        return [("", past[-2])]
    if fault == "replay" and len(past) > 2:
        return [("", data), ("", past[-3])]
    if fault == "short":
        return [("", data[:7])]
    if fault == "remote":
        return [("r", b"")]
    if fault == "extended":
        return [("x", data)]
    if fault == "stranger":
        return [("", data), ("u", data)]
    return [("", data)]


def render_ecu(law: str | None = None) -> str:
    """The complete control period (mrs_ecu_period) on frames a closed loop produced, with frame faults;
    ``law``: the image's law (default) or another firmware chain on the same design (``fw-lqg-anfis``: the
    lookup-compiled ANFIS inverse in the inverse's slot).

    A 0.6 s closed loop of the plant (the tractor floor on an ISO 8608 class E track: the frames are scaled
    for a real seat, the paper's white base input would saturate them; a rough track, so that the image's law
    leaves its first band and meets its end zone within the 0.6 s, and the limiter and the inverse run in about
    60 % of the periods (on the default tractor track the law stays in its first band there, idle throughout);
    Table 2 damper, 10 ms driver) and the image's
    firmware configuration (mrs_ecu_config_default) at 2 kHz, the plant's SENSOR frames (every period) and
    FORCE frames (every frames.monitor_every periods, 20 at 2 kHz, after the period's CURRENT: row k + 1's
    force column) encoded as on the bus (src/mrseat/can/frames.py, E2E Profile 1), with the faults of
    :func:`_ecu_faults` on the way. A cell holds '-' (no frame) or frames separated by '|', each with
    optional form prefixes ('x' extended identifier, 'r' remote, 'u' the unknown identifier 0x555) and
    its bytes in hex (the data length is their count). The expected CURRENT and STATUS frames come from
    the C ECU of the host build through cffi (:class:`mrseat.fw.binding.Ecu`), fed in the HIL ECU node's
    order (mrseat/hil/nodes.py: the FORCE frame, SENSOR, the period, STATUS every 200 periods).
    """
    cfg, ecfg, ctx, plant, ecu = _ecu_rig(law)
    ids = {n: frames.message(n).frame_id for n in ("SENSOR", "FORCE")}
    ctr = {"SENSOR": 0, "FORCE": 0}
    sent = {"SENSOR": [], "FORCE": []}  # every frame the plant encoded, in order
    s = plant.state_output()
    rows = ["sensor,force,current,status,state,faults"]

    def on_the_way(name, fault):
        """The cells' frames as (prefix, bytes), fed to the ECU in order."""
        data, ctr[name] = frames.encode(name, frame_values(s, round(ctx.seat.person_mass)), ctr[name])
        sent[name].append(data)
        return _faulted(data, sent[name], fault)

    every = frames.monitor_every(1.0 / T_CONTROL)
    force = None  # the FORCE frames sent after the previous period's CURRENT
    for k in range(ECU_PERIODS):
        f_sensor, f_force = _ecu_faults(k)
        cell_force = _feed(ecu, ids["FORCE"], force) if force is not None else "-"
        cell_sensor = _feed(ecu, ids["SENSOR"], on_the_way("SENSOR", f_sensor))
        current, due = ecu.period()
        status, o = (ecu.status().hex() if due else "-"), ecu.out
        rows.append(",".join([cell_sensor, cell_force, current.hex(), status, str(int(o.state)), str(int(o.faults))]))
        force = on_the_way("FORCE", f_force) if k % every == 0 else None
        s = plant.step(frames.decode("CURRENT", current)["I_cmd"], T_CONTROL)
    what = "the image's configuration (mrs_ecu_config_default)" if law is None else f"the image's design with {law}"
    return (_banner("ecu", f"closed loop, tractor floor on an ISO 8608 class E track, {what}, T = {T_CONTROL} s, "
                    f"{ECU_PERIODS} periods; frames as hex bytes, '-' = not received / not sent, '|' between "
                    f"frames of one period, prefixes x extended / r remote / u unknown identifier; "
                    f"status every {ECU_STATUS_EVERY} periods, FORCE after every {every}th period's CURRENT")
            + _config_lines({"can": ecfg["can"], "status_every": ecfg["status_every"]}) + _config_lines(cfg)
            + "\n".join(rows) + "\n")


def _ecu_rig(law: str | None):
    """The ECU rows' rig: the controller configuration (the image's, or ``law``'s on its design), the ECU's at
    2 kHz, the scenario's context and plant (the tractor floor on a class E track) and the C ECU."""
    cfg = default_config() if law is None else default_config(law)
    ecfg = ecu_config(T_CONTROL)
    ecfg["status_every"] = ECU_STATUS_EVERY
    sc = Scenario.from_preset("tractor", road="E", duration=ECU_PERIODS * T_CONTROL + 0.01, fs=1.0 / T_CONTROL,
                              seeds=1, seed=SEED)
    ctx = sc.context()
    return cfg, ecfg, ctx, Plant(sc.excitation(SEED), ctx.seat, ctx.damper), Ecu(cfg, ecfg)


def _feed(ecu, frame_id: int, items) -> str:
    """Give the C ``ecu`` a cell's frames ``items`` ((prefix, bytes): 'u' the unknown identifier instead of
    ``frame_id``, 'x' extended, 'r' remote); the cell's text ('-': none)."""
    for prefix, data in items:
        fid = UNKNOWN_ID if "u" in prefix else frame_id
        ecu.rx(fid, data, extended="x" in prefix, remote="r" in prefix)
    return "|".join(prefix + data.hex() for prefix, data in items) if items else "-"


#: the identifier an ECU vector cell's 'u' prefix stands for (a frame of no message the ECU knows)
UNKNOWN_ID = 0x555


def read_ecu(path: Path | None = None) -> list[dict]:
    """The rows of an ECU vector file (:func:`render_ecu`'s format; ``ecu_frames.csv`` by default): per period
    ``frames`` as (identifier, bytes, extended, remote) in the order they reach the ECU (FORCE, then SENSOR),
    the ``current`` and ``status`` frames (None when no STATUS was due), ``state`` and ``faults``."""
    path = path or default_dir() / "ecu_frames.csv"
    ids = {n: frames.message(n).frame_id for n in ("SENSOR", "FORCE")}
    lines = [ln for ln in path.read_text().splitlines() if not ln.startswith("#")][1:]
    out = []
    for ln in lines:
        sensor, force, current, status, state, faults = ln.split(",")
        fr = []
        for name, cell in (("FORCE", force), ("SENSOR", sensor)):
            for item in ([] if cell == "-" else cell.split("|")):
                pre = item[:len(item) - len(item.lstrip("xru"))]
                fr.append((UNKNOWN_ID if "u" in pre else ids[name], bytes.fromhex(item[len(pre):]), "x" in pre,
                           "r" in pre))
        out.append({"frames": fr, "current": bytes.fromhex(current), "status": None if status == "-" else
                    bytes.fromhex(status), "state": int(state), "faults": int(faults)})
    return out


def hash_name(name: str) -> int:
    """A platform-independent small integer from a name (Python's hash() is salted)."""
    return int(hashlib.sha256(name.encode()).hexdigest()[:6], 16)


def all_files() -> dict[str, "callable"]:
    return {
        "fixed_ops.csv": render,
        "adrc_table3.csv": lambda: render_adrc("table3"),
        "adrc_tuned.csv": lambda: render_adrc("tuned"),
        "pid_table3.csv": render_pid,
        "absmotion.csv": render_absmotion,
        "controller_adrc.csv": lambda: render_controller("adrc"),
        "controller_pid.csv": lambda: render_controller("pid"),
        "controller_comfort.csv": lambda: render_controller("comfort"),
        "controller_sky.csv": lambda: render_controller("sky"),
        "anfis_default.csv": render_anfis,
        "lookup_default.csv": render_lookup,
        "ecu_frames.csv": render_ecu,
        "ecu_frames_lookup.csv": lambda: render_ecu("fw-lqg-anfis"),
        "fuzz_config.h": render_fuzz_config,
    }


def default_dir() -> Path:
    return Path(__file__).resolve().parents[1] / "tests" / "vectors"


def main(argv=None) -> int:
    return generator_main("tools.vectors", __doc__,
                          [("vectors", lambda: {name: fn() for name, fn in all_files().items()})], argv, default_dir)


if __name__ == "__main__":
    sys.exit(main())
