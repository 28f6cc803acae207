"""The controllers compiled: each controller with a compiled form exports its coefficients after its own
``reset`` (so they are the reference's, computed once in Python) and :func:`control` runs its period.

A controller's compiled form (:func:`compiled_form`) is three arrays:

- ``cp`` float64 [:data:`NCP`]: which controller (``CP_KIND``: the ``K_*`` codes), its law and inverse, the
  damper model it was designed with, the estimator's, the lag inverse's and the law's coefficients;
- ``cs`` float64 [:data:`NCS`]: its state (estimator, hysteresis observer, play, driver model, the law's);
- for the firmware chains, the C controller itself (``mrs_controller_t``, allocated and configured by
  :class:`mrseat.fw.binding.Controller`) as a byte view, stepped by ``mrs_controller_step_flat`` through a
  function pointer (:data:`FW_STEP`): the C code that runs is the firmware's, nothing is reimplemented.

:func:`control` writes the period's command into ``cmd`` [:data:`NCMD`] (``C_*``): the current [A], the
ideal actuator's force [N] and whether it acts, the demand and the limited force [N], and whether the
current reaches the fluid at once. Every law's arithmetic is the reference's (``mrseat.controllers``),
in the same order; the equivalence tests hold them to it bit for bit.

Not compiled (the loop runs them on the reference path): the float ANFIS inverses (``*-anfis``,
``*-anfis-loop``: numpy's reductions set their order), the firmware over CAN frames (``frames``: the
codec and the E2E protection are the HIL's, in Python), and any controller a caller wraps or records.
"""
from __future__ import annotations

import ctypes
import math

import numpy as np

from . import INLINE, JIT, njit
from ..models.plant import envelope, idles, solve_current
from .plant import (O_A1, O_AFLOOR, O_ASEAT, O_CURRENT, O_FORCE, O_HYST, O_V0, O_V1, O_VREL, O_VS, O_XREL, O_Z0, O_Z1,
                    O_ZS, hyst_n1, hyst_rk4)

_solve = njit(**JIT)(solve_current)
_envelope = njit(**JIT)(envelope)
_idles = njit(**INLINE)(idles)

# controller kinds
K_PASSIVE, K_FIRMWARE, K_CHAIN, K_ONOFF, K_ACTIVE, K_BOUND, K_FRAMES = range(7)
# chain laws and inverses
L_SKYHOOK, L_GROUNDHOOK, L_PID, L_ADRC, L_COMFORT = range(5)
INV_ANALYTIC, INV_EXACT = range(2)

(CP_KIND, CP_LAW, CP_INV, CP_LAG_TAU, CP_LAG_E, CP_LAG_G, CP_IMAX, CP_PLAY, CP_C0A, CP_C0B, CP_C0C, CP_ALA, CP_ALB,
 CP_ALC, CP_K0, CP_X0, CP_BETA, CP_GAMMA, CP_N, CP_A, CP_ZSAT, CP_EST_IDEAL, CP_EST_E, CP_EST_G, CP_IDLE) = range(25)
CP_LAW0 = 25  # the law's coefficients from here
CP_K = 48  # the bound's gain and Wk blocks from here
NCP = 128
(CS_V0, CS_ZS, CS_VS, CS_OBS_Z, CS_OBS_X, CS_OBS_HAVE, CS_PLAY_X, CS_PLAY_HAVE, CS_IMODEL) = range(9)
CS_LAW0 = 9
NCS = 48
(C_CURRENT, C_FORCE, C_HAS_FORCE, C_DEMAND, C_DESIRED, C_DIRECT, C_FAULTS, C_CLIPPED) = range(8)
NCMD = 8


