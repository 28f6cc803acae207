"""End-to-end protection, AUTOSAR E2E Profile 1 style (DOMAIN.md section 6), in Python.

The same algorithm as ``firmware/src/e2e.c`` (tested against it through cffi
and against the ``autosar-e2e`` package): byte 0 of a frame is the CRC,
the low nibble of byte 1 the alive counter 0..14. CRC-8 SAE J1850
(polynomial 0x1D); Profile 1 runs it with start 0x00 and no final XOR over
the Data ID's low byte, high byte, then frame bytes 1..len-1.
"""
from __future__ import annotations

import enum

COUNTER_MAX = 14


class E2EStatus(enum.IntEnum):
    """Receiver outcomes (values as mrs_e2e_status_t)."""

    OK = 0
    OK_SOME_LOST = 1
    REPEATED = 2
    WRONG_SEQUENCE = 3
    WRONG_CRC = 4
    NO_NEW_DATA = 5

    @property
    def usable(self) -> bool:
        """Only OK and OK_SOME_LOST frames carry data the receiver may use."""
        return self in (E2EStatus.OK, E2EStatus.OK_SOME_LOST)


def _table():
    t = []
    for b in range(256):
        c = b
        for _ in range(8):
            c = ((c << 1) ^ 0x1D) & 0xFF if c & 0x80 else (c << 1) & 0xFF
        t.append(c)
    return t


_T = _table()


def crc8_j1850(data: bytes, start: int = 0xFF, xorout: int = 0xFF) -> int:
    """CRC-8 SAE J1850; the defaults give the standard check value 0x4B for b"123456789"."""
    c = start
    for b in data:
        c = _T[c ^ b]
    return c ^ xorout


def p01_seed(data_id: int) -> int:
    """The Profile 1 CRC over the Data ID's low and high byte: where every frame's CRC for it starts."""
    return crc8_j1850(bytes((data_id & 0xFF, (data_id >> 8) & 0xFF)), 0x00, 0x00)


def p01_crc(frame: bytes, data_id: int) -> int:
    """The Profile 1 CRC of a frame (over Data ID low, high, then bytes 1..)."""
    return crc8_j1850(bytes(frame[1:]), p01_seed(data_id), 0x00)


def protect(frame: bytearray, data_id: int, counter: int) -> int:
    """Write ``counter`` and the CRC into ``frame`` in place; returns the next counter."""
    if not 0 <= counter <= COUNTER_MAX:
        counter = 0
    frame[1] = (frame[1] & 0xF0) | counter
    frame[0] = p01_crc(frame, data_id)
    return 0 if counter >= COUNTER_MAX else counter + 1


class Receiver:
    """Receiver state for one Data ID (the twin of mrs_e2e_rx_t)."""

    def __init__(self, data_id: int, max_delta: int = 2):
        self.data_id = data_id
        self.max_delta = max(1, int(max_delta))
        self.last = 0
        self.synced = False
        self.lost = 0

    def check(self, frame: bytes | None) -> E2EStatus:
        """Outcome for this period's frame (None: none arrived)."""
        if frame is None:
            return E2EStatus.NO_NEW_DATA
        if frame[0] != p01_crc(frame, self.data_id):
            return E2EStatus.WRONG_CRC
        ctr = frame[1] & 0x0F
        if ctr > COUNTER_MAX:
            return E2EStatus.WRONG_SEQUENCE
        if not self.synced:
            self.synced, self.last = True, ctr
            return E2EStatus.OK
        delta = (ctr + COUNTER_MAX + 1 - self.last) % (COUNTER_MAX + 1)
        if delta == 0:
            return E2EStatus.REPEATED
        if delta == 1:
            st = E2EStatus.OK
        elif delta <= self.max_delta:
            st = E2EStatus.OK_SOME_LOST
            self.lost = min(0xFFFF, self.lost + delta - 1)
        else:
            st = E2EStatus.WRONG_SEQUENCE
        self.last = ctr
        return st
