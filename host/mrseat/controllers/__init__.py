"""Reference controllers (float, Python) behind one interface.

Names accepted by :func:`make` (and ``mrseat simulate --controllers``):

=====================  ===========================================================
``passive``            constant 0 A (the damper's off state)
``passive-<I>``        constant current I [A], e.g. ``passive-0.5``
``passive-max``        constant I_max
``passive-best``       the constant current with the lowest operator a_w, found by
                       a sweep (resolved by :mod:`mrseat.simulate`)
``pid``                PID, Table 3 gains, on the estimated absolute seat displacement
``adrc``               linear ADRC, Table 3 preset (b0 125, w0 8.5, wc 42.5)
``adrc-tuned``         linear ADRC, this project's tuned preset
``skyhook``            clipped continuous skyhook, c_sky 2000 N s/m
``groundhook``         clipped groundhook, c_gnd 2000 N s/m
``hybrid``             50/50 skyhook-groundhook
``onoff-skyhook``      on-off skyhook (0 or I_max)
``active-skyhook``     ideal active skyhook, no force limits (the physical bound)
``fw-adrc``            the C firmware chain (fixed point), ADRC tuned preset
``fw-adrc-table3``     the C firmware chain, ADRC Table 3 preset
``fw-pid``             the C firmware chain, PID Table 3
``fw-passive``         the C firmware chain at a constant 0 A (supervisor and limits only)
``fw-adrc-anfis``      the paper's full chain in C: ADRC (tuned) -> limiter -> compiled ANFIS
``fw-adrc-table3-anfis`` the same with the Table 3 ADRC
=====================  ===========================================================

The semi-active chains (pid, adrc, adrc-tuned, skyhook, groundhook, hybrid) use
the analytic inverse; append ``-perfect`` for the perfect inverse (the damper
makes exactly the limited force), e.g. ``adrc-perfect``, or ``-anfis`` for the
shipped ANFIS model (float), e.g. ``adrc-tuned-anfis``.
"""
from __future__ import annotations

from .base import Command, ControlContext, Controller
from .chain import ActiveSkyhook, OnOffSkyhook, Passive, SemiActiveChain
from .laws import ADRC_PRESETS, ADRCLaw, GroundhookLaw, PIDLaw, SkyhookLaw

__all__ = ["Command", "ControlContext", "Controller", "make", "names", "UnknownControllerError"]


class UnknownControllerError(ValueError):
    pass


def _laws(sensing: str):
    return {
        "pid": lambda: PIDLaw(sensing=sensing),
        "adrc": lambda: ADRCLaw(**ADRC_PRESETS["table3"], sensing=sensing),
        "adrc-tuned": lambda: ADRCLaw(**ADRC_PRESETS["tuned"], sensing=sensing),
        "skyhook": lambda: SkyhookLaw(sensing=sensing),
        "groundhook": lambda: GroundhookLaw(a=0.0, sensing=sensing),
        "hybrid": lambda: GroundhookLaw(a=0.5, sensing=sensing),
    }


CHAIN_NAMES = tuple(_laws("measured"))
OTHER_NAMES = ("passive", "passive-max", "passive-best", "onoff-skyhook", "active-skyhook")
FW_CONTROLLERS = ("fw-adrc", "fw-adrc-table3", "fw-pid", "fw-passive", "fw-adrc-anfis", "fw-adrc-table3-anfis")


def names() -> list[str]:
    """The fixed controller names (``passive-<I>`` is accepted besides)."""
    return list(OTHER_NAMES[:2]) + ["passive-<I>", OTHER_NAMES[2]] + [
        n for c in CHAIN_NAMES for n in (c, c + "-perfect", c + "-anfis")] + list(OTHER_NAMES[3:]) + list(FW_CONTROLLERS)


def make(name: str, sensing: str = "measured", current_max: float = 1.5) -> Controller:
    """Build a controller by name (see the module docstring)."""
    if name == "passive":
        return Passive(0.0, name="passive")
    if name == "passive-max":
        return Passive(current_max, name="passive-max")
    if name.startswith("passive-") and name != "passive-best":
        try:
            i = float(name[len("passive-"):].rstrip("A"))
        except ValueError:
            raise UnknownControllerError(f"unknown controller {name!r}") from None
        if not 0.0 <= i <= current_max:
            raise UnknownControllerError(f"{name}: current must be in [0, {current_max:g}] A")
        return Passive(i, name=name)
    if name in FW_CONTROLLERS:
        from .firmware import FirmwareController

        return FirmwareController(name)
    if name == "onoff-skyhook":
        return OnOffSkyhook(sensing=sensing)
    if name == "active-skyhook":
        return ActiveSkyhook(sensing=sensing)
    laws = _laws(sensing)
    base, inverse = name, "analytic"
    for suffix in ("-perfect", "-analytic", "-anfis"):
        if name.endswith(suffix):
            base, inverse = name[: -len(suffix)], suffix[1:]
    if base in laws:
        return SemiActiveChain(name, laws[base](), inverse=inverse)
    raise UnknownControllerError(
        f"unknown controller {name!r}; known: {', '.join(names())}")
