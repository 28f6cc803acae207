"""What a simulated seat test is: the floor input, the seat, the damper, its driver and the sensors.

A :class:`Scenario` holds everything that defines one test and builds its
parts (excitation, seat, damper, sensor chain, controller context). It is
JSON-serialisable and written into every ``results.json``.

Named presets (:data:`PRESETS`, ``mrseat simulate --preset NAME``); explicit
options override a preset's values:

==================  ===========================================================
``tractor``         the default: a medium (5.5 t) unsuspended tractor on an
                    ISO 8608 class D track at 3 m/s (10.8 km/h, field work),
                    the floor under the seat from :mod:`mrseat.models.tractor`
                    (floor a_w about 1.6 m/s^2), 10 ms driver lag, real
                    sensors, end stops on
``tractor-light``   the same with the light (3 t) tractor
``tractor-heavy``   the same with the heavy (9 t) tractor
``iso5007-1/2/3``   the ISO 5007 test-bench floor of class 1, 2, 3, same
                    actuator and sensors
``paper``           the paper's Sect. 5 scenario exactly as it was run before
                    this module: ISO 8608 class C at 10 m/s fed straight to
                    the seat base (a road, not a floor: DOMAIN.md section 8),
                    no driver lag, ideal sensors, no end stops
==================  ===========================================================

Assumptions of the realistic presets, each stated where it is modelled:
the tractor (:mod:`mrseat.models.tractor`), the sensors (:mod:`mrseat.models.sensors`), and
the current driver: a first-order lag of **10 ms**, the middle of the 5-30 ms
DOMAIN.md section 8 gives for an MR coil and its driver (a seat damper's coil
of a few hundred mH on 5 ohm under a current-regulated PWM driver rises in a
few ms; the field in the steel and the fluid add eddy-current and rheological
lags of the same order).
"""
from __future__ import annotations

import functools
import json
import math
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path

from . import presets
from .can import frames as frames_codec
from .controllers import ControlContext
from .errors import InputError
from .models import floor_record, road
from .models.bouc_wen import BoucWenParams
from .models.person import PersonParams
from .models.seat import SeatParams
from .models.sensors import SensorChain, SensorParams
from .models.tractor import TractorParams, tractor_floor
from .ranges import SCENARIO_RANGES, out_of_range
from .scenario_presets import (DRIVER_TAU, IDEAL_CHOICES, IDEAL_PARTS, INPUT_KINDS,  # noqa: F401 (names of
                               PRESET_NOTES, PRESETS)  # this module since they were: tests and callers read them here)



class ScenarioError(InputError):
    """A scenario option is out of range."""


