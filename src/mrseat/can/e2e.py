"""End-to-end protection, AUTOSAR E2E Profile 1 style (DOMAIN.md sections 6 and 9): the sender's side in
Python, the receiver's names.

Byte 0 of a frame is the CRC, the low nibble of byte 1 the alive counter 0..14. CRC-8 SAE J1850
(polynomial 0x1D); Profile 1 runs it with start 0x00 and no final XOR over the Data ID's low byte, high
byte, then frame bytes 1..len-1. This is the reference the generators use (the C table, the frames'
seeds: they are needed before the C extension exists) and the HIL plant's sender; it is tested against
``firmware/src/e2e.c`` through cffi and against the ``autosar-e2e`` package.

The receiver (MaxDeltaCounter, INITIAL, resynchronisation, the E2E state machine) exists once, in C:
the ECU's through :class:`mrseat.fw.binding.Ecu`, the damper driver's through
:class:`mrseat.fw.binding.E2EReceiver`. :class:`E2EStatus` names their outcomes.
"""
from __future__ import annotations

import enum

COUNTER_MAX = 14


class E2EStatus(enum.IntEnum):
    """Receiver outcomes: mrs_e2e_status_t (0..7) and the frame-form errors of canio.h (8..11)."""

    OK = 0
    OK_SOME_LOST = 1
    REPEATED = 2
    WRONG_SEQUENCE = 3
    WRONG_CRC = 4
    NO_NEW_DATA = 5
    INITIAL = 6
    SYNC = 7
    WRONG_DLC = 8
    EXTENDED = 9
    REMOTE = 10
    UNKNOWN_ID = 11

    @classmethod
    def name_of(cls, code: int) -> str:
        """The outcome's name for ``code``, or the number itself for a code no receiver gives."""
        try:
            return cls(int(code)).name
        except ValueError:
            return str(int(code))

    @property
    def usable(self) -> bool:
        """Only OK and OK_SOME_LOST frames carry data the receiver may use."""
        return self in (E2EStatus.OK, E2EStatus.OK_SOME_LOST)


def crc8_table() -> list[int]:
    """CRC-8 SAE J1850 (polynomial 0x1D, MSB first) of each byte value from 0: the table the C uses."""
    t = []
    for b in range(256):
        c = b
        for _ in range(8):
            c = ((c << 1) ^ 0x1D) & 0xFF if c & 0x80 else (c << 1) & 0xFF
        t.append(c)
    return t


_T = crc8_table()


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
