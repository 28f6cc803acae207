"""The CAN frames of the HIL, from the one DBC file ``hil/mrseat.dbc`` (cantools).

Each frame is E2E-protected (:mod:`.e2e`) with the Data ID equal to its CAN
identifier. Integer scaling, resolution and range per signal are in the DBC:

========  ======  ============================================================  ====================
frame     id      signals (resolution, range)                                   direction, period
========  ======  ============================================================  ====================
SENSOR    0x110   X_rel (2 um, +-65.5 mm), V_rel (0.2 mm/s, +-6.55 m/s),       plant -> ECU, each
                  A_seat (0.01 m/s^2, +-327 m/s^2)
FORCE     0x111   Force (0.5 N, +-16 kN), A_floor (0.5 m/s^2, +-16 km/s^2),   plant -> ECU, each
                  I_meas (50 uA, 0-3.28 A)
CURRENT   0x120   I_cmd (50 uA, 0-3.28 A), Mode (0 off, 1 run, 2 fail-safe)     ECU -> driver, each
STATUS    0x130   State, Faults, E2E_Sensor, E2E_Force, Lost_frames             ECU, 10 Hz
========  ======  ============================================================  ====================

Values beyond a signal's range are saturated to it when encoding (a sensor at
its end of scale), never wrapped.
"""
from __future__ import annotations

from functools import lru_cache
from importlib import resources
from pathlib import Path

from . import e2e

DBC_NAME = "mrseat.dbc"
E2E_SIGNALS = ("E2E_CRC", "E2E_Counter")


@lru_cache(maxsize=1)
def database():
    import cantools

    path = Path(str(resources.files("mrseat.hil") / DBC_NAME))
    return cantools.database.load_file(str(path))


def message(name: str):
    try:
        return database().get_message_by_name(name)
    except KeyError:
        raise ValueError(f"no frame {name!r} in {DBC_NAME}") from None


def _saturate(msg, values: dict) -> dict:
    out = {}
    for sig in msg.signals:
        if sig.name in E2E_SIGNALS:
            out[sig.name] = 0
            continue
        if sig.name not in values:
            raise ValueError(f"{msg.name}: signal {sig.name} missing")
        v = float(values[sig.name])
        lo, hi = sig.minimum, sig.maximum
        out[sig.name] = min(max(v, lo), hi)
    return out


def encode(name: str, values: dict, counter: int) -> tuple[bytes, int]:
    """The protected payload and the next alive counter."""
    msg = message(name)
    data = bytearray(msg.encode(_saturate(msg, values), scaling=True, padding=False, strict=False))
    nxt = e2e.protect(data, msg.frame_id, counter)
    return bytes(data), nxt


def decode(name: str, data: bytes) -> dict:
    """Physical values of a payload (no E2E check: use a :class:`e2e.Receiver` for that)."""
    return message(name).decode(bytes(data), decode_choices=False)
