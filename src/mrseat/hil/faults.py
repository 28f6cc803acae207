"""Seeded fault injection on a python-can bus: drop, delay, duplicate, corrupt CRC, stuck counter,
wrong Data ID, replayed old frames, frames of the wrong form, silence from a given time.

:class:`FaultyBus` wraps the bus a node sends on; each :class:`Fault` acts on
the frames named in ``frames`` whose timestamp (simulated time in lock-step)
lies in [t_from, t_to), with probability ``p`` (seeded, reproducible):

===============  ================================================================  =====================
kind             what happens to a matching frame                                  receiver sees
===============  ================================================================  =====================
``drop``         not sent                                                          OK-SOME-LOST / NO-NEW-DATA
``delay``        sent ``periods`` sends later (held back)                          NO-NEW-DATA, then late
``duplicate``    sent twice                                                        REPEATED
``corrupt``      one bit of the CRC byte flipped                                   WRONG-CRC
``stuck``        the alive counter frozen at its first value, CRC recomputed       REPEATED
``wrong_id``     CRC computed for another Data ID (masquerading)                   WRONG-CRC
``silence``      nothing sent from t_from on                                       NO-NEW-DATA
``replay``       sent, then the frame of two sends before sent again               WRONG-SEQUENCE (the
                                                                                   genuine ones stay OK)
``short``        the first ``periods`` bytes only (DLC 0..7; default 1)            WRONG-DLC
``remote``       a remote frame on the identifier instead (no data)                REMOTE
``extended``     the same bytes on the 29-bit identifier of the same number        EXTENDED
===============  ================================================================  =====================

Form errors never reach a decoder: the receivers (the C ECU, the damper driver) refuse them first.
"""
from __future__ import annotations

import math
import random
from collections import deque
from dataclasses import dataclass, field

import can
from mrseat.can import e2e, frames
from mrseat.errors import InputError

KINDS = ("drop", "delay", "duplicate", "corrupt", "stuck", "wrong_id", "silence", "replay", "short", "remote",
         "extended")


@dataclass
class Fault:
    kind: str
    frames: tuple = ("SENSOR",)
    t_from: float = 0.0
    t_to: float = float("inf")
    p: float = 1.0
    periods: int = 1  # for delay: sends held back; for short: the bytes kept
    injected: int = field(default=0, compare=False)

    def __post_init__(self):
        if self.kind not in KINDS:
            raise InputError(f"unknown fault {self.kind!r}; use one of {', '.join(KINDS)}")
        for f in self.frames:
            frames.message(f)  # raises for an unknown frame name
        if not 0.0 <= self.p <= 1.0:
            raise InputError("fault probability must be in [0, 1]")
        if self.t_to <= self.t_from:
            raise InputError("fault window must have t_to > t_from")
        if self.kind == "short" and not 0 <= self.periods <= 7:
            raise InputError("a short frame keeps 0..7 bytes")

    @classmethod
    def parse(cls, text: str) -> "Fault":
        """``KIND:FRAME[+FRAME]:T_FROM[:T_TO[:P]]``, e.g. ``silence:SENSOR:2.0`` or ``drop:CURRENT:1:3:0.2``."""
        parts = text.split(":")
        if len(parts) < 3:
            raise InputError(f"fault {text!r}: use KIND:FRAME[+FRAME]:T_FROM[:T_TO[:P]]")
        try:
            t_from = float(parts[2])
            t_to = float(parts[3]) if len(parts) > 3 and parts[3] else float("inf")
            p = float(parts[4]) if len(parts) > 4 else 1.0
        except ValueError:
            raise InputError(f"fault {text!r}: times and probability must be numbers") from None
        if not (math.isfinite(t_from) and t_from >= 0 and (math.isfinite(t_to) or len(parts) < 4 or not parts[3])
                and t_to > t_from):
            raise InputError(f"fault {text!r}: T_FROM must be a finite time >= 0 [s] and T_TO a later one")
        if not (math.isfinite(p) and 0 < p <= 1):
            raise InputError(f"fault {text!r}: the probability P must be in (0, 1]")
        return cls(parts[0], tuple(parts[1].split("+")), t_from, t_to, p)