def _fw_step_pointer():
    """``mrs_controller_step_flat`` as a ctypes function pointer (numba calls it; an argument of the loop, so
    the cached machine code does not depend on where the extension is loaded)."""
    # the binding on first use: numba imports this module to compile it, and needs no firmware for that
    from ..fw.binding import ffi, lib

    addr = int(ffi.cast("uintptr_t", ffi.addressof(lib, "mrs_controller_step_flat")))
    proto = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p)
    return proto(addr)


_FW_STEP = []


def fw_step(address: int | None = None):
    """The firmware's flat step function pointer (made once per process), or that of the C function at
    ``address`` of the same form (``int f(void *state, const void *in, void *out)``: the frames twin)."""
    if address is not None:
        return ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p)(address)
    if not _FW_STEP:
        _FW_STEP.append(_fw_step_pointer())
    return _FW_STEP[0]


# -- the parts -----------------------------------------------------------------------------------------
@njit(**INLINE)
def _est(cp, cs, r):
    """AbsoluteMotion.update: (zs, vs) after sample r."""
    if cp[CP_EST_IDEAL] != 0.0:
        cs[CS_ZS] = r[O_ZS]
        cs[CS_VS] = r[O_VS]
        return cs[CS_ZS], cs[CS_VS]
    e, g = cp[CP_EST_E], cp[CP_EST_G]
    cs[CS_V0] = e * cs[CS_V0] + g * r[O_AFLOOR]
    cs[CS_ZS] = e * cs[CS_ZS] + g * cs[CS_VS]
    cs[CS_VS] = r[O_VREL] + cs[CS_V0]
    return cs[CS_ZS], cs[CS_VS]


@njit(**INLINE)
def _play(cp, cs, x):
    p = cp[CP_PLAY]
    if p <= 0:
        return x
    if cs[CS_PLAY_HAVE] == 0.0:
        cs[CS_PLAY_X] = x
        cs[CS_PLAY_HAVE] = 1.0
    lo, hi = x - p, x + p
    xp = cs[CS_PLAY_X]
    cs[CS_PLAY_X] = lo if xp < lo else hi if xp > hi else xp
    return cs[CS_PLAY_X]


@njit(**INLINE)
def _observe(cp, cs, x_rel_m):
    """HysteresisObserver.update: z [mm] after the deflection moved to x_rel_m [m]."""
    x_mm = 1000.0 * x_rel_m
    if cs[CS_OBS_HAVE] != 0.0:
        dx = x_mm - cs[CS_OBS_X]
        if cp[CP_N] == 1.0:
            cs[CS_OBS_Z] = hyst_n1(cp[CP_A], cp[CP_BETA], cp[CP_GAMMA], cs[CS_OBS_Z], dx)
        elif dx != 0.0:
            cs[CS_OBS_Z] = hyst_rk4(cp[CP_A], cp[CP_BETA], cp[CP_GAMMA], cp[CP_N], cp[CP_ZSAT], cs[CS_OBS_Z], dx)
    cs[CS_OBS_X] = x_mm
    cs[CS_OBS_HAVE] = 1.0
    return cs[CS_OBS_Z]


@njit(**INLINE)
def _limit(cp, f_demand, x_rel, v_rel, z_mm):
    f = f_demand if f_demand * v_rel > 0.0 else 0.0
    lo, hi = _envelope(cp[CP_C0A], cp[CP_C0B], cp[CP_C0C], cp[CP_ALA], cp[CP_ALB], cp[CP_ALC], cp[CP_K0], cp[CP_X0],
                       cp[CP_IMAX], 1000.0 * x_rel, 1000.0 * v_rel, z_mm)
    return hi if f > hi else lo if f < lo else f


@njit(**INLINE)
def _current(cp, f, x_rel, v_rel, z_mm):
    return _solve(cp[CP_C0A], cp[CP_C0B], cp[CP_C0C], cp[CP_ALA], cp[CP_ALB], cp[CP_ALC], cp[CP_K0], cp[CP_X0],
                  cp[CP_IMAX], f, 1000.0 * x_rel, 1000.0 * v_rel, z_mm)


