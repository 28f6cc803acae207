"""The CAN frames of the HIL, from the one DBC file ``src/mrseat/data/mrseat.dbc`` (cantools).

Each frame is E2E-protected (:mod:`.e2e`) with the Data ID equal to its CAN
identifier. Integer scaling, resolution and range per signal are in the DBC:

========  ======  ============================================================  ====================
frame     id      signals (resolution, range)                                   direction, period
========  ======  ============================================================  ====================
SENSOR    0x110   13-bit fields scaled for a real seat: X_rel (15.3 um,         plant -> ECU, each
                  +-62.5 mm), V_rel (0.49 mm/s, +-2 m/s), A_floor and A_seat
                  (31 mm/s^2, +-128 m/s^2: beyond a +-8 g accelerometer)
FORCE     0x111   Force (0.5 N, +-16 kN), I_meas (50 uA, 0-3.28 A)             plant -> ECU, 100 Hz
                                                                                (MONITOR_RATE), after
                                                                                the period's CURRENT
CURRENT   0x120   I_cmd (50 uA, 0-3.28 A), Mode (0 off, 1 run, 2 fail-safe)     ECU -> driver, each
STATUS    0x130   State, Faults, E2E_Sensor, E2E_Force, Lost_frames             ECU, 10 Hz
========  ======  ============================================================  ====================

SENSOR holds what the control laws use (the comfort law needs the seat
accelerometer every period); FORCE only what the supervisor checks for
plausibility, so it goes at the slower monitor rate (:func:`monitor_every`).
The paper's white base input (v_rel peaks near 4 m/s, floor accelerations of
1e4 m/s^2) exceeds SENSOR's ranges: it is not a seat a sensor could measure,
and over frames it is saturated as a real sensor would be; the codec counts what
it clips (:func:`to_raw`), and the ECU treats a field at its end of scale as out of
range (:func:`input_limits`).

Values beyond a signal's range are saturated to it when encoding (a sensor at
its end of scale), never wrapped. Encoding goes through :func:`to_raw` (round
half away from zero) and decoding through :func:`to_phys`, so
:func:`quantize` is exactly what a receiver sees -- the offline simulation uses
it to match the HIL bit for bit.
"""
from __future__ import annotations

from functools import lru_cache
from importlib import resources
from pathlib import Path

import cantools

from . import e2e
from ..errors import InputError

DBC_NAME = "mrseat.dbc"
#: Hz: the FORCE frame's default rate (the plausibility-only readings; SENSOR and CURRENT go every period)
MONITOR_RATE = 100.0


def monitor_every(control_rate: float, monitor_rate: float = MONITOR_RATE) -> int:
    """FORCE frame interval in control periods (at least 1: every period at or below the monitor rate)."""
    if not monitor_rate > 0:
        raise InputError(f"the monitor rate must be positive, got {monitor_rate} Hz")
    return max(1, int(round(control_rate / monitor_rate)))


E2E_SIGNALS = ("E2E_CRC", "E2E_Counter")


def dbc_path() -> Path:
    """The DBC file, the single source of the frames: ``mrseat/data/mrseat.dbc``."""
    return Path(str(resources.files("mrseat") / "data" / DBC_NAME))


@lru_cache(maxsize=1)
def database():
    """The frames' database (cantools), loaded once."""
    return cantools.database.load_file(str(dbc_path()))


def message(name: str):
    """The DBC's message ``name`` (a cantools message); one-line :class:`InputError` if there is none."""
    try:
        return database().get_message_by_name(name)
    except KeyError:
        raise InputError(f"no frame {name!r} in {DBC_NAME}") from None


def _round_half_away(x: float) -> int:
    return int(x + 0.5) if x >= 0 else -int(-x + 0.5)


def raw_range(sig) -> tuple[int, int]:
    """A cantools signal's smallest and largest raw value (its minimum and maximum, rounded as values are)."""
    return (_round_half_away((sig.minimum - sig.offset) / sig.scale),
            _round_half_away((sig.maximum - sig.offset) / sig.scale))


