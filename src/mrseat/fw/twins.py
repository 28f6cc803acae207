"""Bit-exact integer models of the firmware controllers (``firmware/src/*.c``).

Each class is the Python twin of one C module and performs the same integer
operations in the same order, using :mod:`mrseat.fw.fixedpoint` (which is itself
checked against the C arithmetic bit for bit). They generate the vector files
in ``tests/vectors/`` and serve as the executable specification of the C.

- :class:`FxADRC` -- ``adrc.c``: ZOH current ESO (int32 states, one format each) + PD (update / predict)
- :class:`FxAbsMotion` -- ``absmotion.c``: absolute motion from the floor accelerometer
- :class:`FxPID` -- ``pid.c``: PID with filtered derivative and back-calculation

Coefficients are dicts from :mod:`mrseat.fw.coefficients` (``Coef`` values).
"""
from __future__ import annotations

import math

from . import fixedpoint as fx
from . import tables
from ..errors import InputError
from .coefficients import V0_FRAC, VEL_FRAC, Coef


def mul_coef(x: int, c: Coef) -> int:
    """``mrs_mul_coef``: x times the coefficient ``c`` (mantissa m, shift sh), rounded once, saturated to int32."""
    return fx.mul_shift_s32(x, c.m, c.sh)


def mul2_coef(x1: int, c1: Coef, x2: int, c2: Coef) -> int:
    """mrs_mul2_coef: x1 c1 + x2 c2 for coefficients with one shift, the exact sum rounded once."""
    if c1.sh != c2.sh:
        raise InputError("mul2_coef: the coefficients must share their shift (coefdesign.coef_group)")
    return fx.sat_s32(fx.rshift_round_s64(x1 * c1.m + x2 * c2.m, c1.sh))


class FxADRC:
    """Twin of ``adrc.c``: int32 states, xi1 Q0.31 m, xi2 and xi3 in the formats of ``xi2_sh``, ``xi3_sh``."""

    def __init__(self, c: dict):
        self.c = c
        self.reset()

    def reset(self):
        """``mrs_adrc_reset``: clear the states; the next update starts bumplessly at its measurement."""
        self.xi1 = self.xi2 = self.xi3 = 0
        self.started = False

    def update(self, y: int, r: int = 0) -> int:
        """``mrs_adrc_update``: the observer's correction with y (Q0.31 m) and the law for reference r; returns the
        force demand, Q15.16 N, clamped to +-f_max.
        """
        c = self.c
        if not self.started:
            self.xi1, self.xi2, self.xi3 = y, 0, 0
            self.started = True
        e = fx.sub_sat_s32(y, self.xi1)
        self.xi1 = fx.add_sat_s32(self.xi1, mul_coef(e, c["l1"]))
        self.xi2 = fx.add_sat_s32(self.xi2, mul_coef(e, c["l2"]))
        self.xi3 = fx.add_sat_s32(self.xi3, mul_coef(e, c["l3"]))
        ep = fx.sub_sat_s32(r, self.xi1)
        fe, f2, f3 = c["f_ep"], c["f_xi2"], c["f_xi3"]
        p = ep * fe.m - self.xi2 * f2.m - self.xi3 * f3.m
        f = fx.sat_s32(fx.rshift_round_s64(p, fe.sh))
        return fx.clamp_s32(f, -c["f_max"], c["f_max"])

    def predict(self, f_applied: int) -> None:
        """``mrs_adrc_predict``: the observer's prediction to the next sample with the force applied (Q15.16 N)."""
        c = self.c
        w = fx.add_sat_s32(self.xi3, mul_coef(f_applied, c["force_to_u"]))
        d = c["xi3_sh"] - c["xi2_sh"]
        v = fx.add_sat_s32(self.xi2, fx.shr_round_s32(w, d + 1))
        self.xi1 = fx.add_sat_s32(self.xi1, fx.shr_round_s32(v, c["xi2_sh"]))
        self.xi2 = fx.add_sat_s32(self.xi2, fx.shr_round_s32(w, d))


