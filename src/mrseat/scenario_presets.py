"""The scenario presets and the words a scenario's fields take: plain data, no numerical code, so that the
command line reads them (``mrseat simulate --help``, an option error) without loading the models.

:mod:`mrseat.scenario` builds and checks a scenario from these; a preset's fields are what
:class:`mrseat.scenario.Scenario` takes (units there: speed [m/s], tau [s], ...).
"""
from __future__ import annotations

#: the sensor parts a scenario can make ideal (mrseat.models.sensors: accelerometers, deflection, relative velocity)
IDEAL_PARTS = ("accel", "deflection", "velocity")
INPUT_KINDS = ("tractor", "iso8608", "iso5007", "csv", "sweep", "bump")
#: what ``ideal`` may name: sensor parts, all sensors, the driver lag, the end stops, or all of them
IDEAL_CHOICES = IDEAL_PARTS + ("sensors", "lag", "stops", "all")
DRIVER_TAU = 0.010  # s, the realistic presets' current-driver lag (mrseat.scenario's docstring)

#: the realistic presets: the MR seat as designed (mrseat/data/seat_mr.json, damper_mr.json: issue 26) with the
#: seated person as measured, the 10 ms driver, real sensors, end stops
_REALISTIC = {"tau": DRIVER_TAU, "end_stops": True, "ideal": (), "seat": "mr", "damper": "mr", "person": "seated"}
PRESETS: dict[str, dict] = {
    "tractor": {"input": "tractor", "tractor": "medium", "road": "D", "speed": 3.0, **_REALISTIC},
    "tractor-light": {"input": "tractor", "tractor": "light", "road": "D", "speed": 3.0, **_REALISTIC},
    "tractor-heavy": {"input": "tractor", "tractor": "heavy", "road": "D", "speed": 3.0, **_REALISTIC},
    "iso5007-1": {"input": "iso5007", "floor_class": 1, **_REALISTIC},
    "iso5007-2": {"input": "iso5007", "floor_class": 2, **_REALISTIC},
    "iso5007-3": {"input": "iso5007", "floor_class": 3, **_REALISTIC},
    "paper": {"input": "iso8608", "road": "C", "speed": 10.0, "tau": None, "end_stops": False, "ideal": ("all",)},
}
PRESET_NOTES = {
    "paper": "base input: an ISO 8608 road profile fed straight to the seat base (the paper's Sect. 5), not a "
             "cab floor: its base velocity is white noise up to the road's sample rate (DOMAIN.md section 8)",
}
