"""Bus load of a frame schedule, classical CAN with worst-case bit stuffing (DOMAIN.md section 6).

A classical frame with an 11-bit identifier and n data bytes has 47 + 8 n bits
(start of frame to interframe space); of these 34 + 8 n are subject to
stuffing, which in the worst case adds floor((34 + 8 n - 1) / 4) bits, so an
8-byte frame takes 135 bits. (29-bit identifiers: 67 + 8 n and
floor((54 + 8 n - 1) / 4).) Three 8-byte frames every 1 ms fill 81 % of a
500 kbit/s bus and 40.5 % of 1 Mbit/s.
"""
from __future__ import annotations

from dataclasses import dataclass

from mrseat.can import frames
from mrseat.errors import InputError


def frame_bits(n_bytes: int, extended: bool = False) -> int:
    """Worst-case length of one classical CAN frame [bit]."""
    if not 0 <= n_bytes <= 8:
        raise InputError("classical CAN carries 0-8 data bytes")
    fixed, stuffed = (67, 54) if extended else (47, 34)
    return fixed + 8 * n_bytes + (stuffed + 8 * n_bytes - 1) // 4


@dataclass(frozen=True)
class Scheduled:
    name: str
    n_bytes: int
    rate_hz: float
    extended: bool = False


class ScheduleError(InputError):
    """The schedule does not fit the bus."""


def load(schedule: list[Scheduled], bitrate: float) -> tuple[float, list[tuple[str, float]]]:
    """(total load as a fraction, per-frame load) at ``bitrate`` [bit/s]."""
    if bitrate <= 0:
        raise InputError("bitrate must be positive")
    per = [(s.name, s.rate_hz * frame_bits(s.n_bytes, s.extended) / bitrate) for s in schedule]
    return sum(v for _, v in per), per


def check(schedule: list[Scheduled], bitrate: float, limit: float = 1.0) -> float:
    """The load, or :class:`ScheduleError` with the figures if it exceeds ``limit``."""
    total, per = load(schedule, bitrate)
    if total > limit:
        parts = ", ".join(f"{n} {100 * v:.1f} %" for n, v in per)
        raise ScheduleError(f"the frame schedule needs {100 * total:.1f} % of a {bitrate / 1e3:g} kbit/s bus "
                            f"(limit {100 * limit:.0f} %): {parts}")
    return total


def hil_schedule(control_rate_hz: float, status_rate_hz: float = 10.0,
                 monitor_rate_hz: float | None = None) -> list[Scheduled]:
    """The HIL's frames: SENSOR and CURRENT each period, FORCE every ``frames.monitor_every`` periods
    (the monitor rate, 100 Hz by default), STATUS at its own rate."""

    every = frames.monitor_every(control_rate_hz, frames.MONITOR_RATE if monitor_rate_hz is None else monitor_rate_hz)
    return [Scheduled("SENSOR", 8, control_rate_hz), Scheduled("FORCE", 8, control_rate_hz / every),
            Scheduled("CURRENT", 8, control_rate_hz), Scheduled("STATUS", 8, status_rate_hz)]
