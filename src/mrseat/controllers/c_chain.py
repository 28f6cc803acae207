"""The C firmware controller (``mrs_controller_step`` through cffi) behind the Controller interface.

``fw-adrc`` (tuned preset), ``fw-adrc-table3``, ``fw-pid`` and ``fw-passive``
run the whole flashable chain -- supervisor, estimators, law, semi-active
limiter, analytic inverse, current limits -- in fixed point; ``fw-adrc-anfis``
and ``fw-adrc-table3-anfis`` the paper's full chain with the compiled ANFIS
inverse (``firmware/generated/mrs_anfis_model.c``) in the inverse slot. The
comfort laws in C: ``fw-lqg``, ``fw-skyhook``, ``fw-hybrid`` (``comfort.h``)
and ``fw-adrc-sky`` (the ADRC with its comfort target), each with the driver
lag's inverse (``driver.h``) and the deflection play, their parameters those of
the float law they twin (``lqg``, ``skyhook-lc``, ``hybrid-lc``, ``adrc-sky``:
the shipped tuned presets unless parameters are given). The plant's
float sensor readings are quantised to the firmware formats (round to
nearest, ``formats.h``); the commanded current comes back as Q15.16 A.
Offline, every period's force and seat acceleration go to the supervisor (a
seat wired to the ECU). With ``frames`` (the HIL's twin) the readings travel as
the HIL's do: the plant's SENSOR frame every period and its FORCE frame at the
monitor rate (sampled in period k, heard before period k + 1's SENSOR) go into
the C ECU (:class:`mrseat.fw.binding.Ecu`: frame checks, E2E, the conversions,
the controller, the CURRENT frame), the command is what its CURRENT frame
carries -- the same ECU the HIL's ECU node drives, so the two are equal bit for
bit.
"""
from __future__ import annotations

from ..actuator.driver import DamperDriver, FramesTwin
from ..can import frames as fr
from ..can.frames import frame_values, monitor_every
from ..errors import InputError
from ..fw import coefficients
from ..fw.binding import Controller as FwController
from ..fw.binding import Ecu
from .base import Command, ControlContext, Controller
from .comfort import ADAPT_DEFAULTS, Adaptation, lqg_gains, sky_adapt_gains, skyhook_gains
from .laws import ADRC_PRESETS

FW_NAMES = {  # name: (firmware law, ADRC preset or the float law it twins, inverse)
    "fw-adrc": ("adrc", "tuned", "analytic"),
    "fw-adrc-table3": ("adrc", "table3", "analytic"),
    "fw-pid": ("pid", "table3", "analytic"),
    "fw-passive": ("passive", None, "analytic"),
    "fw-adrc-anfis": ("adrc", "tuned", "anfis"),
    "fw-adrc-table3-anfis": ("adrc", "table3", "anfis"),
    "fw-lqg": ("comfort", "lqg", "analytic"),
    "fw-skyhook": ("comfort", "skyhook-lc", "analytic"),
    "fw-hybrid": ("comfort", "hybrid-lc", "analytic"),
    "fw-adrc-sky": ("adrc", "adrc-sky", "analytic"),
    "fw-lqg-anfis": ("comfort", "lqg", "lookup"),
    "fw-sky-adapt": ("sky", "sky-adapt", "analytic"),
}
#: the firmware laws that twin a float comfort law (their parameters are that law's)
FW_TWINS = {"fw-lqg": "lqg", "fw-skyhook": "skyhook-lc", "fw-hybrid": "hybrid-lc", "fw-adrc-sky": "adrc-sky",
            "fw-lqg-anfis": "lqg", "fw-sky-adapt": "sky-adapt"}

_SP = 2.0**coefficients.POS_FRAC
_SV = 2.0**coefficients.VEL_FRAC
_SA = 2.0**coefficients.ACC_FRAC
_SF = 2.0**coefficients.FORCE_FRAC
_INV_I = 1.0 / 2.0**coefficients.CUR_FRAC

#: a SENSOR field the codec clipped, as the reading's bit (mrseat.models.sensors.CLIP_BITS)
_FIELD_BITS = {"SENSOR.X_rel": 1, "SENSOR.V_rel": 2, "SENSOR.A_seat": 4, "SENSOR.A_floor": 8}


def _q(x: float, s: float) -> int:
    v = int(round(x * s))
    return -(2**31) if v < -(2**31) else 2**31 - 1 if v > 2**31 - 1 else v


