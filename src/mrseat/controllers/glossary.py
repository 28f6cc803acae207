"""What each controller name is: one line per name, for the package's docstring, the reports' row legends and
the demo's report (every row a report shows is defined there).

:func:`describe` also answers for the names made by a rule: ``passive-<I>``, a chain with ``-exact`` or
``-anfis``, a firmware law ``fw-<law>`` that twins a float law (:data:`mrseat.controllers.c_chain.FW_TWINS`).
"""
from __future__ import annotations

import re

from .c_chain import FW_TWINS

#: name: what it is (reST inline markup allowed; one sentence or two)
GLOSSARY = {
    "passive": "constant 0 A (the damper's off state)",
    "passive-<I>": "constant current I [A], e.g. ``passive-0.5``",
    "passive-max": "constant I_max",
    "passive-best": "the best constant current that keeps the seat a suspension (resolved by :mod:`mrseat.simulate`: "
                    "a sweep on tuning seeds)",
    "passive-ref": "the seat a user would pick instead: the same seat with a linear spring and viscous damper, both "
                   "tuned per case (:mod:`mrseat.simulate`)",
    "pid": "PID, Table 3 gains, on the estimated absolute seat displacement",
    "adrc": "linear ADRC, Table 3 preset (b0 125, w0 8.5, wc 42.5)",
    "adrc-tuned": "linear ADRC, this project's tuned preset",
    "skyhook": "clipped continuous skyhook, c_sky 2000 N s/m",
    "groundhook": "clipped groundhook, c_gnd 2000 N s/m",
    "hybrid": "50/50 skyhook-groundhook",
    "onoff-skyhook": "on-off skyhook (0 or I_max)",
    "active-skyhook": "ideal active skyhook, no force limits",
    "clipped-lqr": "clipped-optimal LQR on Wk comfort, true state, exact inverse (:mod:`mrseat.controllers.optimal`; weights tuned per "
                   "case): a good law, not a bound (the old name ``bound``: carried to another seat, the shipped law "
                   "beat it)",
    "active-lqr": "the same LQR with an ideal force actuator (the old ``bound-active``)",
    "preview-limit": "the limit of a semi-active damper that knows the floor ahead: the current profile optimised over "
                     "windows of the floor (:mod:`mrseat.preview`; resolved by :mod:`mrseat.simulate`)",
    "fw-adrc": "the C firmware chain (fixed point), ADRC tuned preset",
    "fw-adrc-table3": "the C firmware chain, ADRC Table 3 preset",
    "fw-pid": "the C firmware chain, PID Table 3",
    "fw-passive": "the C firmware chain at a constant 0 A (supervisor and limits only)",
    "fw-adrc-anfis": "the paper's full chain in C: ADRC (tuned) -> limiter -> compiled ANFIS",
    "fw-adrc-table3-anfis": "the same with the Table 3 ADRC",
    "lqg": "the comfort LQG law (:mod:`mrseat.controllers.comfort`): LQR gains on the seat state rebuilt from x_rel, v_rel, the seat "
           "and floor accelerometers and the damper's model force; driver-lag inverse and deflection play",
    "skyhook-lc": "skyhook with the driver-lag inverse and the deflection play",
    "hybrid-lc": "skyhook/groundhook hybrid with the driver-lag inverse and the deflection play",
    "adrc-sky": "ADRC with a comfort target: the extended state observer's velocity driven toward a skyhook reference, "
                "with the driver-lag inverse and the deflection play",
    "sky-adapt": "the adaptive skyhook (the shipped law, float): skyhook gains per floor-severity band, an end zone "
                 "that keeps the seat off its stops, gains that follow the operator's mass; tuned preset "
                 "``law_sky-adapt.json``",
}
SUFFIXES = {"exact": "with the exact inverse (the true state's current, no driver lag)",
            "anfis": "with the shipped ANFIS inverse (float)"}


def describe(name: str) -> str:
    """What controller ``name`` is (plain text, one line); a name no rule knows says so."""
    if name in GLOSSARY:
        return _plain(GLOSSARY[name])
    if re.fullmatch(r"passive-\d+(\.\d*)?", name):
        return f"constant current {name[len('passive-'):]} A"
    if name in FW_TWINS:
        return f"the C firmware (fixed point) of `{FW_TWINS[name]}`: {describe(FW_TWINS[name])}"
    for suffix, what in SUFFIXES.items():
        if name.endswith("-" + suffix) and name[:-len(suffix) - 1] in GLOSSARY:
            return f"`{name[:-len(suffix) - 1]}` {what}"
    return "a named controller of the study (its law and parameters in results.json)"


def _plain(text: str) -> str:
    """reST inline markup to plain text with code in backticks."""
    return re.sub(r":mod:`([^`]+)`", r"\1", text).replace("``", "`")


def table() -> str:
    """The names as a reST simple table (the package docstring's)."""
    w = max(len(n) for n in GLOSSARY) + 4
    rule = "=" * w + "  " + "=" * 59
    return "\n".join([rule, *(f"{'``' + n + '``':<{w}}  {d}" for n, d in GLOSSARY.items()), rule])