@njit(**INLINE)
def _f0(cp, x_rel, v_rel, z_mm):
    """BoucWenParams.force at 0 A [N] (its terms in its order: the same bits)."""
    return cp[CP_C0A] * (1000.0 * v_rel) + cp[CP_K0] * (1000.0 * x_rel - cp[CP_X0]) + cp[CP_ALA] * z_mm


@njit(**INLINE)
def _lag(cp, cs, i_desired):
    """DriverLagInverse.command."""
    if cp[CP_LAG_TAU] <= 0:
        cs[CS_IMODEL] = i_desired
        return i_desired
    e = cp[CP_LAG_E]
    i = (i_desired - e * cs[CS_IMODEL]) * cp[CP_LAG_G]
    i = 0.0 if i < 0.0 else cp[CP_IMAX] if i > cp[CP_IMAX] else i
    cs[CS_IMODEL] = e * cs[CS_IMODEL] + (1.0 - e) * i
    return i


@njit(**JIT)
def _demand(cp, cs, r):
    """The chain law's force demand [N] for sample r."""
    law = int(cp[CP_LAW])
    L = CP_LAW0
    S = CS_LAW0
    if law == L_SKYHOOK:
        zs, vs = _est(cp, cs, r)
        return cp[L] * vs
    if law == L_GROUNDHOOK:
        zs, vs = _est(cp, cs, r)
        v0 = vs - r[O_VREL]
        return cp[L + 2] * cp[L] * vs - (1.0 - cp[L + 2]) * cp[L + 1] * v0
    if law == L_PID:
        y, vs = _est(cp, cs, r)
        if cs[S + 2] == 0.0:
            cs[S + 1] = y
            cs[S + 2] = 1.0
        dy = (y - cs[S + 1]) / cp[L + 3]
        cs[S + 1] = y
        ad = cp[L + 4]
        cs[S + 3] = ad * cs[S + 3] + (1.0 - ad) * dy
        e = -y
        u = cp[L] * e + cs[S] - cp[L + 2] * cs[S + 3]
        u_max = cp[L + 6]
        u = max(-u_max, min(u_max, u))
        cs[S + 4] = e
        cs[S + 5] = u
        return -1000.0 * u
    if law == L_ADRC:
        y, vs = _est(cp, cs, r)
        if cs[S + 3] == 0.0:
            cs[S] = y
            cs[S + 1] = 0.0
            cs[S + 2] = 0.0
            cs[S + 3] = 1.0
        x1, x2, x3 = cs[S], cs[S + 1], cs[S + 2]
        e = y - x1
        x1 += cp[L] * e
        x2 += cp[L + 1] * e
        x3 += cp[L + 2] * e
        cs[S], cs[S + 1], cs[S + 2] = x1, x2, x3
        U = cp[L + 3] * (0.0 - x1) - cp[L + 4] * x2 - cp[L + 5] * x3
        u = U / cp[L + 6]
        u_max = cp[L + 7]
        cs[S + 4] = max(-u_max, min(u_max, u))
        return -1000.0 * cs[S + 4]
    # L_COMFORT: F = -(g_x x + g_v v + g_q q + g_b b + g_v0 v0 + g_a0 a_floor), the severity band's gains, the end zone
    b = cp[L + 6] * r[O_ASEAT] + cp[L + 7] * r[O_XREL] + cs[S + 1]
    eq = cp[L + 9]
    cs[S] = eq * cs[S] + (1.0 - eq) * b / cp[L + 8]
    zs, vs = _est(cp, cs, r)
    v0 = vs - r[O_VREL]
    g = L
    ne = int(cp[L + 10])
    if ne > 0:
        x = r[O_XREL]
        es = cp[L + 11]
        cs[S + 2] = es * cs[S + 2] + (1.0 - es) * (x * x)
        band = 0
        for j in range(ne):
            if cs[S + 2] >= cp[L + 15 + j]:
                band += 1
        if band > 0:
            g = CP_K + 6 * (band - 1)
    f = -(cp[g] * r[O_XREL] + cp[g + 1] * r[O_VREL] + cp[g + 2] * cs[S] + cp[g + 3] * b + cp[g + 4] * v0
          + cp[g + 5] * r[O_AFLOOR])
    x_stop = cp[L + 12]  # the end zone (controllers.comfort.Adaptation): braked when v_o^2 > 2 a_end d
    if x_stop > 0.0:
        vo = r[O_VREL] if r[O_XREL] > 0.0 else -r[O_VREL]
        if vo > 0.0:
            ex = vo * vo - 2.0 * cp[L + 13] * (x_stop - abs(r[O_XREL]))
            if ex > 0.0:
                fe = cp[L + 14] * ex
                f += fe if r[O_XREL] > 0.0 else -fe
    return f