@dataclass
class Scenario:
    """Everything that defines a simulated test, JSON-serialisable.

    The field defaults are the ``tractor`` preset.

    Attributes
    ----------
    preset : str
        the preset this scenario started from (for the report)
    input : {"tractor", "iso8608", "iso5007", "csv", "sweep", "bump"}
        base excitation kind:
        a road through a tractor model, a road straight to the seat base (the paper's),
        an ISO 5007 floor, a measured floor record, a sine sweep, a bump
    road : str
        ISO 8608 class A-H (tractor and iso8608)
    speed : float
        vehicle speed [m/s] (tractor and iso8608)
    tractor : str
        tractor preset name or file (``light``, ``medium``, ``heavy``)
    floor_class : int
        ISO 5007 class 1-3
    floor_file : str or None
        measured floor record (input ``csv``, see :mod:`mrseat.models.floor_record`)
    duration : float or None
        [s]; None only with a floor record: its whole length
    fs : float
        control and sample rate [Hz]
    road_fs : float or None
        rate at which a synthetic input is generated [Hz] (None: fs)
    mass : float
        operator mass [kg]
    seeds : int
        number of seeds (0 .. seeds-1 added to ``seed``)
    seed : int
        first seed
    delay : float
        actuation delay [s]: the command computed at t_k acts from t_k + delay
        (whole periods and a fraction; the HIL's frame transmission time)
    sensing : {"measured", "ideal"}
        what the controllers estimate the absolute motion from
        (estimators.py); independent of the sensors' errors
    damper : str
        damper preset name or file
    seat : str
        seat preset name or file
    person : str
        the seated person: a person preset name or file (:mod:`mrseat.models.person`), or ``seat``: the seat preset's
        own body (the paper's Table 4 carries one; a seat as built carries none and needs a person)
    spring_rate : float or None
        the suspension spring [N/m] instead of the seat preset's (the weight adjustment keeps the seat at
        mid-ride whatever the rate)
    viscous_damper : float or None
        a linear viscous damper [N s/m] instead of the MR damper (a passive seat; ``passive-ref``)
    tau : float or None
        current-driver time constant [s] (None: the damper preset's)
    end_stops : bool
        the seat's bump stops act
    sensors : dict
        sensor parameters changed from the realistic defaults (:class:`SensorParams`)
    ideal : tuple of str
        what is made ideal: ``accel``, ``deflection``, ``velocity``,
        ``sensors`` (all three), ``lag`` (tau = 0), ``stops`` (no end stops), ``all``
    frames : bool
        quantise the firmware controllers' sensors and commands as the HIL's CAN frames do
    settle : float or None
        start-up time left out of the metrics [s]
        (None: min(1 s, duration / 4))
    """

    preset: str = "tractor"
    input: str = "tractor"
    road: str = "D"
    speed: float = 3.0
    tractor: str = "medium"
    floor_class: int = 1
    floor_file: str | None = None
    duration: float | None = 60.0
    fs: float = 2000.0
    road_fs: float | None = None
    mass: float = 80.0
    seeds: int = 1
    seed: int = 0
    delay: float = 0.0
    sensing: str = "measured"
    damper: str = "table2"
    seat: str = "table4"
    person: str = "seat"
    spring_rate: float | None = None
    viscous_damper: float | None = None
    tau: float | None = DRIVER_TAU
    end_stops: bool = True
    sensors: dict = field(default_factory=dict)
    ideal: tuple = ()
    frames: bool = False
    settle: float | None = None
    sweep: dict = field(default_factory=lambda: {"amplitude": 0.01, "f_start": 0.5, "f_end": 10.0})
    bump: dict = field(default_factory=lambda: {"height": 0.05, "length": 0.5, "speed": 2.0})

    # -- construction -------------------------------------------------------------
    @classmethod
    def from_preset(cls, name: str = "tractor", **overrides) -> "Scenario":
        """The preset ``name`` (:data:`PRESETS`) with ``overrides`` applied (not yet validated)."""
        if name not in PRESETS:
            raise ScenarioError(f"unknown scenario preset {name!r}; use one of {', '.join(PRESETS)}")
        known = {f.name for f in fields(cls)}
        bad = sorted(set(overrides) - known)
        if bad:
            raise ScenarioError(f"unknown scenario option {bad[0]!r}")
        return cls(**{"preset": name, **PRESETS[name], **overrides})

    @classmethod
    def paper(cls, **overrides) -> "Scenario":
        """The paper's Sect. 5 scenario (``from_preset("paper", ...)``)."""
        return cls.from_preset("paper", **overrides)

    def replace(self, **changes) -> "Scenario":
        """A copy with some fields changed (not yet validated)."""
        return replace(self, **changes)

    def validate(self) -> "Scenario":
        """Check every field; returns self. Raises :class:`ScenarioError` with one clear line."""
        self._validate_input()
        self._validate_run()
        for f in SCENARIO_RANGES:  # the ranges every source of a value is held to (mrseat.ranges)
            why = out_of_range(f, getattr(self, f))
            if why:
                raise ScenarioError(why)
        try:
            self.sensor_params()
            self.damper_params()
            self.seat_params()
            if self.input == "tractor":
                TractorParams.preset(self.tractor)
        except ValueError as exc:
            raise ScenarioError(str(exc)) from None
        dur = self.record_duration() if self.duration is None else self.duration
        if self.settle is not None and not (_finite(self.settle) and 0 <= self.settle < dur):
            raise ScenarioError(f"settle time must be in [0, duration), got {self.settle:g}")
        if dur * self.fs < 10:
            raise ScenarioError(f"duration {dur:g} s is shorter than 10 control periods")
        return self

    def _validate_input(self) -> None:
        """The floor input's fields (kind, road class and speed, ISO 5007 class, the record file, the duration)."""
        if self.input not in INPUT_KINDS:
            raise ScenarioError(f"unknown input {self.input!r}; use one of {', '.join(INPUT_KINDS)} or a .csv file")
        if str(self.road).upper() not in road.ISO8608_GD:
            raise ScenarioError(f"unknown road class {self.road!r}; use one of {', '.join(road.ISO8608_GD)}")
        self.road = str(self.road).upper()
        _positive("speed", self.speed)
        if self.floor_class not in road.ISO5007_CLASSES:
            raise ScenarioError(f"unknown ISO 5007 floor class {self.floor_class}; use 1, 2 or 3")
        if self.input == "csv":
            if not self.floor_file:
                raise ScenarioError("input csv needs a floor record file")
            if not Path(self.floor_file).is_file():
                raise ScenarioError(f"floor record not found: {self.floor_file}")
            try:
                self.record_duration()
            except floor_record.FloorRecordError as exc:
                raise ScenarioError(str(exc)) from None
        elif self.duration is None:
            raise ScenarioError("duration must be given")
        if self.duration is not None:
            _positive("duration", self.duration)

    def _validate_run(self) -> None:
        """The run's fields: sample rates, operator, seeds, delay, sensing, seat overrides, driver lag, ideal parts."""
        if not (_finite(self.fs) and self.fs >= 400):
            raise ScenarioError(f"sample rate must be at least 400 Hz (ISO 2631-1 Wk weighting), got {self.fs:g}")
        if self.fs > 100e3:
            raise ScenarioError(f"sample rate must be at most 100 kHz, got {self.fs:g}")
        if self.road_fs is not None:
            _positive("road sample rate", self.road_fs)
            if self.road_fs > 100e3:
                raise ScenarioError(f"road sample rate must be at most 100 kHz, got {self.road_fs:g}")
        _positive("operator mass", self.mass)
        if not isinstance(self.seeds, int) or self.seeds < 1:
            raise ScenarioError(f"seeds must be at least 1, got {self.seeds}")
        if not isinstance(self.seed, int) or self.seed < 0:
            raise ScenarioError(f"seed must be a whole number >= 0, got {self.seed}")
        if not (_finite(self.delay) and self.delay >= 0):
            raise ScenarioError(f"delay must be >= 0, got {self.delay:g}")
        if self.sensing not in ("measured", "ideal"):
            raise ScenarioError(f"sensing must be 'measured' or 'ideal', got {self.sensing!r}")
        if self.spring_rate is not None:
            _positive("spring rate", self.spring_rate)
        if self.viscous_damper is not None and not (_finite(self.viscous_damper) and self.viscous_damper >= 0):
            raise ScenarioError(f"viscous damper must be >= 0 N s/m, got {self.viscous_damper!r}")
        if self.tau is not None and not (_finite(self.tau) and 0 <= self.tau <= 1.0):
            raise ScenarioError(f"driver time constant must be in [0, 1] s, got {self.tau:g}")
        self.ideal = tuple(self.ideal)
        for part in self.ideal:
            if part not in IDEAL_CHOICES:
                raise ScenarioError(f"unknown ideal part {part!r}; use any of {', '.join(IDEAL_CHOICES)}")

    # -- derived ------------------------------------------------------------------
    @property
    def run_duration(self) -> float:
        """Simulated time per run [s] (a floor record's length when ``duration`` is None)."""
        return self.record_duration() if self.duration is None else float(self.duration)

    def periods(self, t_end: float) -> int:
        """The control periods of one run on an excitation that ends at ``t_end`` [s]: ``run_duration`` at ``fs``,
        never past the excitation's end (which rounding may put a hair early)."""
        return min(int(round(self.run_duration * self.fs)), int(math.floor(t_end * self.fs + 1e-6)))

    def record_duration(self) -> float:
        """Length of the floor record [s] (input ``csv``)."""
        st = Path(self.floor_file).stat()
        return _record_length(str(self.floor_file), st.st_mtime_ns, st.st_size)

    @property
    def settle_time(self) -> float:
        """Start-up time left out of the metrics [s]."""
        return min(1.0, 0.25 * self.run_duration) if self.settle is None else self.settle

    @property
    def delay_periods(self) -> int:
        """Whole control periods of the actuation delay."""
        return int(math.floor(self.delay * self.fs + 1e-9))

    @property
    def delay_fraction(self) -> float:
        """The rest of the delay beyond whole periods [s] (0 <= r < 1/fs)."""
        r = self.delay - self.delay_periods / self.fs
        return 0.0 if r < 1e-12 else r

    def is_ideal(self, part: str) -> bool:
        """Whether ``part`` (an :data:`IDEAL_CHOICES` item) is made ideal."""
        s = set(self.ideal)
        if "all" in s:
            return True
        if part in IDEAL_PARTS:
            return part in s or "sensors" in s
        return part in s

    def seed_list(self) -> list[int]:
        """The seeds of the reported runs: ``seed`` .. ``seed + seeds - 1``."""
        return [self.seed + k for k in range(self.seeds)]

    def tuning_seeds(self, count: int = 2) -> list[int]:
        """Seeds for tuning on this scenario (passive-best, the bound): disjoint from :meth:`seed_list`
        for any ``seeds`` below 1000, so nothing is reported on the seed it was tuned on."""
        return [self.seed + 1000 + k for k in range(count)]

    def notes(self) -> list[str]:
        """Lines the report prints about what this scenario is."""
        out = []
        if self.input == "iso8608":
            out.append(PRESET_NOTES["paper"])
        if self.input == "csv":
            out.append(f"base input: the measured floor record {self.floor_file}; every seed runs the same floor "
                       "(the seeds vary the sensor noise only)")
        if self.is_ideal("lag") or (self.tau in (None, 0.0) and self.damper_params().tau == 0.0):
            out.append("driver lag: none (ideal)")
        if self.sensor_params().is_ideal:
            out.append("sensors: ideal (the plant's exact values)")
        return out

    def to_dict(self) -> dict:
        """Every field, plus the derived values a report states (the effective rates, delay, settle time, driver
        lag, sensor parameters), JSON-serialisable.
        """
        d = asdict(self)
        d["ideal"] = list(self.ideal)
        d["road_fs_effective"] = self.road_fs or self.fs
        d["delay_periods"] = self.delay_periods
        d["delay_fraction"] = self.delay_fraction
        d["settle_time"] = self.settle_time
        d["run_duration"] = self.run_duration
        d["driver_tau_effective"] = self.damper_params().tau
        d["sensor_params"] = self.sensor_params().to_dict()
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "Scenario":
        """The inverse of :meth:`to_dict` (derived keys ignored)."""
        known = {f.name for f in fields(cls)}
        kw = {k: v for k, v in d.items() if k in known}
        if "ideal" in kw:
            kw["ideal"] = tuple(kw["ideal"])
        return cls(**kw)

    # -- building blocks -------------------------------------------------------------
    def damper_params(self) -> BoucWenParams:
        """The damper preset with the scenario's driver lag (0 when the lag is made ideal); with
        ``viscous_damper``, a linear viscous damper of that coefficient instead (the preset's current range and
        driver kept: at any current it gives c v)."""
        p = _preset("damper", self.damper)
        if self.viscous_damper is not None:
            c = float(self.viscous_damper)
            p = p.with_(c0_poly=(c / 1000.0, 0.0, 0.0), alpha_poly=(0.0, 0.0, 0.0), k0=0.0, x0=0.0,
                        name=f"viscous {c:g} N s/m")
        if self.is_ideal("lag"):
            return p.with_(tau=0.0)
        return p if self.tau is None else p.with_(tau=self.tau)

    def seat_params(self) -> SeatParams:
        """The seat preset with the person on it at the operator's mass [kg] (refused outside the seat's weight
        adjustment), its spring rate if one is given, with or without its end stops."""
        s = _preset("seat", self.seat)
        if self.person == "seat":
            if not s.person:
                raise ScenarioError(f"seat {self.seat!r} carries no person: give one (person = \"seated\")")
            if self.mass != s.person_mass:
                s = s.with_operator_mass(self.mass)
        else:
            s.check_operator(self.mass)
            pp = _preset("person", self.person)
            s = s.with_person(*pp.parts(self.mass), self.mass, pp.name)
        if self.spring_rate is not None:
            s = s.with_(ks=float(self.spring_rate))
        stops = self.end_stops and not self.is_ideal("stops")
        if stops != s.end_stops:
            s = s.with_(end_stops=stops)
        return s

    def sensor_params(self) -> SensorParams:
        """The realistic sensor defaults with the scenario's changes, the ideal parts made ideal."""
        p = SensorParams.from_dict(dict(self.sensors))
        for part in IDEAL_PARTS:
            if self.is_ideal(part):
                p = p.with_ideal(part)
        return p

    def sensor_chain(self, seed: int) -> SensorChain:
        """The sensors of the run with ``seed``."""
        return SensorChain(self.sensor_params(), self.fs, seed)

    def excitation_key(self) -> str:
        """What the excitation depends on, as text (a cache key: the seat, damper, sensors and controller do
        not change the floor)."""
        keys = ("input", "tractor", "road", "speed", "floor_class", "floor_file", "sweep", "bump", "road_fs", "fs")
        d = {k: getattr(self, k) for k in keys}
        d["duration"] = self.run_duration
        return json.dumps(d, sort_keys=True, default=str)

    def excitation(self, seed: int) -> road.Excitation:
        """The base (cab-floor) input of run ``seed``: displacement [m] at the input rate (:mod:`mrseat.models.road`)."""
        rfs = self.road_fs or self.fs
        dur = self.run_duration
        if self.input == "tractor":
            return tractor_floor(TractorParams.preset(self.tractor), self.road, self.speed, dur, rfs, seed=seed)
        if self.input == "iso8608":
            return road.iso8608(self.road, self.speed, dur, rfs, seed=seed)
        if self.input == "iso5007":
            return road.iso5007(self.floor_class, dur, rfs, seed=seed)
        if self.input == "csv":
            return floor_record.load(self.floor_file, rfs, self.duration)[0]
        if self.input == "sweep":
            sw = self.sweep
            return road.sine_sweep(sw["amplitude"], sw["f_start"], sw["f_end"], dur, rfs)
        b = self.bump
        return road.bump(b["height"], b["length"], b["speed"], dur, rfs)

    def describe(self) -> str:
        """One line: what the floor is, how long, the operator."""
        if self.input == "tractor":
            base = f"{self.tractor} tractor on ISO 8608 class {self.road} at {self.speed:g} m/s"
        elif self.input == "iso8608":
            base = f"ISO 8608 class {self.road} at {self.speed:g} m/s straight to the seat base"
        elif self.input == "iso5007":
            base = f"ISO 5007 floor class {self.floor_class}"
        elif self.input == "csv":
            base = f"measured floor {Path(self.floor_file).name}"
        else:
            base = self.input
        return (f"{base}; {self.run_duration:g} s at {self.fs:g} Hz, {self.mass:g} kg operator, "
                f"{self.seeds} seed(s), damper {self.damper}, driver lag {1e3 * self.damper_params().tau:g} ms, "
                f"sensors {'ideal' if self.sensor_params().is_ideal else 'real'}, end stops "
                f"{'on' if self.seat_params().end_stops else 'off'}, sensing {self.sensing}")

    def context(self) -> ControlContext:
        """What a controller is told at reset: the period [s], the damper and seat models, the frames switch, and
        where its inputs end (:meth:`input_limits`)."""
        return ControlContext(1.0 / self.fs, self.damper_params(), self.seat_params(), self.frames,
                              self.input_limits())

    def input_limits(self) -> dict | None:
        """The inputs' plausibility limits: over frames each SENSOR field's end of scale less one step
        (:func:`mrseat.can.frames.input_limits`), and the accelerometers' full scale less two steps of the
        firmware's Q15.16 (a reading saturated at the full scale is out of range); the smaller of the two
        where both apply. None with sensors of unlimited range and no frames (the paper preset)."""
        lim = frames_codec.input_limits() if self.frames else {}
        a = self.sensor_params().accel_range
        if a > 0.0:
            lim["a_max"] = min(lim.get("a_max", math.inf), a - 2.0**-15)
        return lim or None


def _preset(kind: str, name: str):
    """The damper, seat or person preset ``name`` (``kind``): a study asks for each run's several times (the
    memo's key, the context, the metrics), so the file is read each time but parsed and checked once per
    content (the bytes are the cache's key: a file rewritten on disk is never served stale)."""
    return _parsed_preset(kind, str(name), presets.source(kind, name)[1])


_PRESET_TYPES = {"damper": BoucWenParams, "seat": SeatParams, "person": PersonParams}


@functools.lru_cache(maxsize=64)
def _parsed_preset(kind: str, name: str, raw: bytes):
    """The preset ``name`` of ``kind`` parsed, once per content ``raw`` (its file's bytes: the key)."""
    return _PRESET_TYPES[kind].preset(name)


@functools.lru_cache(maxsize=16)
def _record_length(path: str, mtime_ns: int, size: int) -> float:
    # keyed on the file's time stamp and size: a record changed on disk is read again
    return floor_record.load(path, 1000.0)[1]["record_s"]


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)


def _positive(what: str, x) -> None:
    if not (_finite(x) and x > 0):
        raise ScenarioError(f"{what} must be positive, got {x:g}" if _finite(x) or isinstance(x, float)
                            else f"{what} must be positive, got {x!r}")
