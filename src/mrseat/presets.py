"""Loading of the preset data files shipped in ``mrseat/data/``.

Presets are JSON files with a ``format`` tag (``mrseat-damper/1``,
``mrseat-seat/1``, ``mrseat-gains/1`` for the paper's regulators, ``mrseat-law/1`` for tuned laws); every numeric parameter is stored as
``{"value": ..., "unit": ...}`` so the file states its units. A preset is named
by its file stem (``table2``) or given as a path to a file of the same format.
"""
from __future__ import annotations

import functools
import json
import math
from importlib import resources
from pathlib import Path
from typing import Any

from .errors import InputError


class PresetError(InputError):
    """A preset file is missing, unreadable or not of the expected format."""


@functools.cache
def _data_dir():
    # the package's data folder does not move while the process runs; finding it through importlib.resources
    # (and an editable install's finder) took a quarter of a millisecond, for each of the presets a run reads
    return resources.files("mrseat") / "data"


def available(prefix: str) -> list[str]:
    """Names of the shipped presets whose file names start with ``prefix + '_'``."""
    out = []
    for entry in _data_dir().iterdir():
        name = entry.name
        if name.startswith(prefix + "_") and name.endswith(".json"):
            out.append(name[len(prefix) + 1 : -5])
    return sorted(out)


def source(prefix: str, name_or_path: str | Path) -> tuple[str, bytes]:
    """A preset's origin (its path, or ``PREFIX_NAME.json`` for a shipped one) and its bytes: ``prefix`` the kind
    (``damper``, ``seat``, ...), ``name_or_path`` a shipped name or a path (what :func:`load` reads, and what a
    report hashes to say which file it ran)."""
    p = Path(name_or_path)
    if p.suffix == ".json" or p.exists():
        if not p.is_file():
            raise PresetError(f"preset file not found: {p}")
        return str(p), p.read_bytes()
    entry = _data_dir() / f"{prefix}_{name_or_path}.json"
    if not entry.is_file():
        raise PresetError(f"unknown {prefix} preset {name_or_path!r}; shipped: {', '.join(available(prefix))}")
    return f"{prefix}_{name_or_path}.json", entry.read_bytes()


def load(prefix: str, name_or_path: str | Path, fmt: str | tuple[str, ...]) -> dict[str, Any]:
    """Read a preset by shipped name or path and check its ``format`` tag (one, or any of a tuple)."""
    origin, raw = source(prefix, name_or_path)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise PresetError(f"{origin}: not a UTF-8 text file") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise PresetError(f"{origin}: not valid JSON ({exc})") from None
    if not isinstance(data, dict):
        raise PresetError(f"{origin}: not a preset (a JSON object with a format tag)")
    fmts = (fmt,) if isinstance(fmt, str) else tuple(fmt)
    if data.get("format") not in fmts:
        raise PresetError(f"{origin}: format is {data.get('format')!r}, expected {' or '.join(map(repr, fmts))}")
    return data


def value(section: dict[str, Any], key: str, origin: str = "preset") -> Any:
    """The ``value`` of ``section[key]``, with a clear error when it is missing."""
    try:
        item = section[key]
    except KeyError:
        raise PresetError(f"{origin}: missing parameter {key!r}") from None
    return item["value"] if isinstance(item, dict) else item


#: The largest magnitude a preset's number may have: the stiffest part shipped is a tyre at 1.2e6 N/m, the
#: ranges' stiffest spring 1e7 N/m; 1e9 in any of the files' units is a typing error, not a part.
LARGEST = 1e9


def finite(v: Any, what: str) -> float:
    """``v`` as a finite float, or a :class:`PresetError` naming ``what`` (NaN, Infinity, text, true are
    refused: JSON's NaN and Infinity parse, and must not reach a model; so is a magnitude above
    :data:`LARGEST`, which no parameter of these files reaches in its unit)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise PresetError(f"{what} must be a finite number, got {v!r}")
    if abs(v) > LARGEST:
        raise PresetError(f"{what} is {v:g}: no physical value of this file is that large (at most {LARGEST:g})")
    return float(v)


def number(section: dict[str, Any], key: str, origin: str = "preset") -> float:
    """The ``value`` of ``section[key]`` as a finite float (:func:`value`, then :func:`finite`)."""
    if not isinstance(section, dict):
        raise PresetError(f"{origin}: the section holding {key!r} is not an object")
    return finite(value(section, key, origin), f"{origin}: {key}")


GAINS_FORMAT = "mrseat-gains/1"


def gains(name: str) -> dict[str, float]:
    """A regulator's gains (``gains_<name>.json``: the paper's Table 3 ADRC and PID, the tuned ADRC) as
    plain values in the file's units (ADRC b0 [(m/s^2)/kN], w0 and wc [rad/s]; PID kp [kN/m], ki
    [kN/(m s)], kd [kN s/m])."""
    data = load("gains", name, GAINS_FORMAT)
    return {k: float(value(data["parameters"], k, f"gains_{name}.json")) for k in data["parameters"]}