class FxAbsMotion:
    """Twin of ``absmotion.c``: the seat's absolute motion from the floor accelerometer and the deflection rate
    (v0 and vs Q4.27 m/s, zs Q0.31 m; one-pole leaky integrators of corner ``f_corner``).
    """

    def __init__(self, c: dict):
        self.c = c
        self.reset()

    def reset(self):
        """``mrs_absmotion_reset``: all estimates to 0."""
        self.v0 = self.vs = self.zs = 0

    def update(self, v_rel: int, a_floor: int) -> None:
        """``mrs_absmotion_update``: one sample of v_rel (Q11.20 m/s) and a_floor (Q15.16 m/s^2)."""
        c = self.c
        self.v0 = mul2_coef(self.v0, c["e"], a_floor, c["g_a"])
        self.zs = mul2_coef(self.zs, c["e"], self.vs, c["g_v"])
        self.vs = fx.add_sat_s32(fx.shl_sat_s32(v_rel, V0_FRAC - VEL_FRAC), self.v0)


class FxPID:
    """Twin of ``pid.c``: PID on y (Q0.31 m) with a filtered derivative and back-calculation anti-windup;
    forces in Q15.16 N.
    """

    def __init__(self, c: dict):
        self.c = c
        self.reset()

    def reset(self):
        """``mrs_pid_reset``: clear the integrator, the derivative filter and the previous sample."""
        self.f_i = self.dq = self.y_prev = self.f_cmd = self.y = 0
        self.started = False

    def update(self, y: int) -> int:
        """``mrs_pid_update``: the force demand (Q15.16 N, clamped to +-f_max) for the sample y (Q0.31 m)."""
        c = self.c
        if not self.started:
            self.y_prev = y
            self.started = True
        dy = fx.sub_sat_s32(y, self.y_prev)
        self.y_prev = y
        self.dq = fx.add_sat_s32(self.dq, mul_coef(fx.sub_sat_s32(dy, self.dq), c["c_filt"]))
        f = fx.add_sat_s32(mul_coef(y, c["c_p"]), self.f_i)
        f = fx.add_sat_s32(f, mul_coef(self.dq, c["c_d"]))
        f = fx.clamp_s32(f, -c["f_max"], c["f_max"])
        self.f_cmd = f
        self.y = y
        return f

    def commit(self, f_applied: int) -> None:
        """``mrs_pid_commit``: integrate with the force actually applied (Q15.16 N), back-calculating the windup."""
        c = self.c
        aw = mul_coef(fx.sub_sat_s32(f_applied, self.f_cmd), c["c_aw"])
        self.f_i = fx.add_sat_s32(self.f_i, fx.add_sat_s32(mul_coef(self.y, c["c_i"]), aw))


# -- exp / log tables (expln.c) --------------------------------------------------
def _tables():
    return tables.tables()


_T = None


def _tab(name):
    global _T
    if _T is None:
        _T = _tables()
    return _T[name]


def _interp(tab, i: int, w: int, wbits: int) -> int:
    y0 = tab[i]
    return y0 + fx.rshift_round_s64((tab[i + 1] - y0) * w, wbits)


def exp_neg_q30(x: int) -> int:
    """``mrs_exp_neg_q30``: exp(-x) for x in Q7.24 (x <= 0 gives 1), result Q2.30, from the generated tables."""
    if x <= 0:
        return _tab("mrs_tab_exp_int_q30")[0]
    n = x >> 24
    if n >= len(_tab("mrs_tab_exp_int_q30")):
        return 0
    f = x & 0xFFFFFF
    fr = _interp(_tab("mrs_tab_exp_frac_q30"), f >> 16, f & 0xFFFF, 16)
    return fx.rshift_round_s64(_tab("mrs_tab_exp_int_q30")[n] * fr, 30)


def log1p_q30(t: int) -> int:
    """``mrs_log1p_q30``: ln(1 + t) for t in Q2.30 clamped to [0, 1], result Q2.30, from the generated table."""
    one = 1 << 30
    if t <= 0:
        return 0
    tab = _tab("mrs_tab_log1p_q30")
    if t >= one:
        return tab[-1]
    return _interp(tab, t >> 22, t & 0x3FFFFF, 22)


