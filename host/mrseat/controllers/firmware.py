"""The C firmware controller (``mrs_controller_step`` through cffi) behind the Controller interface.

``fw-adrc`` (tuned preset), ``fw-adrc-table3``, ``fw-pid`` and ``fw-passive``
run the whole flashable chain -- supervisor, estimators, law, semi-active
limiter, analytic inverse, current limits -- in fixed point; ``fw-adrc-anfis``
and ``fw-adrc-table3-anfis`` the paper's full chain with the compiled ANFIS
inverse (``firmware/generated/mrs_anfis_model.c``) in the inverse slot. The plant's
float sensor readings are quantised to the firmware formats (round to
nearest, ``formats.h``) exactly as the HIL's sensor frame will carry them;
the commanded current comes back as Q15.16 A.
"""
from __future__ import annotations

from .. import coefdesign
from .base import Command, ControlContext, Controller

FW_NAMES = {  # name: (law, ADRC preset, inverse)
    "fw-adrc": ("adrc", "tuned", "analytic"),
    "fw-adrc-table3": ("adrc", "table3", "analytic"),
    "fw-pid": ("pid", "table3", "analytic"),
    "fw-passive": ("passive", None, "analytic"),
    "fw-adrc-anfis": ("adrc", "tuned", "anfis"),
    "fw-adrc-table3-anfis": ("adrc", "table3", "anfis"),
}

_SP = 2.0**coefdesign.POS_FRAC
_SV = 2.0**coefdesign.VEL_FRAC
_SA = 2.0**coefdesign.ACC_FRAC
_SF = 2.0**coefdesign.FORCE_FRAC
_INV_I = 1.0 / 2.0**coefdesign.CUR_FRAC


def _q(x: float, s: float) -> int:
    v = int(round(x * s))
    return -(2**31) if v < -(2**31) else 2**31 - 1 if v > 2**31 - 1 else v


class FirmwareController(Controller):
    def __init__(self, name: str, **supervisor):
        if name not in FW_NAMES:
            raise ValueError(f"unknown firmware controller {name!r}")
        self.name = name
        self.law, self.preset, self.inverse = FW_NAMES[name]
        self.supervisor = supervisor

    def config(self, ctx: ControlContext) -> dict:
        from .laws import ADRC_PRESETS

        adrc = ADRC_PRESETS[self.preset] if self.law == "adrc" else None
        return coefdesign.controller_config(self.law, ctx.damper, ctx.dt, adrc=adrc, inverse=self.inverse,
                                            **self.supervisor)

    def reset(self, ctx: ControlContext) -> None:
        from ..firmware import Controller as FwController

        self.fw = FwController(self.config(ctx))
        self._step = self.fw.step

    def step(self, s) -> Command:
        cur, f_dem, f_des, _, _ = self._step(_q(s.x_rel, _SP), _q(s.v_rel, _SV), _q(s.a_seat, _SA),
                                             _q(s.a_floor, _SA), _q(s.force, _SF))
        return Command(cur * _INV_I, demand=f_dem / _SF, desired=f_des / _SF)

    def describe(self):
        return {"firmware": True, "law": self.law, "preset": self.preset, "inverse": self.inverse,
                "supervisor": self.supervisor}
