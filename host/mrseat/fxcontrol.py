"""Bit-exact integer models of the firmware controllers (``firmware/src/*.c``).

Each class is the Python twin of one C module and performs the same integer
operations in the same order, using :mod:`mrseat.fixedpoint` (which is itself
checked against the C arithmetic bit for bit). They generate the vector files
in ``tests/vectors/`` and serve as the executable specification of the C.

- :class:`FxADRC` -- ``adrc.c``: ZOH current ESO (Q0.63 states) + PD (update / predict)
- :class:`FxAbsMotion` -- ``absmotion.c``: absolute motion from the floor accelerometer
- :class:`FxPID` -- ``pid.c``: PID with filtered derivative and back-calculation

Coefficients are dicts from :mod:`mrseat.coefdesign` (``Coef`` values).
"""
from __future__ import annotations

from . import fixedpoint as fx
from .coefdesign import Coef


def mul_coef(x: int, c: Coef) -> int:
    return fx.mul_shift_s32(x, c.m, c.sh)


class FxADRC:
    """Twin of ``adrc.c``: observer states int64 Q0.63 m, control law on Q0.31 views."""

    def __init__(self, c: dict):
        self.c = c
        self.reset()

    def reset(self):
        self.xi1 = self.xi2 = self.xi3 = 0
        self.started = False

    @staticmethod
    def _gain(e: int, l: Coef) -> int:
        return fx.scale_s64(e * l.m, l.sh - 32)

    def update(self, y: int, r: int = 0) -> int:
        c = self.c
        y63 = y << 32
        if not self.started:
            self.xi1, self.xi2, self.xi3 = y63, 0, 0
            self.started = True
        e = fx.hi_s64(fx.sub_sat_s64(y63, self.xi1))
        self.xi1 = fx.add_sat_s64(self.xi1, self._gain(e, c["l1"]))
        self.xi2 = fx.add_sat_s64(self.xi2, self._gain(e, c["l2"]))
        self.xi3 = fx.add_sat_s64(self.xi3, self._gain(e, c["l3"]))
        ep = fx.sub_sat_s32(r, fx.hi_s64(self.xi1))
        u = fx.sub_sat_s32(mul_coef(ep, c["kp"]), mul_coef(fx.hi_s64(self.xi2), c["kd"]))
        u = fx.sub_sat_s32(u, fx.hi_s64(self.xi3))
        f = mul_coef(u, c["u_to_force"])
        return fx.clamp_s32(f, -c["f_max"], c["f_max"])

    def predict(self, f_applied: int) -> None:
        u63 = mul_coef(f_applied, self.c["force_to_u"]) << 32
        x1 = fx.add_sat_s64(self.xi1, self.xi2)
        x1 = fx.add_sat_s64(x1, fx.half_round_s64(self.xi3))
        x1 = fx.add_sat_s64(x1, fx.half_round_s64(u63))
        self.xi2 = fx.add_sat_s64(fx.add_sat_s64(self.xi2, self.xi3), u63)
        self.xi1 = x1


class FxAbsMotion:
    def __init__(self, c: dict):
        self.c = c
        self.reset()

    def reset(self):
        self.v0 = self.vs = self.zs = 0

    def update(self, v_rel: int, a_floor: int) -> None:
        c = self.c
        self.v0 = fx.add_sat_s32(mul_coef(self.v0, c["e"]), mul_coef(a_floor, c["g_a"]))
        self.zs = fx.add_sat_s32(mul_coef(self.zs, c["e"]), mul_coef(self.vs, c["g_v"]))
        self.vs = fx.add_sat_s32(fx.shl_sat_s32(v_rel, 8), self.v0)


class FxPID:
    def __init__(self, c: dict):
        self.c = c
        self.reset()

    def reset(self):
        self.f_i = self.dq = self.y_prev = self.f_cmd = self.y = 0
        self.started = False

    def update(self, y: int) -> int:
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
        c = self.c
        aw = mul_coef(fx.sub_sat_s32(f_applied, self.f_cmd), c["c_aw"])
        self.f_i = fx.add_sat_s32(self.f_i, fx.add_sat_s32(mul_coef(self.y, c["c_i"]), aw))
