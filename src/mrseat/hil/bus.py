"""The HIL's buses and frame logs: which python-can bus a run opens (``auto``: SocketCAN ``vcan0`` when it is up,
else the in-process ``virtual`` bus; any python-can interface by name), the frame logs it writes (python-can's
writers, by extension) and the frames' worst-case transmission time on the bus.
"""
from __future__ import annotations

import importlib.util
import math
import os
import time
from pathlib import Path

import can
from mrseat.errors import BusError, InputError
from mrseat.hil import busload

VCAN_HELP = ("set it up with: sudo modprobe vcan && sudo ip link add dev vcan0 type vcan && "
             "sudo ip link set up vcan0 (tools/setup-vcan.sh), or use -i virtual")


def vcan0_up() -> bool:
    try:
        return Path("/sys/class/net/vcan0/operstate").read_text().strip() in ("up", "unknown")
    except OSError:
        return False


def resolve_bus(bus: str, interface: str | None, channel: str | None, allow_lan: bool = False) -> tuple[str, str]:
    """(interface, channel) from python-can's ``-i`` / ``-c`` (``bus`` is the interface when ``interface``
    is None: ``auto`` takes SocketCAN vcan0 when it is up, else the in-process virtual bus). ``udp_multicast``
    is refused unless ``allow_lan``: it sends to the local network."""
    name = interface or bus
    if name == "auto":
        if channel:
            raise InputError("-c/--channel needs -i/--interface (auto picks vcan0 or the in-process bus itself)")
        return ("socketcan", "vcan0") if vcan0_up() else ("virtual", f"mrseat-{os.getpid()}-{time.monotonic_ns()}")
    if name == "virtual":
        return "virtual", channel or f"mrseat-{os.getpid()}-{time.monotonic_ns()}"
    if name == "socketcan":
        return "socketcan", channel or "vcan0"
    if name == "udp_multicast" and not allow_lan:
        # python-can's udp_multicast binds every interface and sends to the LAN: never by accident
        raise InputError("-i udp_multicast sends every frame to the local network (it binds all interfaces); "
                         "use virtual, socketcan or remote on 127.0.0.1, or give --allow-lan if that is meant")
    if name not in can.VALID_INTERFACES:
        raise InputError(f"unknown python-can interface {name!r}; use auto, virtual, socketcan or one of: "
                         + ", ".join(sorted(can.VALID_INTERFACES)))
    return name, channel or "0"


def log_channel(interface: str, channel: str) -> str:
    """The channel name a frame log records: the bus's own (vcan0, PCAN_USBBUS1, can0), or ``virtual`` for the
    in-process bus (its generated name would read as a channel number in BLF and ASC)."""
    return "virtual" if interface == "virtual" else str(channel)


def parse_bus_kwargs(items) -> dict:
    """``--bus-kwargs KEY=VALUE ...`` as python-can's command-line tools read them: ints, floats, True/False,
    else strings (e.g. ``fd=True data_bitrate=2000000 app_name=mrseat``)."""
    out = {}
    for item in items or []:
        key, sep, val = item.partition("=")
        if not sep or not key.isidentifier():
            raise InputError(f"--bus-kwargs takes KEY=VALUE, got {item!r}")
        for conv in (int, float):
            try:
                out[key] = conv(val)
                break
            except ValueError:
                pass
        else:
            out[key] = {"true": True, "false": False}.get(val.lower(), val)
        if isinstance(out[key], float) and not math.isfinite(out[key]):
            raise InputError(f"--bus-kwargs {item!r}: a number must be finite")
        if key in ("bitrate", "data_bitrate") and not (isinstance(out[key], int) and 1000 <= out[key] <= 8_000_000):
            raise InputError(f"--bus-kwargs {item!r}: a bit rate is a whole number of bit/s in 1000..8000000")
    return out


def check_log_paths(paths) -> list[Path]:
    """The frame logs asked for, each format known to python-can by its extension (checked before anything
    is opened: .blf, .asc, .log (candump), .csv, .trc, .txt, .db, .mf4)."""
    out = []
    for p in paths or []:
        p = Path(p)
        if p.suffix.lower() not in can.io.logger.MESSAGE_WRITERS:
            raise InputError(f"cannot log frames to {p}: unknown extension {p.suffix or '(none)'!r}; use "
                             + ", ".join(sorted(can.io.logger.MESSAGE_WRITERS)))
        if p.suffix.lower() == ".mf4" and importlib.util.find_spec("asammdf") is None:
            raise InputError(f"python-can writes {p.name} with asammdf: pip install -e '.[mdf]' (or log to .blf "
                             "and convert with mrseat hil mdf)")
        out.append(p)
    return out


def open_logs(paths) -> list:
    """python-can writers for ``paths`` (the format from each extension, :class:`can.Logger`)."""
    writers = []
    try:
        for p in paths or []:
            writers.append(can.Logger(str(p)))
    except Exception:
        for w in writers:
            w.stop()
        raise
    return writers


def open_bus(interface: str, channel: str, bitrate: float, receive_own_messages: bool = False,
             bus_kwargs: dict | None = None):
    """Open one python-can bus with a clear error where it cannot be had."""
    try:
        kw = {} if interface in ("virtual", "socketcan") else {"bitrate": int(bitrate)}
        kw.update(bus_kwargs or {})
        return can.Bus(interface=interface, channel=channel, receive_own_messages=receive_own_messages, **kw)
    except (OSError, can.CanError, ImportError, ValueError, TypeError) as exc:
        if interface == "socketcan":
            reason = str(exc)
            if "Address family not supported" in reason or "AF_CAN" in reason or "97" in reason:
                raise BusError(f"SocketCAN is not available: this kernel has no CAN support ({reason}); "
                               "run the HIL in the QEMU guest (issue 5) or " + VCAN_HELP) from None
            raise BusError(f"cannot open SocketCAN channel {channel}: {reason}; {VCAN_HELP}") from None
        raise BusError(f"cannot open python-can interface {interface!r} channel {channel!r}: {exc}") from None


def tx_delay(bitrate: float, n_frames: int = 2) -> float:
    """Worst-case transmission time of SENSOR + CURRENT [s] (FORCE goes after the command)."""
    return n_frames * busload.frame_bits(8) / bitrate


def open_node(iface, chan, bitrate, bus_kwargs, paths):
    """One node's bus (``iface``, ``chan`` at ``bitrate`` [bit/s], python-can's ``bus_kwargs``), then the logs at
    ``paths``; the bus is closed again if the logs fail."""
    bus = open_bus(iface, chan, bitrate, bus_kwargs=bus_kwargs)
    try:
        return bus, open_logs(paths)
    except Exception:
        bus.shutdown()
        raise


def open_pair(iface, chan, bitrate, bus_kwargs, paths):
    """The plant's and the ECU's bus (``iface``, ``chan`` at ``bitrate`` [bit/s], python-can's ``bus_kwargs``),
    then the logs at ``paths``; what was opened is closed again if a later one fails."""
    b_plant = open_bus(iface, chan, bitrate, bus_kwargs=bus_kwargs)
    try:
        b_ecu = open_bus(iface, chan, bitrate, bus_kwargs=bus_kwargs)
    except BusError:
        b_plant.shutdown()
        raise
    try:
        writers = open_logs(paths)
    except Exception:
        b_plant.shutdown()
        b_ecu.shutdown()
        raise
    return b_plant, b_ecu, writers
