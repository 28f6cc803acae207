"""Reference controllers (float, Python) behind one interface, and the names that build them.

Names accepted by :func:`make` (and ``mrseat simulate --controllers``):

{names}

The comfort laws' defaults are their shipped, tuned presets (``mrseat/data/law_<name>.json``,
format ``mrseat-law/1``, written by ``mrseat tune``); ``preset = FILE`` in a controller's
parameters takes another.

The semi-active chains (pid, adrc, adrc-tuned, skyhook, groundhook, hybrid) use
the analytic inverse; append ``-exact`` for the exact inverse (the true
state's current, no driver lag, the damper's own physics over the period),
e.g. ``skyhook-exact``, or ``-anfis`` for the shipped ANFIS model (float).

Parameters: a :class:`ControllerSpec` names a controller, the law it is built
from (any name above) and parameters that override the law's, e.g.
``ControllerSpec("sky8k", "skyhook", {"c_sky": 8000})``; a study file's
``[controllers.sky8k]`` table and ``mrseat simulate --param sky8k.c_sky=8000``
make one. :func:`law_parameters` lists what each law takes.
"""
from __future__ import annotations

import inspect
import math
from dataclasses import dataclass, field

from .. import presets
from ..errors import InputError
from .base import Command, ControlContext, Controller
from .c_chain import FW_TWINS, FirmwareController
from .chain import ActiveSkyhook, OnOffSkyhook, Passive, SemiActiveChain
from .comfort import ADAPT_DEFAULTS, DEFAULT_PLAY, Adaptation, ComfortLaw, lqg_law, sky_adapt_gains, skyhook_gains
from .glossary import table as _names_table
from .inverse import INVERSES
from .laws import ADRC_PRESETS, ADRCLaw, GroundhookLaw, PIDLaw, SkyhookLaw
from .optimal import ClippedOptimal

if __doc__:  # (none under python -OO) one line a name, written once: controllers.glossary
    __doc__ = __doc__.replace("{names}", _names_table())

__all__ = ["SHIPPED", "Command", "ControlContext", "Controller", "ControllerSpec", "make", "build", "names",
           "law_parameters", "UnknownControllerError"]


class UnknownControllerError(InputError):
    """A controller name or parameter that does not exist."""


_LAWS = {
    "pid": (PIDLaw, {}),
    "adrc": (ADRCLaw, ADRC_PRESETS["table3"]),
    "adrc-tuned": (ADRCLaw, ADRC_PRESETS["tuned"]),
    "skyhook": (SkyhookLaw, {}),
    "groundhook": (GroundhookLaw, {"a": 0.0}),
    "hybrid": (GroundhookLaw, {"a": 0.5}),
}
LAW_FORMAT = "mrseat-law/1"
#: the comfort laws: their parameters (with the defaults used when no preset file gives them) and builders
def _bands(p: dict, names: tuple[str, ...]) -> list:
    """The values of the severity bands above the first, one per edge in use (0: the first band's)."""
    n = len(Adaptation.of(p).sev_edges)
    return [tuple(float(p[f"{k}_{j}"]) or float(p[k]) for k in names) for j in range(2, 2 + n)]


