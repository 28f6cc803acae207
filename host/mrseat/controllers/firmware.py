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


def frame_values(s) -> dict:
    """The physical values the plant puts into its SENSOR and FORCE frames."""
    return {"X_rel": s.x_rel, "V_rel": s.v_rel, "A_seat": s.a_seat, "Force": s.force, "A_floor": s.a_floor,
            "I_meas": s.current}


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
        self.frames = ctx.frames

    def step(self, s) -> Command:
        if self.frames:
            return self.step_frames(frame_values(s))
        cur, f_dem, f_des, _, _ = self._step(_q(s.x_rel, _SP), _q(s.v_rel, _SV), _q(s.a_seat, _SA),
                                             _q(s.a_floor, _SA), _q(s.force, _SF))
        return Command(cur * _INV_I, demand=f_dem / _SF, desired=f_des / _SF)

    def step_frames(self, sensor: dict, force: dict | None = None, sample_age: int = 0, cmd_age: int = 0,
                    enable: bool = True) -> Command:
        """One period from decoded frame values (what the HIL's ECU node receives).

        ``sensor`` holds the SENSOR frame's physical values and, when ``force``
        is None, the FORCE frame's too. The returned current is what the
        CURRENT frame carries (its resolution applied)."""
        from ..hil import frames as fr

        f = sensor if force is None else force
        if force is None:
            sensor = fr.quantize("SENSOR", sensor)
            f = fr.quantize("FORCE", f)
        cur, f_dem, f_des, faults, state = self._step(
            _q(sensor["X_rel"], _SP), _q(sensor["V_rel"], _SV), _q(sensor["A_seat"], _SA),
            _q(f["A_floor"], _SA), _q(f["Force"], _SF), sample_age, cmd_age, enable)
        self.last_status = (faults, state)
        i_cmd = fr.quantize("CURRENT", {"I_cmd": cur * _INV_I, "Mode": 1})["I_cmd"]
        return Command(i_cmd, demand=f_dem / _SF, desired=f_des / _SF)

    def describe(self):
        return {"firmware": True, "law": self.law, "preset": self.preset, "inverse": self.inverse,
                "supervisor": self.supervisor}