@njit(**JIT)
def _commit(cp, cs, f_applied):
    law = int(cp[CP_LAW])
    L = CP_LAW0
    S = CS_LAW0
    if law == L_PID:
        u_lim = -f_applied / 1000.0
        cs[S] += cp[L + 3] * (cp[L + 1] * cs[S + 4] + (u_lim - cs[S + 5]) / cp[L + 5])
    elif law == L_ADRC:
        U = cp[L + 6] * (-f_applied / 1000.0)
        x1, x2, x3 = cs[S], cs[S + 1], cs[S + 2]
        cs[S] = x1 + x2 + 0.5 * x3 + 0.5 * U
        cs[S + 1] = x2 + x3 + U
        cs[S + 2] = x3


@njit(**JIT)
def _chain(cp, cs, r, cmd):
    """SemiActiveChain.step."""
    truth = cp[CP_INV] == INV_EXACT
    if truth:
        z_hat = r[O_HYST]
        x, v = r[O_ZS] - r[O_Z0], r[O_VS] - r[O_V0]
        f_dem = _demand(cp, cs, r)
    else:
        z_hat = _observe(cp, cs, _play(cp, cs, r[O_XREL]))
        x, v = r[O_XREL], r[O_VREL]
        if int(cp[CP_LAW]) == L_COMFORT:  # the damper's force now, at the modelled fluid current
            i = cs[CS_IMODEL]
            cs[CS_LAW0 + 1] = ((cp[CP_C0A] + i * (cp[CP_C0B] + i * cp[CP_C0C])) * (1000.0 * v)
                               + cp[CP_K0] * (1000.0 * x - cp[CP_X0])
                               + (cp[CP_ALA] + i * (cp[CP_ALB] + i * cp[CP_ALC])) * z_hat)
        f_dem = _demand(cp, cs, r)
    f0 = _f0(cp, x, v, z_hat) if cp[CP_IDLE] > 0.0 else 0.0
    if cp[CP_IDLE] > 0.0 and _idles(f_dem, v, f0):  # 0 A, and the force it gives
        f_des = f0
        i = 0.0
    else:
        f_des = _limit(cp, f_dem, x, v, z_hat)
        i = _current(cp, f_des, x, v, z_hat)
    _commit(cp, cs, f_des)
    if truth:
        cmd[C_CURRENT] = i
        cmd[C_DIRECT] = 1.0
    else:
        cmd[C_CURRENT] = _lag(cp, cs, i)
    cmd[C_DEMAND] = f_dem
    cmd[C_DESIRED] = f_des