_COMFORT = {
    "lqg": ({"r": 1e-6, "q_travel": 100.0, "floor_hz": 0.0, "floor_zeta": 0.3, "f_corner": 0.2, "r_2": 0.0,
             "q_travel_2": 0.0, "r_3": 0.0, "q_travel_3": 0.0, "r_4": 0.0, "q_travel_4": 0.0, **ADAPT_DEFAULTS},
            lambda p, sensing: lqg_law(p["r"], p["q_travel"], p["floor_hz"], p["floor_zeta"], p["f_corner"], sensing,
                                       bands=_bands(p, ("r", "q_travel")), adapt=Adaptation.of(p))),
    "skyhook-lc": ({"c_sky": 2000.0, "f_corner": 0.2, "c_sky_2": 0.0, "c_sky_3": 0.0, "c_sky_4": 0.0, **ADAPT_DEFAULTS},
                   lambda p, sensing: ComfortLaw([skyhook_gains(p["c_sky"])] + [skyhook_gains(c) for (c,) in
                                                                                  _bands(p, ("c_sky",))],
                                                 p["f_corner"], sensing, Adaptation.of(p), c_sky=p["c_sky"])),
    # the adaptive skyhook (the shipped law's float twin, fw-sky-adapt): skyhook gains per severity band, an end
    # zone, gains that follow the operator's mass (controllers.comfort.Adaptation); its chain has the idle rule
    # (controllers.chain) unless told otherwise
    "sky-adapt": ({"c_sky": 300.0, "c_rel": 0.0, "f_corner": 0.2, "c_sky_2": 0.0, "c_sky_3": 0.0, "c_sky_4": 0.0,
                   "c_rel_2": -1.0, "c_rel_3": -1.0, "c_rel_4": -1.0, **ADAPT_DEFAULTS, "mass_ref": 80.0,
                   "idle": True},
                  lambda p, sensing: ComfortLaw(sky_adapt_gains(p), p["f_corner"], sensing, Adaptation.of(p),
                                                c_sky=p["c_sky"], c_rel=p["c_rel"])),
    "hybrid-lc": ({"c_sky": 2000.0, "c_gnd": 500.0, "a": 0.8, "f_corner": 0.2, **ADAPT_DEFAULTS},
                  lambda p, sensing: ComfortLaw(skyhook_gains(p["c_sky"], p["c_gnd"], p["a"]), p["f_corner"], sensing,
                                                Adaptation.of(p), c_sky=p["c_sky"], c_gnd=p["c_gnd"], a=p["a"])),
    "adrc-sky": ({"b0": 100.0, "w0": 400.0, "c_ref": 2000.0, "gamma": 0.0, "f_corner": 0.2},
                 lambda p, sensing: ADRCLaw(b0=p["b0"], w0=p["w0"], c_ref=p["c_ref"], gamma=p["gamma"],
                                            f_corner=p["f_corner"], sensing=sensing)),
}
_CHAIN_OPTIONS = {"lag_comp": True, "play": DEFAULT_PLAY, "idle": False}
CHAIN_NAMES = tuple(_LAWS) + tuple(_COMFORT)


def law_preset(name_or_path: str) -> dict:
    """A law preset file's parameters (shipped name ``law_<name>.json`` or a path), as plain values, with
    its ``law``; the format is ``mrseat-law/1``."""
    data = presets.load("law", name_or_path, LAW_FORMAT)
    origin = str(name_or_path)
    law = data.get("law")
    if law not in _COMFORT:
        raise presets.PresetError(f"{origin}: law {law!r} is not one of {', '.join(_COMFORT)}")
    section = data.get("parameters", {})
    if not isinstance(section, dict):
        raise presets.PresetError(f"{origin}: parameters must be an object")
    params = {k: presets.value(section, k, origin) for k in section}
    for k, v in params.items():
        why = "a preset does not name another preset" if k == "preset" else _bad_value(k, v)
        if why:
            raise presets.PresetError(f"{origin}: {why}")
    return {"law": law, "params": params, "source": data.get("tuned", {})}


def _comfort_defaults(base: str) -> dict:
    d = dict(_CHAIN_OPTIONS)
    d.update(_COMFORT[base][0])  # a law's own default chain options first (sky-adapt: the idle rule)
    try:
        d.update(law_preset(base)["params"])
    except presets.PresetError:
        pass  # no shipped preset: the built-in defaults
    return d
INVERSE_SUFFIXES = ("exact", "anfis-loop", "anfis", "analytic")
OTHER_NAMES = ("passive", "passive-max", "passive-best", "passive-ref", "onoff-skyhook", "active-skyhook", "clipped-lqr",
               "active-lqr", "preview-limit")
#: the preview limit's settings (mrseat.preview): the current's knots [s], the window [s], the part of it applied
#: before the next [s], the optimiser's iterations per window
PREVIEW_DEFAULTS = {"knot": 0.02, "horizon": 1.5, "stride": 0.5, "max_iter": 40}
#: the shipped firmware chain: the ECU image's configuration (src/mrseat/gen/config.py), the HIL's and the demo's
#: default
SHIPPED = "fw-sky-adapt"
#: the names that changed (issue 26), refused with the new one
RENAMED = {"bound": "clipped-lqr", "bound-active": "active-lqr"}
FW_CONTROLLERS = ("fw-adrc", "fw-adrc-table3", "fw-pid", "fw-passive", "fw-adrc-anfis", "fw-adrc-table3-anfis",
                  "fw-lqg", "fw-skyhook", "fw-hybrid", "fw-adrc-sky", "fw-lqg-anfis", "fw-sky-adapt")
_LQR_DEFAULTS = {"r": 1e-6, "q_travel": 100.0, "floor_hz": 0.0, "floor_zeta": 0.3, "weighting": "wk"}
#: parameters that take a word, with their choices
_WORD_PARAMS = {"sensing": ("measured", "ideal"), "inverse": tuple(INVERSES), "weighting": ("wk", "none")}