def cdiv(a: int, b: int) -> int:
    """C integer division (truncation toward zero)."""
    q = abs(a) // abs(b)
    return q if (a >= 0) == (b > 0) else -q


# -- hysteresis observer (hysteresis.c) ----------------------------------------------
ONE_Q30 = 1 << 30


def _relax(z: int, target: int, e: int) -> int:
    return fx.sat_s32(target + fx.rshift_round_s64((z - target) * e, 30))


class FxHyst:
    """Twin of ``hysteresis.c``: the Bouc-Wen (n = 1) hysteresis observer on the measured deflection (Q7.24 m),
    the state zeta = z / z_sat in Q2.30, exact per branch (an exponential relaxation, a logarithm at a
    zero crossing), after the deflection's play.
    """

    def __init__(self, c: dict):
        self.c = c
        self.reset()

    def reset(self):
        """``mrs_hyst_reset``: zeta 0; the next sample only sets the previous deflection."""
        self.zeta = 0
        self.x_prev = 0
        self.started = False

    def update(self, x: int) -> int:
        """``mrs_hyst_update``: advance over the deflection's change to x (Q7.24 m); returns zeta (Q2.30)."""
        c = self.c
        if not self.started:
            self.x_prev = x
            self.started = True
            return self.zeta
        p = c.get("play", 0)
        xp = fx.clamp_s32(self.x_prev, fx.sub_sat_s32(x, p), fx.add_sat_s32(x, p))  # the play
        dx = fx.sub_sat_s32(xp, self.x_prev)
        self.x_prev = xp
        if dx == 0:
            return self.zeta
        up = dx > 0
        u = dx if up else fx.neg_sat_s32(dx)
        sgn_one = ONE_Q30 if up else -ONE_Q30
        z = self.zeta
        if z == 0 or (z > 0) == up:
            self.zeta = _relax(z, sgn_one, exp_neg_q30(mul_coef(u, c["k_with"])))
            return self.zeta
        az = z if z > 0 else fx.neg_sat_s32(z)
        t = mul_coef(az, c["inv_rho"])  # log1p_q30 takes t <= 0 as 0, t >= 1 as 1
        l24 = fx.shr_round_s32(log1p_q30(t), 6)
        xa = mul_coef(u, c["k_against"])
        if xa < l24:
            self.zeta = _relax(z, c["rho"] if up else -c["rho"], exp_neg_q30(xa))
            return self.zeta
        mag = ONE_Q30 - exp_neg_q30(fx.mul_shift_s32(xa - l24, c["rho"], 30))
        self.zeta = mag if up else -mag
        return self.zeta


# -- comfort law (comfort.c) -----------------------------------------------------------
class FxComfort:
    """Twin of ``comfort.c``: q Q7.24 m, the result Q15.16 N."""

    def __init__(self, c: dict):
        self.c = c
        self.reset()

    def reset(self):
        """``mrs_comfort_reset``: the Wk filter state q to 0."""
        self.q = 0

    def update(self, x: int, v: int, a_seat: int, a_floor: int, v0: int, f_model: int) -> int:
        """``mrs_comfort_update``: the comfort law's force demand (Q15.16 N, clamped to +-f_max) from the
        deflection x (Q7.24 m), its rate v (Q11.20 m/s), the seat and floor accelerations (Q15.16 m/s^2), the
        absolute floor velocity v0 (Q4.27 m/s) and the modelled damper force f_model (Q15.16 N).
        """
        c = self.c
        pq = self.q * c["q_q"] + a_seat * c["q_as"] + x * c["q_x"] + f_model * c["q_fm"]
        self.q = fx.sat_s32(fx.rshift_round_s64(pq, c["q_sh"]))
        pf = (x * c["f_x"] + v * c["f_v"] + self.q * c["f_q"] + a_seat * c["f_as"] + f_model * c["f_fm"]
              + v0 * c["f_v0"] + a_floor * c["f_a0"])
        return fx.clamp_s32(fx.neg_sat_s32(fx.sat_s32(fx.rshift_round_s64(pf, c["f_sh"]))), -c["f_max"], c["f_max"])


