"""A frame log's decoded signals as an ASAM MDF 4 measurement file (what CANape, CANoe and asammdf open).

    mrseat hil mdf hil-results/frames.blf -o hil-results/signals.mf4

Reads any log python-can reads (BLF, ASC, candump, TRC, CSV, python-can's own MF4), decodes every frame of
the DBC (``mrseat/data/mrseat.dbc``) into its physical signals and writes one channel group per message
(SENSOR, FORCE, CURRENT, STATUS), each signal a channel named ``MESSAGE.Signal`` with the DBC's unit and
comment, on the frames' own time stamps; a ``MESSAGE.direction`` channel says Tx (0) or Rx (1) where the
log records it. Frames of other identifiers, remote and error frames are counted and left out; a frame too
short for its message is counted as refused (its signals cannot be read). asammdf writes the file (an
optional dependency: ``pip install -e '.[mdf]'``): the format has many details (blocks, conversions,
compression) a hand-written writer would get wrong. The file is written beside the target and moved into
place when complete: an earlier file of that name survives a failed conversion.
"""
from __future__ import annotations

import os
import struct
from pathlib import Path

import can
import numpy as np
from mrseat.can import frames
from mrseat.errors import InputError, OutputError

MESSAGES = ("SENSOR", "FORCE", "CURRENT", "STATUS")


def convert(log: str | Path, out: str | Path) -> dict:
    """Write the decoded signals of frame log ``log`` to MDF 4 file ``out``; the counts of what was read
    (frames per message, ``other``, ``refused``)."""
    try:
        import asammdf  # (and pandas under it) only when a file is converted: an optional dependency
    except ImportError:
        raise InputError("writing MDF 4 needs asammdf: pip install -e '.[mdf]'") from None
    log, out = Path(log), Path(out)
    if not log.is_file():
        raise InputError(f"no frame log at {log}")
    if out.suffix.lower() not in (".mf4", ".mdf"):
        raise InputError(f"the MDF file must end in .mf4, got {out.name}")
    rows, counts = _read(log)
    mdf = asammdf.MDF(version="4.10")
    t0 = min(r["t"][0] for r in rows.values() if r["t"])
    for name in MESSAGES:
        r = rows[name]
        counts[name] = len(r["t"])
        if not r["t"]:
            continue
        msg = frames.message(name)
        t = np.asarray(r["t"]) - t0
        sigs = [asammdf.Signal(np.asarray([v[s.name] for v in r["values"]], dtype=float), t,
                               name=f"{name}.{s.name}", unit=s.unit or "", comment=s.comment or "")
                for s in msg.signals]
        sigs.append(asammdf.Signal(np.asarray(r["rx"], dtype=np.uint8), t, name=f"{name}.direction",
                                   comment="0: Tx, 1: Rx, as the log recorded it"))
        mdf.append(sigs, comment=f"{name} (0x{msg.frame_id:03X}) from {log.name}, time from its first frame")
    tmp = out.with_name(f".{out.stem}.partial-{os.getpid()}.mf4")  # asammdf keeps an .mf4 suffix
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        written = Path(mdf.save(tmp, overwrite=True))
        os.replace(written, out)
    except OSError as exc:
        for p in (tmp, tmp.with_name(tmp.name + ".mf4")):
            p.unlink(missing_ok=True)
        raise OutputError(f"cannot write {out}: {exc.strerror or exc}") from None
    finally:
        mdf.close()
    return counts


def _read(log: Path) -> tuple[dict, dict]:
    """The DBC messages' frames of frame log ``log``, decoded: per message its time stamps [s], Rx flags and signal
    values, and the counts of frames of no DBC message (``other``) and too short to decode (``refused``)."""
    ids = {frames.message(n).frame_id: n for n in MESSAGES}
    rows: dict[str, dict[str, list]] = {n: {"t": [], "rx": [], "values": []} for n in MESSAGES}
    counts = {"other": 0, "refused": 0}
    try:
        reader = can.LogReader(str(log))
    except (ValueError, OSError) as exc:  # an extension python-can reads no log from, or an unreadable file
        raise InputError(f"cannot read {log}: {exc}") from None
    try:
        for m in reader:
            name = ids.get(m.arbitration_id) if not (m.is_extended_id or m.is_remote_frame or m.is_error_frame) \
                else None
            if name is None:
                counts["other"] += 1
                continue
            try:  # every signal the DBC has, the E2E header's too (cantools' decoding, scaled)
                values = frames.message(name).decode(bytes(m.data), decode_choices=False)
            except Exception:  # a frame too short for its message: no signal can be read from it
                counts["refused"] += 1
                continue
            r = rows[name]
            r["t"].append(float(m.timestamp))
            r["rx"].append(1 if m.is_rx else 0)
            r["values"].append(values)
    except (ValueError, OSError, struct.error) as exc:
        raise InputError(f"{log} is not a readable frame log: {exc}") from None
    finally:
        stop = getattr(reader, "stop", None)
        if stop:
            stop()
    if not any(r["t"] for r in rows.values()):
        raise InputError(f"{log} holds no frame of the DBC ({', '.join(MESSAGES)})")
    return rows, counts