class FaultyBus:
    """A send-side wrapper of a python-can bus applying :class:`Fault` s; receiving is passed through.

    ``log`` (a callable, the run's :class:`mrseat.hil.nodes.FrameLog`) is given every frame as it goes on the
    bus, after the faults: a dropped frame is not in the log, a corrupted one is there corrupted, a delayed
    one at the time it is sent, a duplicate twice; so a fault run can be read and replayed from its trace."""

    def __init__(self, bus, faults: list[Fault], seed: int = 0, log=None):
        self.bus = bus
        self.log = log
        #: the node lets this bus log its frames (nodes.send_logged) instead of logging them itself
        self.logs_what_it_sends = log is not None
        self.faults = faults
        self.rng = random.Random(seed)
        self.held: deque = deque()  # (sends to wait, message)
        self.stuck_counter: dict[int, int] = {}
        self.past: dict[int, deque] = {}  # the last frames sent per identifier (for replay)
        self._names = {frames.message(n).frame_id: n for n in ("SENSOR", "FORCE", "CURRENT", "STATUS")}

    def _active(self, f: Fault, msg: can.Message) -> bool:
        name = self._names.get(msg.arbitration_id)
        return (name in f.frames and f.t_from <= msg.timestamp < f.t_to
                and (f.p >= 1.0 or self.rng.random() < f.p))

    def _release_held(self, msg: can.Message) -> None:
        """Send the frames of ``msg``'s identifier that a delay fault held back and whose wait is over, before
        ``msg`` (their wait counts sends of that frame, i.e. periods)."""
        ready = []
        for _ in range(len(self.held)):
            n, m = self.held.popleft()
            if m.arbitration_id != msg.arbitration_id:
                self.held.append((n, m))
            elif n <= 1:
                ready.append(m)
            else:
                self.held.append((n - 1, m))
        for m in ready:
            self._put(m, msg.timestamp)

    def send(self, msg: can.Message, timeout=None):
        # frames held back by a delay fault go out before the next ones of the same frame
        self._release_held(msg)
        data = bytearray(msg.data)
        past = self.past.setdefault(msg.arbitration_id, deque(maxlen=3))
        past.append(bytes(data))
        copies = 1
        extra = None
        form = {}
        for f in self.faults:
            if not self._active(f, msg):
                continue
            f.injected += 1
            if f.kind in ("drop", "silence"):
                return
            if f.kind == "delay":
                self.held.append((f.periods, can.Message(arbitration_id=msg.arbitration_id, data=bytes(data),
                                                         is_extended_id=False, timestamp=msg.timestamp)))
                return
            if f.kind == "duplicate":
                copies = 2
            elif f.kind == "corrupt":
                data[0] ^= 0x01
            elif f.kind == "stuck":
                ctr = self.stuck_counter.setdefault(msg.arbitration_id, data[1] & 0x0F)
                e2e.protect(data, msg.arbitration_id, ctr)
            elif f.kind == "wrong_id":
                e2e.protect(data, msg.arbitration_id ^ 0x0F00, data[1] & 0x0F)
            elif f.kind == "replay" and len(past) == 3:
                extra = past[0]
            elif f.kind == "short":
                data = data[:f.periods]
            elif f.kind == "remote":
                form["is_remote_frame"] = True
                data = bytearray()
            elif f.kind == "extended":
                form["is_extended_id"] = True
        form.setdefault("is_extended_id", False)
        out = can.Message(arbitration_id=msg.arbitration_id, data=bytes(data), timestamp=msg.timestamp,
                          dlc=len(data), **form)
        for _ in range(copies):
            self._put(out, msg.timestamp)
        if extra is not None:
            self._put(can.Message(arbitration_id=msg.arbitration_id, data=extra, is_extended_id=False,
                                  timestamp=msg.timestamp), msg.timestamp)

    def _put(self, m: can.Message, t: float) -> None:
        """Send ``m`` (stamped ``t``, when it goes out) and log it."""
        m.timestamp = t
        self.bus.send(m)
        if self.log is not None:
            self.log(m)

    def recv(self, timeout=None):
        return self.bus.recv(timeout)

    def shutdown(self):
        self.bus.shutdown()