def sky_settings(p: dict, seat) -> dict:
    """The adaptive skyhook's settings for :func:`mrseat.fw.coefficients.sky_coeffs` from the float law's parameters
    ``p`` (sky-adapt's) on ``seat``: the gain sets per band, the adaptation, and the mass scale as an affine
    function of the weight setting (the suspended mass over that at ``mass_ref``; none with mass_ref 0)."""
    a = Adaptation.of(p)
    sets = sky_adapt_gains(p)
    w0, w1 = 1.0, 0.0
    if a.mass_ref > 0:
        m_ref = seat.suspended_mass(a.mass_ref)
        fixed = seat.suspended_mass(0.0)  # frame and cushion: the person's share grows with the weight
        w0, w1 = fixed / m_ref, (seat.suspended_mass() - fixed) / seat.person_mass / m_ref
    return {"gain_sets": sets, "sev_edges": a.sev_edges, "t_sev": a.t_sev, "x_stop": a.x_stop, "a_end": a.a_end,
            "g_end": a.g_end, "mass_scale": (w0, w1), "weight": round(seat.person_mass)}


class FirmwareController(Controller):
    """A firmware chain by name (:data:`FW_NAMES`); ``params`` are the twinned float law's parameters
    (the comfort laws), ``supervisor`` overrides of :data:`mrseat.fw.coefficients.SUPERVISOR_DEFAULTS`."""

    def __init__(self, name: str, params: dict | None = None, **supervisor):
        if name not in FW_NAMES:
            raise InputError(f"unknown firmware controller {name!r}")
        self.name = name
        self.fw_name = name
        self.law, self.preset, self.inverse = FW_NAMES[name]
        self.params = dict(params or {})
        self.supervisor = supervisor

    def law_params(self) -> dict:
        """The parameters of the float law a comfort firmware law twins (defaults: its shipped preset)."""
        from . import law_parameters  # inside: mrseat.controllers imports this module (a cycle at import time)

        p = {k: v for k, v in law_parameters(FW_TWINS[self.fw_name]).items()
             if k not in ("sensing", "inverse", "preset")}
        p.update(self.params)
        return p

    def supervision(self, ctx: ControlContext) -> dict:
        """The supervisor settings: the context's input limits (a reading at its end of scale is implausible),
        then what this controller was given (:data:`mrseat.fw.coefficients.SUPERVISOR_DEFAULTS` for the rest)."""
        return {**(ctx.input_limits or {}), **self.supervisor}

    def config(self, ctx: ControlContext) -> dict:
        """The C controller's configuration (:func:`mrseat.fw.coefficients.controller_config`) for this law and preset on
        the context's damper, seat and period.
        """
        sup = self.supervision(ctx)
        if self.fw_name not in FW_TWINS:
            adrc = ADRC_PRESETS[self.preset] if self.law == "adrc" else None
            return coefficients.controller_config(self.law, ctx.damper, ctx.dt, adrc=adrc, inverse=self.inverse,
                                                **sup)
        p = self.law_params()
        extra = {"f_corner": p["f_corner"], "lag_comp": bool(p["lag_comp"]), "play": float(p["play"]),
                 "idle": bool(p.get("idle", False)), "seat": ctx.seat}
        twin = FW_TWINS[self.fw_name]
        if twin == "sky-adapt":
            return coefficients.controller_config("sky", ctx.damper, ctx.dt, inverse=self.inverse,
                                                sky=sky_settings(p, ctx.seat), **extra, **sup)
        if any(p.get(k, v) != v for k, v in ADAPT_DEFAULTS.items()):
            raise InputError(f"{self.fw_name}: the comfort law in C does not adapt (severity bands, end zone, mass): "
                             "fw-sky-adapt does")
        if twin == "adrc-sky":
            adrc = {"b0": p["b0"], "w0": p["w0"], "c_ref": p["c_ref"], "gamma": p["gamma"]}
            return coefficients.controller_config("adrc", ctx.damper, ctx.dt, adrc=adrc, inverse=self.inverse,
                                                **extra, **sup)
        if twin == "lqg":
            gains = lqg_gains(ctx.seat, p["r"], p["q_travel"], p["floor_hz"], p["floor_zeta"])
        elif twin == "skyhook-lc":
            gains = skyhook_gains(p["c_sky"])
        else:
            gains = skyhook_gains(p["c_sky"], p["c_gnd"], p["a"])
        return coefficients.controller_config("comfort", ctx.damper, ctx.dt, comfort=gains, inverse=self.inverse,
                                            **extra, **sup)

    def reset(self, ctx: ControlContext) -> None:
        self._cfg = self.config(ctx)
        self._dt = ctx.dt
        self.frames = ctx.frames
        self._k = 0
        if self.frames:
            self._ecu = self.ecu()
            self._driver = DamperDriver()
            self._mon_every = monitor_every(1.0 / ctx.dt)
            self._mon_pending = None
            self._ctr = {"SENSOR": 0, "FORCE": 0}
            self._weight = round(ctx.seat.person_mass)  # the weight adjustment set for the operator [kg]
            #: signals the frames clipped: {"FRAME.Signal": count}
            self.clipped: dict[str, int] = {}
        else:
            self.fw = FwController(self._cfg)
            self._step = self.fw.step

    def ecu(self, status_every: int | None = None):
        """A C ECU (:class:`mrseat.fw.binding.Ecu`) running this chain (after :meth:`reset`), with the E2E
        defaults and a STATUS frame every ``status_every`` periods (default: 10 Hz)."""

        ecfg = coefficients.ecu_config(self._dt)
        if status_every is not None:
            ecfg["status_every"] = max(1, int(status_every))
        return Ecu(self._cfg, ecfg)

    def step(self, s) -> Command:
        if self.frames:
            return self.step_frames(frame_values(s, self._weight))
        cur, f_dem, f_des, faults, _ = self._step(_q(s.x_rel, _SP), _q(s.v_rel, _SV), _q(s.a_seat, _SA),
                                                  _q(s.a_floor, _SA), _q(s.force, _SF))
        return Command(cur * _INV_I, demand=f_dem / _SF, desired=f_des / _SF, faults=faults)

    def compiled_form(self):
        """The compiled form after :meth:`reset` (:mod:`mrseat.kernel.laws`): this C controller itself, stepped
        through its flat entry point; over frames the C ECU and damper driver this reset made, stepped by the
        frames twin (:class:`mrseat.actuator.driver.FramesTwin`: :meth:`step_frames` in C), which leaves the
        clipped-signal counts here and the driver's state in the driver after the run."""
        # inside: mrseat.kernel imports numba, which the reference path never needs
        from ..kernel import laws

        if self.frames:
            twin = FramesTwin(self._driver, self._ecu, self._mon_every, self._weight)
            f = laws.CompiledForm(laws.K_FRAMES, twin.memory(), twin.step_address())
            f.keep = twin
            f.law(twin.weight, _SF)
            f.after = lambda: self._after_twin(twin)
            return f
        f = laws.CompiledForm(laws.K_FIRMWARE, self.fw.memory())
        f.keep = self.fw
        f.law(_SP, _SV, _SA, _SF, _INV_I)
        return f

    def _after_twin(self, twin: FramesTwin) -> None:
        """After a compiled run over frames: what :meth:`step_frames` would have left behind."""
        for key, k in twin.clipped.items():
            self.clipped[key] = self.clipped.get(key, 0) + k
        d = self._driver
        d.last_valid, d.missing, d.applied_safe = twin.driver_state()
        for name, k in twin.outcomes.items():
            d.outcomes[name] = d.outcomes.get(name, 0) + k
        self._k += twin.periods
        o = self._ecu.out
        self.last_status = (o.faults, o.state)

    def step_frames(self, values: dict) -> Command:
        """One period as the HIL's ECU sees it: the FORCE frame sent after the previous period's CURRENT
        (when it was due), this period's SENSOR frame, the ECU's period; the command is what the damper
        driver makes of the CURRENT frame (:class:`mrseat.actuator.driver.DamperDriver`)."""

        if self._mon_pending is not None:
            self._ecu.rx(fr.message("FORCE").frame_id, self._mon_pending)
            self._mon_pending = None
        now: dict[str, int] = {}
        data, self._ctr["SENSOR"] = fr.encode("SENSOR", values, self._ctr["SENSOR"], now)
        clip = 0
        for key, k in now.items():
            self.clipped[key] = self.clipped.get(key, 0) + k
            clip |= _FIELD_BITS.get(key, 0)
        self._ecu.rx(fr.message("SENSOR").frame_id, data)
        current, _ = self._ecu.period()
        if self._k % self._mon_every == 0:
            self._mon_pending, self._ctr["FORCE"] = fr.encode("FORCE", values, self._ctr["FORCE"])
        self._k += 1
        o = self._ecu.out
        self.last_status = (o.faults, o.state)
        self._driver.take(fr.message("CURRENT").frame_id, current)
        return Command(self._driver.period(), demand=o.f_demand / _SF, desired=o.f_desired / _SF, faults=o.faults,
                       clipped=clip)

    def describe(self):
        d = {"firmware": True, "law": self.law, "preset": self.preset, "inverse": self.inverse,
             "supervisor": self.supervisor}
        if getattr(self, "frames", False):
            d["frames_clipped"] = dict(self.clipped)
        if self.fw_name in FW_TWINS:
            d["params"] = self.law_params()
        return d