# -- the adaptive skyhook (sky.c) --------------------------------------------------------
class FxSky:
    """Twin of ``sky.c``: the deflection's running mean square (m^2 2^38), its band, the end zone, the mass
    scale (Q2.29); the result Q15.16 N."""

    def __init__(self, c: dict):
        self.c = c
        self.reset()

    def _scale(self, w: int) -> int:
        c = self.c
        return fx.add_sat_s32(c["w0"], fx.sat_s32(c["w1"] * (w & 0xFF)))

    def reset(self):
        """``mrs_sky_reset``: severity 0, the default weight's mass scale."""
        self.sev = 0
        self.scale = self._scale(self.c["w_default"])

    def weight(self, w: int):
        """``mrs_sky_weight``: a weight setting [kg]."""
        self.scale = self._scale(w)

    def update(self, x: int, v: int, v0: int) -> int:
        """``mrs_sky_update``: the force demand (Q15.16 N) from the deflection x (Q7.24 m), its rate v (Q11.20 m/s)
        and the floor velocity v0 (Q4.27 m/s)."""
        c = self.c
        g = c["band"][0]
        if c["n_edges"]:
            x2 = fx.sat_s32((x * x + (1 << 9)) >> 10)
            self.sev = fx.add_sat_s32(self.sev, fx.mul_shift_s32(fx.sub_sat_s32(x2, self.sev), c["sev_a"], 31))
            band = sum(1 for k in range(c["n_edges"]) if self.sev >= c["sev_edge"][k])
            g = c["band"][band]
        pf = x * g["f_x"] + v * g["f_v"] + v0 * g["f_v0"]
        f = fx.neg_sat_s32(fx.sat_s32(fx.rshift_round_s64(pf, g["f_sh"])))
        if (v > 0) if x > 0 else (v < 0):  # the end zone, toward the nearer stop (g_end 0: none)
            ex = v * v + (c["x_stop"] - min(abs(x), fx.INT32_MAX)) * c["na2_end"]  # Q.40 m^2/s^2
            if ex >= 0:  # as sky.c tests it (ex = 0 adds 0)
                fe = mul_coef(fx.sat_s32(fx.rshift_round_s64(ex, 20)), c["g_end"])
                f = fx.add_sat_s32(f, fe) if x > 0 else fx.sub_sat_s32(f, fe)
        f = fx.mul_shift_s32(f, self.scale, 29)
        return fx.clamp_s32(f, -c["f_max"], c["f_max"])


# -- the driver model (driver.c) --------------------------------------------------------
def driver_command(c: dict, i_model: int, i_des: int, i_max: int) -> int:
    """``mrs_driver_command``: the current to command (Q15.16 A, in [0, i_max]) so that the driver's first-order
    lag reaches the law's ``i_des`` from the modelled fluid current ``i_model`` (``c['on']`` False: i_des).
    """
    if not c["on"]:
        return i_des
    return fx.clamp_s32(mul2_coef(i_des, c["g"], i_model, c["neg_ge"]), 0, i_max)


def driver_model(c: dict, i_model: int, i_out: int) -> int:
    """``mrs_driver_model``: the modelled fluid current (Q15.16 A) after a period with ``i_out`` commanded."""
    if not c["on"]:
        return i_out
    return mul2_coef(i_model, c["e"], i_out, c["one_e"])


# -- the lookup-compiled ANFIS inverse (lookup.c) -------------------------------------------
def _mag(v: int) -> int:
    return -v if v < 0 else v


def _norm_shift(m: int, nbits: int) -> int:
    bits = m.bit_length()
    return bits - nbits if bits > nbits else 0


def _quotient(n: int, d: int, r: int, lim: int) -> int:
    qm = (fx.clamp_s32(n, -lim, lim) * r) >> 15
    return -qm if d < 0 else qm


def _cell(x: int, lo: int, hi: int, k: int, n: int) -> tuple[int, int]:
    pos = ((fx.clamp_s32(x, lo, hi) - lo) * k) >> 16
    ic, wc = (pos & 0xFFFFFFFF) >> 16, (pos & 0xFFFF) >> 1
    if ic >= n - 1:
        ic, wc = n - 2, 1 << 15
    return ic, wc


