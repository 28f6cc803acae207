"""A study as a file: scenarios x operators x seeds, and named controllers with their parameters.

``mrseat simulate --config study.toml`` reads it with Python's own
:mod:`tomllib`. Every key is optional; a study without cases is one case, the
``[scenario]`` table (or the ``tractor`` preset)::

    name = "field track, two operators"
    compare = ["skyhook", "sky8k", "fw-adrc"]   # the rows (default: the [controllers.*] tables)
    operators = [55, 98]                 # kg; each case runs with each (default: the scenario's mass;
                                         # a scenario table with its own mass runs with that one only)

    [scenario]                           # the base of every case: a preset and any Scenario field
    preset = "tractor"
    duration = 60
    seeds = 3
    [scenario.sensors]                   # sensor errors changed from the defaults (mrseat.models.sensors)
    accel_noise = 0.004

    [scenarios.track]                    # named cases, each on top of the base (optional)
    road = "D"
    speed = 3.0
    [scenarios.bench-class1]
    preset = "iso5007-1"

    [controllers.sky8k]                  # a named controller: a law and the parameters that differ
    law = "skyhook"
    c_sky = 8000
    inverse = "analytic"

The references (:data:`REFERENCES`: passive 0 A, passive-best, passive-ref -- the best linear passive seat
of the same stroke, the seat a user would pick instead --, the clipped and the active LQR, the active skyhook)
are added in front of the rows unless ``references = false`` (or ``--no-references``), so every law is read
against what a user could have instead and what an ideal actuator reaches. The preview limit
(``preview-limit``, :mod:`mrseat.preview`: minutes a seed) is a row a study names.

A case's name is its table's name, with ``-<mass>kg`` appended when the study
has operators. A scenario table may name a ``preset``; its keys then
apply on top of that preset (a case's preset replaces the base's, the base's
other keys still apply). Keys are Scenario fields (:class:`mrseat.scenario.
Scenario`), with ``input`` also taking a CSV path (a measured floor). Unknown
keys are refused with the file, the table and the key named.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from importlib import resources
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10: the same parser from PyPI (pyproject: tomli)
    import tomli as tomllib

from .controllers import ControllerSpec
from .errors import InputError
from .scenario import PRESETS, Scenario, ScenarioError

STUDY_KEYS = ("name", "compare", "references", "controllers", "operators", "scenario", "scenarios")
#: the rows every report shows, unless turned off
REFERENCES = ("passive", "passive-best", "passive-ref", "clipped-lqr", "active-lqr", "active-skyhook")
_SCENARIO_FIELDS = {f.name for f in fields(Scenario)} - {"preset"}


class StudyError(InputError):
    """A study file or a study option that cannot be used; the message says where."""


@dataclass
class Case:
    """One scenario of a study, with its name."""

    name: str
    scenario: Scenario


@dataclass
class Study:
    """What ``mrseat simulate`` runs: cases (each a validated Scenario), the controllers and their specs.

    Attributes
    ----------
    name : str
    cases : list of Case
    controllers : list of str
        the rows, in order
    specs : dict
        name -> ControllerSpec for the named controllers
    source : dict
        the study as given (the TOML's content, or the options), for results.json
    """

    name: str
    cases: list[Case]
    controllers: list[str]
    specs: dict[str, ControllerSpec] = field(default_factory=dict)
    source: dict = field(default_factory=dict)


#: the scenario keys that may name a file (a floor record, a damper, seat or person preset file)
FILE_KEYS = ("input", "floor_file", "damper", "seat", "person")


def _beside(v, folder: Path | None):
    """A study file's relative path ``v`` resolved against the study's ``folder`` (where that file exists);
    anything else as it is (a preset name, an absolute path, the command line's paths: against the
    working directory)."""
    if folder is None or not isinstance(v, str) or Path(v).is_absolute():
        return v
    if not (v.endswith((".json", ".csv", ".txt")) or "/" in v):
        return v  # a preset's name
    cand = folder / v
    return str(cand) if cand.exists() else v


def scenario_options(table: dict, where: str, folder: Path | None = None) -> dict:
    """Scenario keyword options from a table of a study (or the command line), checked; with ``folder``
    (the study file's), relative file paths (:data:`FILE_KEYS`) are resolved against it."""
    out = {}
    for k, v in table.items():
        if k in FILE_KEYS:
            v = _beside(v, folder)
        if k == "preset":
            if v not in PRESETS:
                raise StudyError(f"{where}: unknown preset {v!r}; use one of {', '.join(PRESETS)}")
            continue
        if k not in _SCENARIO_FIELDS:
            raise StudyError(f"{where}: unknown scenario key {k!r}")
        if k == "input" and isinstance(v, str) and (v.endswith(".csv") or Path(v).is_file()):
            out["input"] = "csv"
            out["floor_file"] = v
            continue
        if k == "sensors" and not isinstance(v, dict):
            raise StudyError(f"{where}: sensors must be a table of sensor parameters")
        if k == "ideal":
            v = tuple(v) if isinstance(v, (list, tuple)) else tuple(p.strip() for p in str(v).split(",") if p.strip())
        out[k] = v
    return out


def make_case(name: str, preset: str, options: dict, where: str) -> Case:
    """A validated case: ``preset`` with ``options`` on top (a floor record without a duration: all of it)."""
    if options.get("input") == "csv" and "duration" not in options:
        options = {**options, "duration": None}
    try:
        sc = Scenario.from_preset(preset, **options)
        sc.validate()
    except (ScenarioError, TypeError) as exc:
        raise StudyError(f"{where}: {exc}") from None
    return Case(name, sc)


def controller_specs(tables: dict, where: str) -> dict[str, ControllerSpec]:
    """``[controllers.NAME]`` tables as specs (each needs a ``law``)."""
    specs = {}
    for name, t in tables.items():
        if not isinstance(t, dict):
            raise StudyError(f"{where}: controllers.{name} must be a table with a law and its parameters")
        t = dict(t)
        law = t.pop("law", None)
        if not isinstance(law, str) or not law:
            raise StudyError(f"{where}: controllers.{name} needs law = \"<controller name>\" (e.g. \"skyhook\")")
        specs[name] = ControllerSpec(name, law, t)
    return specs


def parse_param(text: str) -> tuple[str, str, object]:
    """``NAME.KEY=VALUE`` (``mrseat simulate --param``) -> (name, key, value); numbers become floats."""
    if "=" not in text or "." not in text.split("=", 1)[0]:
        raise StudyError(f"--param {text!r}: use NAME.KEY=VALUE, e.g. sky8k.c_sky=8000 or sky8k.law=skyhook")
    lhs, val = text.split("=", 1)
    name, key = lhs.rsplit(".", 1)
    name, key, val = name.strip(), key.strip(), val.strip()
    if not name or not key or not val:
        raise StudyError(f"--param {text!r}: use NAME.KEY=VALUE")
    if key in ("law", "inverse", "sensing", "weighting"):
        return name, key, val
    try:
        num = float(val)
    except ValueError:
        raise StudyError(f"--param {text!r}: {key} must be a number") from None
    if not math.isfinite(num):
        raise StudyError(f"--param {text!r}: {key} must be finite")
    return name, key, num


def apply_params(specs: dict[str, ControllerSpec], params: list[str]) -> dict[str, ControllerSpec]:
    """The specs with ``--param`` settings applied; a ``law`` key defines a new named controller."""
    specs = {k: ControllerSpec(v.name, v.law, dict(v.params)) for k, v in specs.items()}
    for text in params:
        name, key, val = parse_param(text)
        spec = specs.setdefault(name, ControllerSpec(name))
        if key == "law":
            spec.law = val
        else:
            spec.params[key] = val
    return specs


def shipped() -> list[str]:
    """The names of the study files shipped in ``mrseat/data/studies/``."""

    d = resources.files("mrseat") / "data" / "studies"
    return sorted(e.name[:-5] for e in d.iterdir() if e.name.endswith(".toml"))


def load(path: str | Path) -> dict:
    """The TOML study file's content: a path, or the name of a shipped study (:func:`shipped`)."""
    path = Path(path)
    if path.suffix != ".toml" and not path.exists() and str(path) in shipped():
        return load_text((resources.files("mrseat") / "data" / "studies" / f"{path}.toml").read_text(), str(path))
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise StudyError(f"study file not found: {path} (shipped studies: {', '.join(shipped())})") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise StudyError(f"{path}: cannot read ({exc})") from None
    return load_text(text, str(path))


def load_text(text: str, origin: str) -> dict:
    """A study's TOML text, parsed and checked for its top-level keys."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise StudyError(f"{origin}: not valid TOML ({exc})") from None
    if not data:  # an empty file is a mistake, not the default study
        raise StudyError(f"{origin}: the study file is empty; a study has {', '.join(STUDY_KEYS)} "
                         f"(e.g. [scenario] preset = \"tractor\")")
    return data


def _rows(data: dict, tabs: dict, controllers: list[str] | None, references: bool | None, origin: str) -> list[str]:
    """The study's rows: ``controllers`` when given, else the file's ``compare`` list (or its [controllers.*]
    tables ``tabs``), with :data:`REFERENCES` in front unless ``references`` (None: the file's) is false."""
    if controllers is None:
        lst = data.get("compare")
        if lst is None:
            controllers = list(tabs)
        elif isinstance(lst, list) and all(isinstance(c, str) for c in lst):
            controllers = list(lst)
        else:
            raise StudyError(f"{origin}: compare must be a list of controller names")
    refs = data.get("references", True) if references is None else references
    if not isinstance(refs, bool):
        raise StudyError(f"{origin}: references must be true or false")
    if refs:
        controllers = [r for r in REFERENCES if r not in controllers] + list(controllers)
    return controllers


def _cases(named, tables: bool, base_preset: str, base_opts: dict, cli_opts: dict, ops, origin: str,
           folder: Path | None) -> list[Case]:
    """The study's cases: each ``(name, table)`` of ``named`` on the base preset and options ``base_opts``, the
    command line's ``cli_opts`` last, once per operator of ``ops`` [kg] unless the table names its own mass
    (``tables``: the file has [scenarios.*] tables; ``origin`` and ``folder`` for messages and relative paths)."""
    cases = []
    for cname, t in named:
        if not isinstance(t, dict):
            raise StudyError(f"{origin}: scenarios.{cname} must be a table")
        preset = t.get("preset", base_preset)
        opts = {**base_opts, **scenario_options(t, f"{origin} [scenarios.{cname}]", folder), **cli_opts}
        if ops and "mass" not in t:  # a table that names its own operator runs with that one only
            for m in ops:
                cases.append(make_case(f"{cname}-{m:g}kg", preset, {**opts, "mass": float(m)},
                                       f"{origin} [scenarios.{cname}] with operator {m:g} kg"))
        else:
            cases.append(make_case(cname, preset, opts, f"{origin} [scenarios.{cname}]" if tables else origin))
    return cases


def build(data: dict, origin: str, overrides: dict | None = None, controllers: list[str] | None = None,
          params: list[str] | None = None, references: bool | None = None) -> Study:
    """A :class:`Study` from a study file's content ``data`` (``{}`` for none).

    ``overrides`` are scenario options given on the command line (applied to every case, after the
    file's), ``controllers`` replaces the file's rows, ``params`` are ``--param`` settings,
    ``references`` (None: the file's, default true) adds :data:`REFERENCES` in front.
    """
    for k in data:
        if k not in STUDY_KEYS:
            raise StudyError(f"{origin}: unknown key {k!r}; a study has {', '.join(STUDY_KEYS)}")
    overrides = dict(overrides or {})
    base = data.get("scenario", {})
    if not isinstance(base, dict):
        raise StudyError(f"{origin}: [scenario] must be a table")
    base_preset = overrides.pop("preset", None) or base.get("preset", "tractor")
    folder = Path(origin).resolve().parent if Path(origin).is_file() else None  # a shipped study: none
    base_opts = scenario_options(base, f"{origin} [scenario]", folder)
    cli_opts = scenario_options(overrides, "command line")
    tables = data.get("scenarios", {})
    if not isinstance(tables, dict):
        raise StudyError(f"{origin}: scenarios must be tables [scenarios.NAME]")
    ops = data.get("operators")
    if ops is not None:
        if not isinstance(ops, list) or not ops or not all(isinstance(m, (int, float)) and m > 0 for m in ops):
            raise StudyError(f"{origin}: operators must be a list of masses in kg, e.g. [55, 98]")
        if "mass" in cli_opts:
            ops = None
    named = tables.items() if tables else [(base_preset if not base.get("name") else base["name"], {})]
    cases = _cases(named, bool(tables), base_preset, base_opts, cli_opts, ops, origin, folder)
    tabs = data.get("controllers", {})
    if not isinstance(tabs, dict):
        raise StudyError(f"{origin}: controllers are tables [controllers.NAME] with a law; the rows are compare = [...]")
    specs = apply_params(controller_specs(tabs, origin), params or [])
    controllers = _rows(data, tabs, controllers, references, origin)
    if not controllers:
        raise StudyError(f"{origin}: no controllers to run")
    if len(set(controllers)) != len(controllers):
        raise StudyError(f"{origin}: a controller is named twice")
    for name in specs:
        if name not in controllers:
            raise StudyError(f"{origin}: controller {name!r} has parameters but is not run "
                             f"(add it to the rows: compare = [...] or --controllers)")
    return Study(str(data.get("name", origin)), cases, controllers, specs, dict(data))