@dataclass
class ControllerSpec:
    """A named controller: the law it is built from and the parameters that differ from the law's.

    Attributes
    ----------
    name : str
        the row's name in reports
    law : str
        a controller name (:func:`names`), e.g. ``skyhook`` or ``skyhook-exact``
    params : dict
        parameter overrides (:func:`law_parameters`), plus ``inverse`` and ``sensing``
        for the semi-active chains and ``current`` for ``passive``
    """

    name: str
    law: str = ""
    params: dict = field(default_factory=dict)

    def __post_init__(self):
        if not self.law:
            self.law = self.name


def names() -> list[str]:
    """The fixed controller names (``passive-<I>`` is accepted besides)."""
    return list(OTHER_NAMES[:2]) + ["passive-<I>", *OTHER_NAMES[2:4]] + [
        n for c in CHAIN_NAMES for n in (c, c + "-exact", c + "-anfis")] + list(OTHER_NAMES[4:]) + list(FW_CONTROLLERS)


def _split_inverse(law: str) -> tuple[str, str | None]:
    for suffix in INVERSE_SUFFIXES:
        if law.endswith("-" + suffix) and law[: -len(suffix) - 1] in CHAIN_NAMES:
            return law[: -len(suffix) - 1], suffix
    return law, None


def law_parameters(law: str) -> dict[str, object]:
    """The parameters ``law`` accepts, with their defaults."""
    base, _ = _split_inverse(law)
    if base == "preview-limit":
        return dict(PREVIEW_DEFAULTS)
    if base in FW_TWINS:
        return {k: v for k, v in _comfort_defaults(FW_TWINS[base]).items()} | {"preset": ""}
    if base in _COMFORT:
        return {**_comfort_defaults(base), "sensing": "measured", "inverse": "analytic", "preset": ""}
    if base in _LAWS:
        cls, preset = _LAWS[base]
        d = {k: v.default for k, v in inspect.signature(cls.__init__).parameters.items()
             if k not in ("self", "kw", "sensing") and v.kind is v.POSITIONAL_OR_KEYWORD}
        d.update({k: v for k, v in preset.items()})
        d.update({"f_corner": 0.2, "sensing": "measured", "inverse": "analytic"})
        return d
    if base in ("passive",) or base.startswith("passive-"):
        return {"current": 0.0}
    if base == "onoff-skyhook":
        return {"f_corner": 0.2, "sensing": "measured"}
    if base == "active-skyhook":
        return {"c_sky": 2000.0, "f_corner": 0.2, "sensing": "measured"}
    if base in ("clipped-lqr", "active-lqr"):
        return dict(_LQR_DEFAULTS)
    return {}


def _check_params(spec: ControllerSpec) -> None:
    allowed = law_parameters(spec.law)
    for k, v in spec.params.items():
        if k not in allowed:
            known = ", ".join(sorted(allowed)) or "none"
            raise UnknownControllerError(f"controller {spec.name!r} ({spec.law}): unknown parameter {k!r}; "
                                         f"it takes: {known}")
        if k == "preset":
            if not isinstance(v, str) or not v:
                raise UnknownControllerError(f"controller {spec.name!r}: preset must be a law preset file")
        else:
            why = _bad_value(k, v)
            if why:
                raise UnknownControllerError(f"controller {spec.name!r}: {why}")


def _bad_value(k: str, v) -> str | None:
    """Why ``v`` is not a value of law parameter ``k`` (one line), or None: the check a parameter passes whether
    it comes from ``--param``, a study file or a law preset file."""
    if k in ("lag_comp", "idle"):
        if not isinstance(v, (bool, int, float)) or v not in (0, 1):
            return f"{k} must be true or false, got {v!r}"
    elif k in _WORD_PARAMS:
        if v not in _WORD_PARAMS[k]:
            return f"{k} must be one of {', '.join(_WORD_PARAMS[k])}, got {v!r}"
    elif not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)):
        return f"parameter {k} must be a finite number, got {v!r}"
    elif not 0 <= v <= presets.LARGEST:  # every number a law takes is a gain, weight, time, frequency or size
        return f"parameter {k} must be in [0, {presets.LARGEST:g}], got {v:g}"
    return None