@lru_cache(maxsize=None)
def _fields(name: str) -> tuple:
    """A message's data fields (not the E2E ones), once: (signal name, offset, scale, raw lo, raw hi, "FRAME.Signal")."""
    msg = message(name)
    return tuple((s.name, s.offset, s.scale, *raw_range(s), f"{msg.name}.{s.name}")
                 for s in msg.signals if s.name not in E2E_SIGNALS)


def to_raw(name: str, values: dict, clipped: dict | None = None) -> dict:
    """Physical values -> the integers the frame carries (round half away from zero, saturated to the range).
    ``clipped`` (a dict) counts each signal that reached an end of its range, by ``"FRAME.Signal"``."""
    raw = {}
    for sig, offset, scale, lo, hi, key in _fields(name):
        if sig not in values:
            raise InputError(f"{name}: signal {sig} missing")
        r = _round_half_away((float(values[sig]) - offset) / scale)
        v = min(max(r, lo), hi)
        if clipped is not None and v != r:
            clipped[key] = clipped.get(key, 0) + 1
        raw[sig] = v
    return raw


def to_phys(name: str, raw: dict) -> dict:
    """Frame integers -> physical values (raw * scale + offset)."""
    msg = message(name)
    return {s.name: raw[s.name] * s.scale + s.offset for s in msg.signals if s.name not in E2E_SIGNALS}


def quantize(name: str, values: dict) -> dict:
    """What the receiver of a frame sees for these values (the offline twin of a CAN hop)."""
    return to_phys(name, to_raw(name, values))


def pack(name: str, raw: dict, counter: int) -> tuple[bytes, int]:
    """Protected payload from frame integers; returns (payload, next counter)."""
    msg = message(name)
    data = bytearray(msg.encode({**raw, "E2E_CRC": 0, "E2E_Counter": 0}, scaling=False, padding=False, strict=False))
    nxt = e2e.protect(data, msg.frame_id, counter)
    return bytes(data), nxt


def unpack(name: str, data: bytes) -> dict:
    """Frame integers of a payload (no E2E check)."""
    return message(name).decode(bytes(data), scaling=False, decode_choices=False)


def encode(name: str, values: dict, counter: int, clipped: dict | None = None) -> tuple[bytes, int]:
    """The protected payload for physical values, and the next alive counter (``clipped``: as :func:`to_raw`)."""
    return pack(name, to_raw(name, values, clipped), counter)


def decode(name: str, data: bytes) -> dict:
    """Physical values of a payload (no E2E check: use a :class:`e2e.Receiver` for that)."""
    return to_phys(name, unpack(name, data))


#: the SENSOR fields behind each of the supervisor's range checks
RANGE_SIGNALS = {"x_limit": ("X_rel",), "v_max": ("V_rel",), "a_max": ("A_floor", "A_seat")}


def end_of_scale(signal: str, message_name: str = "SENSOR") -> tuple[float, float]:
    """A field's end of scale [its unit]: the smallest magnitude of its two range ends (a symmetric limit a
    receiver can check with |x| <= limit), and its resolution (one raw step)."""
    sig = message(message_name).get_signal_by_name(signal)
    return min(abs(sig.minimum), abs(sig.maximum)), sig.scale


def input_limits() -> dict[str, float]:
    """The supervisor's range limits for the ECU over frames (SI units: ``x_limit`` [m], ``v_max`` [m/s],
    ``a_max`` [m/s^2]): each field's end of scale less one raw step, so a field at its end of scale -- a
    saturated sensor, or a value the frame clipped -- is out of range (a fault), never silently used."""
    out = {}
    for key, sigs in RANGE_SIGNALS.items():
        ends = [end_of_scale(s) for s in sigs]
        out[key] = min(e - lsb for e, lsb in ends)
    return out


def frame_values(s, weight: float = 0.0) -> dict:
    """The physical values a plant output ``s`` (:class:`mrseat.models.plant.PlantOutput`: SI units) puts into its
    SENSOR and FORCE frames, by signal name (each frame takes its own): X_rel [m], V_rel [m/s], A_seat and
    A_floor [m/s^2], Force [N], I_meas [A], and the seat's weight adjustment ``weight`` [kg] as W_setting."""
    return {"X_rel": s.x_rel, "V_rel": s.v_rel, "A_seat": s.a_seat, "Force": s.force, "A_floor": s.a_floor,
            "I_meas": s.current, "W_setting": weight}