@njit(**JIT)
def _bound(cp, cs, r, cmd):
    """ClippedOptimal.step (the Wk term in its real modal blocks, cp[CP_K + 16:])."""
    L = CP_LAW0
    K = CP_K
    nw = int(cp[L + 2])
    q1 = r[O_Z1] - r[O_Z0]
    qs = r[O_ZS] - r[O_Z0]
    y = 0.0
    nb = int(cp[L + 3])
    for b in range(nb):
        o = K + 16 + 8 * b
        x = CS_LAW0 + 2 + 2 * b
        x1, x2 = cs[x], cs[x + 1]
        y += cp[o + 6] * x1 + cp[o + 7] * x2
        cs[x] = cp[o] * x1 + cp[o + 1] * x2 + cp[o + 4] * r[O_A1]
        cs[x + 1] = cp[o + 2] * x1 + cp[o + 3] * x2 + cp[o + 5] * r[O_A1]
    f = -(cp[K] * q1 + cp[K + 1] * qs + cp[K + 2] * r[O_V1] + cp[K + 3] * r[O_VS]) - y
    if cp[L + 1] != 0.0:
        a0 = 0.0 if cs[CS_LAW0 + 1] == 0.0 else (r[O_V0] - cs[CS_LAW0]) / cp[L + 4]
        cs[CS_LAW0] = r[O_V0]
        cs[CS_LAW0 + 1] = 1.0
        f -= cp[K + 4 + nw] * r[O_V0] + cp[K + 5 + nw] * a0
    if cp[L] == 0.0:
        cmd[C_CURRENT] = 0.0
        cmd[C_FORCE] = f
        cmd[C_HAS_FORCE] = 1.0
        cmd[C_DEMAND] = f
        cmd[C_DESIRED] = f
        return
    xr, vr = qs, r[O_VS] - r[O_V0]
    f_des = _limit(cp, f, xr, vr, r[O_HYST])
    cmd[C_CURRENT] = _current(cp, f_des, xr, vr, r[O_HYST])
    cmd[C_DEMAND] = f
    cmd[C_DESIRED] = f_des
    cmd[C_DIRECT] = 1.0


@njit(**INLINE)
def _q(x, s):
    v = x * s
    if v >= 2147483647.0:
        return 2147483647
    if v <= -2147483648.0:
        return -2147483648
    return round(v)


@njit(**INLINE)  # inlined into the loop: a call passing eight arrays cost 0.14 us a period (their reference counts)
def control(cp, cs, r, cmd, fw_fn, fw_ctrl, fw_in, fw_out, tw_in, tw_out):
    """One period of the controller ``cp``/``cs`` on the sensor reading ``r`` into ``cmd``; returns the C
    status for the firmware (0: OK), else 0. ``fw_in``/``fw_out`` (int32) and ``tw_in``/``tw_out`` (float64)
    are the C step's work arrays (the controller's flat step, the frames twin's)."""
    cmd[C_CURRENT] = 0.0
    cmd[C_FORCE] = 0.0
    cmd[C_HAS_FORCE] = 0.0
    cmd[C_DEMAND] = math.nan
    cmd[C_DESIRED] = math.nan
    cmd[C_DIRECT] = 0.0
    cmd[C_FAULTS] = 0.0
    cmd[C_CLIPPED] = 0.0
    kind = int(cp[CP_KIND])
    if kind == K_PASSIVE:
        cmd[C_CURRENT] = cp[CP_LAW0]
    elif kind == K_FIRMWARE:
        L = CP_LAW0
        fw_in[0] = _q(r[O_XREL], cp[L])
        fw_in[1] = _q(r[O_VREL], cp[L + 1])
        fw_in[2] = _q(r[O_ASEAT], cp[L + 2])
        fw_in[3] = _q(r[O_AFLOOR], cp[L + 2])
        fw_in[4] = _q(r[O_FORCE], cp[L + 3])
        st = fw_fn(fw_ctrl.ctypes, fw_in.ctypes, fw_out.ctypes)
        if st != 0:
            return st
        cmd[C_CURRENT] = fw_out[0] * cp[L + 4]
        cmd[C_DEMAND] = fw_out[1] / cp[L + 3]
        cmd[C_DESIRED] = fw_out[2] / cp[L + 3]
        cmd[C_FAULTS] = fw_out[3]
    elif kind == K_FRAMES:  # twin.h: the SENSOR and FORCE frames, the C ECU, the damper driver
        tw_in[0] = r[O_XREL]
        tw_in[1] = r[O_VREL]
        tw_in[2] = r[O_ASEAT]
        tw_in[3] = r[O_AFLOOR]
        tw_in[4] = r[O_FORCE]
        tw_in[5] = r[O_CURRENT]
        tw_in[6] = cp[CP_LAW0]
        st = fw_fn(fw_ctrl.ctypes, tw_in.ctypes, tw_out.ctypes)
        if st != 0:
            return st
        cmd[C_CURRENT] = tw_out[0]
        cmd[C_DEMAND] = tw_out[1] / cp[CP_LAW0 + 1]
        cmd[C_DESIRED] = tw_out[2] / cp[CP_LAW0 + 1]
        cmd[C_FAULTS] = tw_out[3]
        cmd[C_CLIPPED] = tw_out[5]
    elif kind == K_CHAIN:
        _chain(cp, cs, r, cmd)
    elif kind == K_ONOFF:
        zs, vs = _est(cp, cs, r)
        cmd[C_CURRENT] = cp[CP_IMAX] if vs * r[O_VREL] > 0.0 else 0.0
    elif kind == K_ACTIVE:
        zs, vs = _est(cp, cs, r)
        f = cp[CP_LAW0] * vs
        cmd[C_FORCE] = f
        cmd[C_HAS_FORCE] = 1.0
        cmd[C_DEMAND] = f
        cmd[C_DESIRED] = f
    else:
        _bound(cp, cs, r, cmd)
    return 0