def lookup_inverse(t: dict, q, f_imax: int, i_max: int, f_desired: int) -> int:
    """Twin of ``mrs_lookup_inverse``; ``t`` as :func:`mrseat.gen.anfis.lookup_table` makes it,
    ``f_imax`` the force at i_max (the range's, :func:`damper_range`)."""
    _, b, c = q
    span = fx.sub_sat_s32(f_imax, c)
    if span == 0:
        return 0
    num = fx.sub_sat_s32(f_desired, c)
    aa = fx.sub_sat_s32(span, fx.mul_shift_s32(b, i_max, 16))
    sh = _norm_shift(_mag(span), 16)
    d = span >> sh
    dm = _mag(d)
    r = 0x7FFFFFFF // dm
    u = _quotient(num >> sh, d, r, 2 * dm)
    rho = _quotient(aa >> sh, d, r, 4 * dm)
    iu, wu = _cell(u, t["u_lo"], t["u_hi"], t["u_scale"], t["n_u"])
    ir, wr = _cell(rho, t["rho_lo"], t["rho_hi"], t["rho_scale"], t["n_rho"])
    tab, n_u = t["s"], t["n_u"]
    k0 = ir * n_u + iu
    r00, r01, r10, r11 = tab[k0], tab[k0 + 1], tab[k0 + n_u], tab[k0 + n_u + 1]
    a0 = r00 + (((r01 - r00) * wu) >> 15)
    a1 = r10 + (((r11 - r10) * wu) >> 15)
    sv = a0 + (((a1 - a0) * wr) >> 15)
    return (sv * i_max + 32768) >> 16


# -- damper model (damper.c) ----------------------------------------------------------
QUAD_LIM = 1 << 30


def damper_motion(c: dict, x: int, v: int, zeta: int) -> tuple[int, int, int]:
    """``mrs_damper_motion``: the damper force's quadratic in the current, F(I) = a I^2 + b I + c (Q15.16 N per
    power of Q15.16 A), at deflection x (Q7.24 m), rate v (Q11.20 m/s) and hysteresis state zeta (Q2.30).
    """
    def pair(k: int) -> int:
        return mul2_coef(v, c["c0_v"][k], zeta, c["alpha_z"][k])

    a, b, k = pair(2), pair(1), pair(0)
    k = fx.add_sat_s32(k, fx.sub_sat_s32(mul_coef(x, c["k0_x"]), c["k0_x0"]))
    cl = lambda w: fx.clamp_s32(w, -QUAD_LIM, QUAD_LIM)  # noqa: E731
    return cl(a), cl(b), cl(k)


def damper_force(q, current: int) -> int:
    """``mrs_damper_force``: F(I) in Q15.16 N of the quadratic ``q`` at ``current`` (Q15.16 A)."""
    a, b, k = q
    t = fx.add_sat_s32(fx.mul_shift_s32(a, current, 16), b)
    return fx.add_sat_s32(fx.mul_shift_s32(t, current, 16), k)


VERTEX_BITS = 14  # significant bits the vertex keeps of the larger of a, b (damper.c)
def _norm_shift(m: int, nbits: int) -> int:
    return max(0, m.bit_length() - nbits)


def damper_range(c: dict, q) -> tuple[int, int, int, int, int]:
    """mrs_damper_range: (lo, hi, i_lo, i_hi, f_imax), the force range over [0, i_max], the smallest
    currents that reach its ends and the force at i_max."""
    a, b, f0 = q
    imax = c["i_max"]
    f1 = damper_force(q, imax)
    up = f1 > f0
    lo, i_lo = (f0, 0) if up else (f1, imax)
    hi, i_hi = (f1, imax) if up else (f0, 0)
    if f0 == f1:
        i_lo = 0
    s = _norm_shift(abs(a) | abs(b), VERTEX_BITS)
    an = a >> s
    if an != 0:
        iv = cdiv(-(b >> s) * 65536, 2 * an)
        if 0 < iv < imax:
            fv = damper_force(q, iv)
            if fv < lo or (fv == lo and iv < i_lo):
                lo, i_lo = fv, iv
            if fv > hi or (fv == hi and iv < i_hi):
                hi, i_hi = fv, iv
    return lo, hi, i_lo, i_hi, f1


