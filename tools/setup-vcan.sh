#!/usr/bin/env bash
# Create and raise a virtual SocketCAN interface vcan0 on a Linux machine whose kernel has CAN.
# Needs root. Afterwards `mrseat hil run` (--bus auto) uses vcan0; candump vcan0 shows the frames.
set -euo pipefail
IF="${1:-vcan0}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
if ! $SUDO modprobe vcan 2>/dev/null; then
  echo "setup-vcan: 'modprobe vcan' failed: this kernel has no vcan module (no CAN support)." >&2
  echo "setup-vcan: run the HIL in-process (mrseat hil run --bus virtual) or in a QEMU guest." >&2
  exit 1
fi
if ! ip link show "$IF" >/dev/null 2>&1; then
  $SUDO ip link add dev "$IF" type vcan
fi
$SUDO ip link set up "$IF"
ip -details link show "$IF"