# -- what a controller exports ---------------------------------------------------------------------------
class CompiledForm:
    """A controller's compiled form: ``cp``, ``cs`` and, for a firmware chain, the C controller's bytes."""

    def __init__(self, kind: int, fw_ctrl: np.ndarray | None = None, fw_address: int | None = None):
        self.cp = np.zeros(NCP)
        self.cs = np.zeros(NCS)
        self.cp[CP_KIND] = kind
        self.fw_ctrl = np.zeros(8, np.uint8) if fw_ctrl is None else fw_ctrl
        self.fw_address = fw_address  # the C step's address (None: mrs_controller_step_flat)
        self.keep = None  # what owns fw_ctrl's memory
        self.after = None  # called after the run (the controller takes back what the C side counted)

    def damper(self, p) -> None:
        """The damper model the controller is designed with (:class:`mrseat.models.bouc_wen.BoucWenParams`)."""
        cp = self.cp
        cp[CP_C0A:CP_C0C + 1] = p.c0_poly
        cp[CP_ALA:CP_ALC + 1] = p.alpha_poly
        cp[CP_K0], cp[CP_X0], cp[CP_BETA], cp[CP_GAMMA], cp[CP_N], cp[CP_A] = p.k0, p.x0, p.beta, p.gamma, p.n, p.A
        cp[CP_ZSAT], cp[CP_IMAX] = p.z_sat, p.current_max

    def estimator(self, est) -> None:
        """An :class:`~mrseat.controllers.estimators.AbsoluteMotion` after its reset."""
        self.cp[CP_EST_IDEAL] = 1.0 if est.sensing == "ideal" else 0.0
        self.cp[CP_EST_E], self.cp[CP_EST_G] = est._e, est._g

    def law(self, *values) -> None:
        """The law's coefficients, in the order :func:`_demand` reads them."""
        self.cp[CP_LAW0:CP_LAW0 + len(values)] = values


def compiled_form(controller, ctx) -> CompiledForm | None:
    """The compiled form of ``controller`` after ``controller.reset(ctx)``, or None when it has none (the
    loop then runs the reference path)."""
    f = getattr(controller, "compiled_form", None)
    if f is None:
        return None
    controller.reset(ctx)
    return f()