def build(spec: ControllerSpec, sensing: str = "measured", current_max: float = 1.5) -> Controller:
    """The controller a :class:`ControllerSpec` describes (``sensing`` is the scenario's default; ``current_max``
    [A] the damper's, for the passive rows)."""
    _check_params(spec)
    law, params = spec.law, dict(spec.params)
    name = spec.name
    if law in ("passive-best", "passive-ref", "preview-limit"):
        raise UnknownControllerError(f"{law} is resolved by the comparison (a tuning or an optimisation), not built "
                                     "directly")
    if law in RENAMED:
        raise UnknownControllerError(f"{law!r} is now {RENAMED[law]!r}: a tuned LQR is a good law, not a bound "
                                     "(preview-limit is the limit)")
    if law in ("passive", "passive-max") or law.startswith("passive-"):
        return _passive(law, params, name, current_max)
    if law in FW_CONTROLLERS:
        if params and law not in FW_TWINS:
            raise UnknownControllerError(f"controller {name!r}: {law} takes no parameters (the comfort laws "
                                         f"{', '.join(FW_TWINS)} do)")
        c = FirmwareController(law, _with_preset(params, FW_TWINS.get(law, law), name))
        c.name = name
        return c
    if law == "onoff-skyhook":
        return OnOffSkyhook(name=name, sensing=params.get("sensing", sensing), f_corner=params.get("f_corner", 0.2))
    if law == "active-skyhook":
        return ActiveSkyhook(c_sky=params.get("c_sky", 2000.0), name=name, sensing=params.get("sensing", sensing),
                             f_corner=params.get("f_corner", 0.2))
    if law in ("clipped-lqr", "active-lqr"):
        p = {**_LQR_DEFAULTS, **params}
        return ClippedOptimal(name=name, **p, clip=law == "clipped-lqr")
    base, inverse = _split_inverse(law)
    if base in _COMFORT:
        inverse = params.pop("inverse", inverse or "analytic")
        sensing_ = params.pop("sensing", sensing)
        p = {**_comfort_defaults(base), **_with_preset(params, base, name)}
        try:
            law_obj = _COMFORT[base][1](p, sensing_)
            return SemiActiveChain(name, law_obj, inverse=inverse, lag_comp=bool(p["lag_comp"]), play=float(p["play"]),
                                   idle=bool(p["idle"]))
        except ValueError as exc:
            raise UnknownControllerError(f"controller {name!r}: {exc}") from None
    if base in _LAWS:
        cls, preset = _LAWS[base]
        inverse = params.pop("inverse", inverse or "analytic")
        kw = {**preset, **params}
        kw.setdefault("sensing", sensing)
        return SemiActiveChain(name, cls(**kw), inverse=inverse)
    hint = " (the held-force '-perfect' inverse is now the physical '-exact')" if law.endswith("-perfect") else ""
    raise UnknownControllerError(f"unknown controller {law!r}{hint}; known: {', '.join(names())}")


def _passive(law: str, params: dict, name: str, current_max: float) -> Passive:
    """A passive row: ``passive`` (0 A), ``passive-max`` (``current_max`` [A]), ``passive-<I>A`` or a ``current``
    parameter [A], in [0, current_max]."""
    if "current" in params:
        i = float(params["current"])
    elif law == "passive":
        i = 0.0
    elif law == "passive-max":
        i = current_max
    else:
        try:
            i = float(law[len("passive-"):].rstrip("A"))
        except ValueError:
            raise UnknownControllerError(f"unknown controller {law!r}") from None
    if not 0.0 <= i <= current_max:
        raise UnknownControllerError(f"{name}: current must be in [0, {current_max:g}] A")
    return Passive(i, name=name)


def _with_preset(params: dict, law: str, name: str) -> dict:
    """``params`` with a ``preset`` (a law preset file or name, :func:`law_preset`) expanded under them: the
    preset's parameters first, the given ones over them; the preset must be one of ``law`` (controller
    ``name``'s)."""
    params = dict(params)
    file = params.pop("preset", None)
    if not file:
        return params
    try:
        lp = law_preset(file)
    except presets.PresetError as exc:
        raise UnknownControllerError(f"controller {name!r}: {exc}") from None
    if lp["law"] != law:
        raise UnknownControllerError(f"controller {name!r}: the preset is for {lp['law']}, not {law}")
    return {**lp["params"], **params}


def make(name: str, sensing: str = "measured", current_max: float = 1.5, **params) -> Controller:
    """Build a controller by name (see the module docstring), with optional parameter overrides."""
    return build(ControllerSpec(name, name, params), sensing=sensing, current_max=current_max)
