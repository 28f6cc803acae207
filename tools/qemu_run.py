"""Run a Cortex-M ELF of the QEMU board port in qemu-system-arm; QEMU's exit status is the program's.

    python tools/qemu_run.py --machine mps2-an386 [--timeout 600] [--trace LOG --trace-range LO..HI] -- ELF [ARGS...]

ctest uses it as the cross-compiling emulator (firmware/port/mps2-an386/CMakeLists.txt), so the C test
programs run on the emulated target with their arguments: QEMU passes them over semihosting
(``-semihosting-config enable=on,target=native,arg=...``) and the program's stdio, files included, goes
through semihosting to this machine. Stand-alone, stdlib only (no installed package needed).

Every QEMU started here has ``-nic none``, no display, no monitor and no serial port. Arguments must not
contain spaces (the semihosting command line is split at spaces); such an argument is refused.

``--trace LOG`` adds ``-d exec,nochain -accel tcg,one-insn-per-tb=on`` (QEMU >= 8.1) or
``-singlestep`` (older), so QEMU logs one line per executed instruction, limited with ``-dfilter`` to the
address range given: tools/target_cost.py counts instructions from it.
"""
from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys

MACHINES = ("mps2-an386", "microbit")


def qemu_version(qemu: str) -> tuple[int, int]:
    out = subprocess.run([qemu, "--version"], capture_output=True, text=True, check=True).stdout
    m = re.search(r"version (\d+)\.(\d+)", out)
    return (int(m.group(1)), int(m.group(2))) if m else (0, 0)


def command(machine: str, elf: str, args: list[str], qemu: str = "qemu-system-arm", trace: str | None = None,
            trace_range: str | None = None) -> list[str]:
    """The qemu-system-arm command line for ELF with ARGS."""
    if machine not in MACHINES:
        raise ValueError(f"unknown machine {machine!r} (one of {', '.join(MACHINES)})")
    for a in [elf, *args]:
        if " " in a or "\t" in a:
            raise ValueError(f"argument {a!r} contains a space, which the semihosting command line cannot carry")
    sh = "enable=on,target=native," + ",".join("arg=" + a.replace(",", ",,") for a in [elf, *args])
    cmd = [qemu, "-M", machine, "-nic", "none", "-display", "none", "-monitor", "none", "-serial", "null",
           "-semihosting-config", sh, "-kernel", elf]
    if trace is not None:
        cmd += ["-d", "exec,nochain", "-D", trace]
        cmd += ["-accel", "tcg,one-insn-per-tb=on"] if qemu_version(qemu) >= (8, 1) else ["-singlestep"]
        if trace_range:
            cmd += ["-dfilter", trace_range]
    return cmd


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--machine", required=True, choices=MACHINES)
    ap.add_argument("--qemu", default="qemu-system-arm")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds before QEMU is stopped (exit 124)")
    ap.add_argument("--trace", default=None, help="write an instruction trace to this file")
    ap.add_argument("--trace-range", default=None, help="address range for the trace, LO..HI (hex with 0x)")
    ap.add_argument("elf")
    ap.add_argument("args", nargs=argparse.REMAINDER)
    a = ap.parse_args(argv)
    args = a.args[1:] if a.args[:1] == ["--"] else a.args
    if shutil.which(a.qemu) is None:
        print(f"qemu_run: {a.qemu} not found (apt-get install qemu-system-arm)", file=sys.stderr)
        return 127
    try:
        cmd = command(a.machine, a.elf, args, a.qemu, a.trace, a.trace_range)
    except ValueError as e:
        print(f"qemu_run: {e}", file=sys.stderr)
        return 2
    try:
        r = subprocess.run(cmd, stdin=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, timeout=a.timeout)
    except subprocess.TimeoutExpired:
        print(f"qemu_run: {a.elf} did not finish within {a.timeout:g} s", file=sys.stderr)
        return 124
    for line in r.stderr.splitlines():  # mps2-an386's on-board Ethernet has no peer by design (-nic none)
        if not line.endswith("has no peer"):
            print(line, file=sys.stderr)
    return r.returncode


if __name__ == "__main__":
    sys.exit(main())
