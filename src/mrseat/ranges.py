"""The ranges of a scenario's numeric fields, one table for every way a value arrives.

A value given on the command line (``mrseat simulate --seeds``), in a study file (``seeds = 3`` under
``[scenario]``), in a JSON scenario (results.json, a HIL run's) or from Python is held to the same range:
:class:`mrseat.scenario.Scenario` checks it in ``validate()`` and the command line builds its option types from
it, so a study file cannot run what the command line refuses (``seeds = 1000000000``).

Each entry: ``(low, high, unit, whole)``; ``whole`` marks a count (an integer). The ranges are what a run can
mean, not what a machine can afford: 1000 seeds of 10 hours is refused, 3 seeds of 60 s is the default.
No numerical code here: the command line imports it before anything heavy.
"""
from __future__ import annotations

import math

#: field -> (low, high, unit, whole number)
SCENARIO_RANGES: dict[str, tuple[float, float, str, bool]] = {
    "speed": (0.1, 50.0, "m/s", False),
    "duration": (0.1, 36000.0, "s", False),
    "fs": (400.0, 100e3, "Hz", False),  # 400 Hz: ISO 2631-1's Wk weighting needs it
    "road_fs": (100.0, 1e6, "Hz", False),
    "mass": (20.0, 200.0, "kg", False),
    "seeds": (1, 1000, "", True),
    "seed": (0, 2**31 - 1, "", True),
    "delay": (0.0, 1.0, "s", False),
    "tau": (0.0, 1.0, "s", False),
    "spring_rate": (1.0, 1e7, "N/m", False),
    "viscous_damper": (0.0, 1e6, "N s/m", False),
    "settle": (0.0, 3600.0, "s", False),
}

_NAMES = {"fs": "sample rate", "road_fs": "road sample rate", "mass": "operator mass", "tau": "driver time constant",
          "spring_rate": "spring rate", "viscous_damper": "viscous damper", "settle": "settle time"}


def out_of_range(field: str, value) -> str | None:
    """Why ``value`` is not a valid ``field`` (one line), or None when it is. None values are not checked."""
    if value is None:
        return None
    lo, hi, unit, whole = SCENARIO_RANGES[field]
    name = _NAMES.get(field, field)
    u = f" {unit}" if unit else ""
    if whole:
        if isinstance(value, bool) or not isinstance(value, int):
            return f"{name} must be a whole number, got {value!r}"
        if not lo <= value <= hi:
            return f"{name} must be in {lo}..{hi}, got {value}"
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return f"{name} must be a finite number{u and ' [' + unit + ']'}, got {value!r}"
    if not lo <= value <= hi:
        return f"{name} must be in [{lo:g}, {hi:g}]{u}, got {value:g}"
    return None