def damper_envelope(c: dict, q) -> tuple[int, int]:
    """``mrs_damper_envelope``: the smallest and largest force over I in [0, i_max], Q15.16 N."""
    return damper_range(c, q)[:2]


def damper_clip(rg, v: int, f_demand: int) -> int:
    """``mrs_damper_clip``: the semi-active limiter on a range: a dissipative demand (F v > 0, else 0) clamped
    to the range's [lo, hi], Q15.16 N.
    """
    f = f_demand if (f_demand > 0 and v > 0) or (f_demand < 0 and v < 0) else 0
    return fx.clamp_s32(f, rg[0], rg[1])


def idles(v: int, f_demand: int, f0: int) -> bool:
    """``idles`` (controller.c), the idle rule: the demand ``f_demand`` is not dissipative at rate ``v`` (Q11.20
    m/s), or the force at 0 A ``f0`` gives at least as much in its direction (Q15.16 N)."""
    if v > 0:
        return f_demand <= 0 or f0 >= f_demand
    if v < 0:
        return f_demand >= 0 or f0 <= f_demand
    return True


def damper_limit(c: dict, q, v: int, f_demand: int) -> int:
    """``mrs_damper_limit``: the achievable, dissipative force nearest to ``f_demand`` (Q15.16 N)."""
    return damper_clip(damper_range(c, q), v, f_demand)


INV_BITS = 20  # significant bits the inverse keeps of the largest of a, b, k (damper.c)


def _div_q16(n: int, d: int) -> int:
    """div_q16: trunc(n 2^16 / d) by two 8-bit long-division digits; 2^23 or more comes back as +-2^23."""
    un, ud = abs(n), abs(d)
    q1 = (un << 8) // ud
    q = 1 << 23
    if q1 < 1 << 15:
        q = (q1 << 8) + ((((un << 8) - q1 * ud) << 8) // ud)
    return -q if (n < 0) != (d < 0) else q


def damper_inverse_in(c: dict, q, rg, f_desired: int) -> int:
    """mrs_damper_inverse_in: a force at or beyond an end of the range gets that end's current; one inside
    is solved on the monotone stretch between the two ends' currents (the root whose slope has its sign)."""

    lo, hi, i_lo, i_hi = rg[:4]
    if f_desired <= lo:
        return i_lo
    if f_desired >= hi:
        return i_hi
    up = i_hi > i_lo
    i0, i1 = (i_lo, i_hi) if up else (i_hi, i_lo)
    a, b, qc = q
    k = fx.sub_sat_s32(qc, f_desired)  # c and f are both in [lo, hi]
    s = _norm_shift(abs(a) | abs(b) | abs(k), INV_BITS)
    an, bn, kn = a >> s, b >> s, k >> s
    i = i0
    if an == 0 or abs(a) <= abs(b) >> 12:
        if bn != 0:
            i = _div_q16(-kn, bn)
    else:
        disc = bn * bn - 4 * an * kn
        sq = math.isqrt(disc >> 12) << 6 if disc > 0 else 0
        qq = cdiv(-(bn + sq), 2) if bn >= 0 else cdiv(-(bn - sq), 2)
        if up != (bn >= 0):
            i = _div_q16(qq, an)
        elif qq != 0:
            i = _div_q16(kn, qq)
    return fx.clamp_s32(i, i0, i1)


def damper_inverse(c: dict, q, f_desired: int) -> int:
    """mrs_damper_inverse: the range, then :func:`damper_inverse_in`."""
    return damper_inverse_in(c, q, damper_range(c, q), f_desired)


# -- supervisor (supervisor.c) ----------------------------------------------------------
FAULT_X_RANGE, FAULT_V_RANGE, FAULT_A_RANGE, FAULT_F_RANGE = 0x1, 0x2, 0x4, 0x8
FAULT_X_RATE, FAULT_STALE, FAULT_CMD_TIMEOUT, FAULT_MONITOR_STALE = 0x10, 0x20, 0x40, 0x80
FAULT_SENSOR_MASK = 0x3F
STATE_INIT, STATE_RUN, STATE_FAILSAFE = 0, 1, 2


class FxSupervisor:
    """Twin of ``supervisor.c``: range, rate, staleness and monitor checks on every sample, the fault latch and
    recovery count, and the output current (fail-safe when faulted, clamped, slew-limited; Q15.16 A).
    """

    def __init__(self, cfg: dict):
        self.cfg = cfg
        self.reset()

    def reset(self):
        """``mrs_supervisor_reset``: state INIT, no faults, the output at the fail-safe current."""
        cfg = self.cfg
        self.faults = 0
        self.good = 0
        self.state = STATE_INIT
        self.have_prev = False
        self.x_prev = 0
        self.i_out = fx.clamp_s32(cfg["i_failsafe"], 0, cfg["i_max"])
        self.mon_flags = 0
        self.mon_left = cfg["monitor_limit"] + 1  # the monitor's timeout runs from reset

    def monitor(self, force):
        """The plausibility-only reading as it arrives: its flags hold until the next one."""
        cfg = self.cfg
        f = 0
        if force > cfg["f_max"] or force < -cfg["f_max"]:
            f |= FAULT_F_RANGE
        self.mon_flags = f
        self.mon_left = cfg["monitor_limit"] + 1

    def check(self, x, v, a_floor, a_seat, sample_age, cmd_age, enable):
        """``mrs_supervisor_check``: check one sample (the ``mrs_sensors_t`` fields, their Q formats); returns the
        fault bits raised by it and updates the state machine.
        """
        cfg = self.cfg
        out = lambda w, lim: w > lim or w < -lim  # noqa: E731
        f = 0
        if x < cfg["x_min"] or x > cfg["x_max"]:
            f |= FAULT_X_RANGE
        if out(v, cfg["v_max"]):
            f |= FAULT_V_RANGE
        if out(a_floor, cfg["a_max"]) or out(a_seat, cfg["a_max"]):
            f |= FAULT_A_RANGE
        f |= self.mon_flags
        if self.mon_left == 0:  # monitor_limit + 1 checks since the last readings
            f |= FAULT_MONITOR_STALE
        else:
            self.mon_left -= 1
        waiting = self.state == STATE_INIT and sample_age == 0xFFFF  # before the first sample: not stale
        if sample_age > cfg["stale_limit"] and not waiting:
            f |= FAULT_STALE
        if not f & (FAULT_X_RANGE | FAULT_STALE):
            if self.have_prev and out(fx.sub_sat_s32(x, self.x_prev), cfg["dx_max"]):
                f |= FAULT_X_RATE
            else:
                self.x_prev = x
                self.have_prev = True
        if cmd_age > cfg["cmd_timeout"]:
            f |= FAULT_CMD_TIMEOUT
        restart = False
        if f:
            self.faults |= f
            self.good = 0
            if f & FAULT_X_RATE:
                self.have_prev = False
        elif self.faults:
            self.good += 1
            if self.good >= cfg["recover_count"]:
                self.faults = 0
                self.good = 0
        prev = self.state
        if self.faults or not enable:
            self.state = STATE_INIT if (self.faults == 0 and prev == STATE_INIT) else STATE_FAILSAFE
        else:
            self.state = STATE_RUN
            restart = prev != STATE_RUN
        return f, restart

    def output(self, i_request: int) -> int:
        """``mrs_supervisor_output``: the current to put out (Q15.16 A) for the requested one."""
        cfg = self.cfg
        target = i_request if self.state == STATE_RUN else cfg["i_failsafe"]
        t = fx.clamp_s32(target, 0, cfg["i_max"])
        lo = fx.sub_sat_s32(self.i_out, cfg["slew"])
        hi = fx.add_sat_s32(self.i_out, cfg["slew"])
        self.i_out = fx.clamp_s32(fx.clamp_s32(t, lo, hi), 0, cfg["i_max"])
        return self.i_out


# -- the controller (controller.c) ------------------------------------------------------
LAW_PASSIVE, LAW_ADRC, LAW_PID, LAW_COMFORT, LAW_SKY = 0, 1, 2, 3, 4


class FxController:
    """Twin of ``mrs_controller_step``; cfg from :func:`mrseat.fw.coefficients.controller_config`."""

    def __init__(self, cfg: dict):
        self.cfg = cfg
        self.adrc = FxADRC(cfg["adrc"])
        self.pid = FxPID(cfg["pid"])
        self.comfort = FxComfort(cfg["comfort"])
        self.sky = FxSky(cfg["sky"])
        self.est = FxAbsMotion(cfg["est"])
        self.hyst = FxHyst(cfg["hyst"])
        self.sup = FxSupervisor(cfg["sup"])
        self.reset()

    def reset(self):
        """``mrs_controller_reset``: every module's state cleared, the driver model at the supervisor's output."""
        for b in (self.adrc, self.pid, self.comfort, self.sky, self.est, self.hyst, self.sup):
            b.reset()
        self.f_desired = 0
        self.i_model = self.sup.i_out
        self.pending = False

    def monitor(self, force, weight: int = 0):
        """``mrs_controller_monitor``: a new plausibility-only reading, and the weight setting [kg] (0: none)."""
        self.sup.monitor(force)
        if weight and self.cfg["law"] == LAW_SKY:
            self.sky.weight(weight)

    def sample(self, x, v, a_floor, a_seat=0, sample_age=0, cmd_age=0, enable=True):
        """``mrs_controller_sample``: the sample's work (supervisor, estimators, law, limiter, inverse, driver lag);
        returns ``(current, f_demand, f_desired, faults, state)`` as the C fills ``mrs_output_t``.
        """
        cfg = self.cfg
        raised, restart = self.sup.check(x, v, a_floor, a_seat, sample_age, cmd_age, enable)
        f_dem = f_des = 0
        i_req = cfg["sup"]["i_failsafe"]
        self.pending = False
        if not raised & FAULT_SENSOR_MASK:
            self.est.update(v, a_floor)
            zeta = self.hyst.update(x)
            if self.sup.state == STATE_RUN:
                if restart:
                    self.adrc.reset()
                    self.pid.reset()
                    self.comfort.reset()
                if cfg["law"] == LAW_PASSIVE:
                    i_req = cfg["passive_current"]
                else:
                    q = damper_motion(cfg["damper"], x, v, zeta)
                    if cfg["law"] == LAW_COMFORT:
                        f_dem = self.comfort.update(x, v, a_seat, a_floor, self.est.v0, damper_force(q, self.i_model))
                    elif cfg["law"] == LAW_SKY:
                        f_dem = self.sky.update(x, v, self.est.v0)
                    elif cfg["law"] == LAW_ADRC:
                        f_dem = self.adrc.update(self.est.zs, 0)
                    else:
                        f_dem = self.pid.update(self.est.zs)
                    if cfg.get("idle", 0) and idles(v, f_dem, q[2]):
                        f_des, i_des = q[2], 0  # 0 A, and the force it gives
                    else:
                        rg = damper_range(cfg["damper"], q)
                        f_des = damper_clip(rg, v, f_dem)
                        i_des = damper_inverse_in(cfg["damper"], q, rg, f_des)
                    i_req = driver_command(cfg["driver"], self.i_model, i_des, cfg["sup"]["i_max"])
                    self.pending = cfg["law"] < LAW_COMFORT
        self.f_desired = f_des
        current = self.sup.output(i_req)
        self.i_model = driver_model(cfg["driver"], self.i_model, current)
        return current, f_dem, f_des, self.sup.faults, self.sup.state

    def background(self):
        """``mrs_controller_background``: the work after the current is out (the ADRC's prediction, the PID's
        commit)."""
        if self.pending:
            if self.cfg["law"] == LAW_ADRC:
                self.adrc.predict(self.f_desired)
            elif self.cfg["law"] == LAW_PID:
                self.pid.commit(self.f_desired)
            self.pending = False

    def step(self, x, v, a_seat, a_floor, force, sample_age=0, cmd_age=0, enable=True, monitor=True, weight=0):
        """One period; with ``monitor``, a new force reading (and weight setting [kg], 0: none) first (as every
        period on a seat wired straight to the ECU)."""
        if monitor:
            self.monitor(force, weight)
        out = self.sample(x, v, a_floor, a_seat, sample_age, cmd_age, enable)
        self.background()
        return out
