"""Run one command in a QEMU guest whose kernel has CAN: a real SocketCAN ``vcan0`` for the HIL.

This machine's kernel has no CAN. This module boots a Debian kernel in
``qemu-system-x86_64`` under software emulation (TCG, ``-nic none``) with:

- a kernel from ``apt-get download linux-image-<version>-amd64`` (not installed: unpacked into a
  cache folder) and ``busybox-static``;
- an initramfs, written here (newc cpio), that loads virtio, 9p, can, can-raw and vcan (the
  order from each module's ``depends=`` field), mounts this machine's root read-only over 9p,
  with its ``/tmp`` and the output folder writable (9p, shared with the host), brings up
  ``vcan0``, runs the command chrooted into the host root, and powers off;
- timeouts on every step and a clear error when one fails.

    python -m tools.guest [--out DIR] [--timeout 600] -- COMMAND ...

The command runs with ``/out`` as the writable folder (the host's ``--out``) and its exit status
is reported back. DOMAIN.md section 6 says what is known to work.
"""
from __future__ import annotations

import argparse
import gzip
import io
import lzma
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from mrseat.errors import MrseatError

MODULES = ("virtio_pci", "9pnet_virtio", "9p", "can_raw", "vcan")
KERNEL_META = "linux-image-amd64"


class GuestError(MrseatError):
    """A step of the guest run failed; the message says which and why."""


def _run(cmd, timeout, what, cwd=None):
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=cwd)
    except FileNotFoundError:
        raise GuestError(f"{what}: {cmd[0]} is not installed") from None
    except subprocess.TimeoutExpired:
        raise GuestError(f"{what}: timed out after {timeout} s") from None
    if r.returncode != 0:
        raise GuestError(f"{what} failed ({r.returncode}): {(r.stderr or r.stdout).strip()[-500:]}")
    return r.stdout


def cache_dir() -> Path:
    return Path(os.environ.get("MRS_GUEST_CACHE", Path.home() / ".cache" / "mrseat-guest"))


def fetch(cache: Path, timeout: float = 600) -> tuple[Path, Path, str]:
    """Download and unpack the kernel and busybox into ``cache``; returns (kernel root, busybox, version)."""
    cache.mkdir(parents=True, exist_ok=True)
    debs = cache / "debs"
    debs.mkdir(exist_ok=True)
    dep = _run(["apt-cache", "depends", KERNEL_META], 60, "apt-cache depends linux-image-amd64")
    m = re.search(r"Depends: (linux-image-[0-9][^\s]*)", dep)
    if not m:
        raise GuestError("cannot find the kernel package linux-image-amd64 depends on (run apt-get update)")
    kpkg = m.group(1)
    version = kpkg[len("linux-image-"):]
    for pkg in (kpkg, "busybox-static"):
        if not list(debs.glob(f"{pkg}_*.deb")):
            _run(["apt-get", "download", pkg], timeout, f"apt-get download {pkg}", cwd=debs)
    kroot = cache / f"kernel-{version}"
    if not (kroot / "boot").is_dir():
        _run(["dpkg-deb", "-x", str(next(debs.glob(f"{kpkg}_*.deb"))), str(kroot)], 300, "unpacking the kernel")
    bbroot = cache / "busybox"
    if not (bbroot / "bin" / "busybox").is_file():
        _run(["dpkg-deb", "-x", str(next(debs.glob("busybox-static_*.deb"))), str(bbroot)], 60, "unpacking busybox")
    return kroot, bbroot / "bin" / "busybox", version


def module_order(kroot: Path, version: str, wanted=MODULES) -> list[Path]:
    """The module files to load, dependencies first (from each module's depends= field)."""
    base = kroot / "lib" / "modules" / version / "kernel"
    files = {p.name.split(".ko")[0].replace("-", "_"): p for p in base.rglob("*.ko*")}
    order: list[Path] = []

    def deps(p: Path) -> list[str]:
        data = p.read_bytes()
        if p.suffix == ".xz":
            data = lzma.decompress(data)
        elif p.suffix == ".zst":
            raise GuestError(f"{p.name}: zstd-compressed modules are not supported")
        m = re.search(rb"depends=([^\0]*)\0", data)
        return [d.replace("-", "_") for d in m.group(1).decode().split(",") if d] if m else []

    def need(name: str):
        p = files.get(name)
        if p is None:
            raise GuestError(f"kernel module {name} not found in {base} (built in, or another kernel?)")
        for d in deps(p):
            need(d)
        if p not in order:
            order.append(p)

    for w in wanted:
        need(w)
    return order


def _cpio_newc(entries) -> bytes:
    """A newc cpio archive of (name, mode, data or None for a directory, link target or None)."""
    out = io.BytesIO()
    ino = 1

    def hdr(name, mode, size, nlink=1):
        nonlocal ino
        h = "070701" + "".join(f"{v:08X}" for v in (ino, mode, 0, 0, nlink, 0, size, 0, 0, 0, 0, len(name) + 1, 0))
        ino += 1
        return h.encode() + name.encode() + b"\0"

    def pad(n):
        out.write(b"\0" * ((4 - n % 4) % 4))

    for name, mode, data, link in entries:
        payload = link.encode() if link is not None else (data or b"")
        h = hdr(name, mode, len(payload), 2 if data is None and link is None else 1)
        out.write(h)
        pad(len(h))
        out.write(payload)
        pad(len(payload))
    h = hdr("TRAILER!!!", 0, 0)
    out.write(h)
    pad(len(h))
    return out.getvalue()


INIT = r"""#!/bin/sh
export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
for m in $(cat /modules.list); do insmod "/lib/modules/$m" || { echo "GUEST-ERROR insmod $m"; poweroff -f; }; done
mount -t 9p -o trans=virtio,version=9p2000.L,ro,msize=262144,cache=loose hostroot /host || { echo "GUEST-ERROR mount host root"; poweroff -f; }
mount -t proc proc /host/proc
mount -t sysfs sys /host/sys
mount -t devtmpfs dev /host/dev
mount -t 9p -o trans=virtio,version=9p2000.L,msize=262144 hosttmp /host/tmp || { echo "GUEST-ERROR mount /tmp"; poweroff -f; }
if [ "@OUTSHARE@" = "1" ]; then
  mount -t 9p -o trans=virtio,version=9p2000.L,msize=262144 out /host/@OUTMNT@ || { echo "GUEST-ERROR mount out"; poweroff -f; }
fi
ip link add dev vcan0 type vcan && ip link set up vcan0 || { echo "GUEST-ERROR vcan0"; poweroff -f; }
echo "GUEST-VCAN0-UP"
cat /cmd.sh > /host/tmp/mrseat-guest-cmd.sh
chroot /host /bin/sh /tmp/mrseat-guest-cmd.sh
echo "GUEST-EXIT $?"
sync
poweroff -f
"""


def build_initramfs(busybox: Path, modules: list[Path], command: str, cwd: str, out_mount: str,
                    out_share: bool = True) -> bytes:
    entries = [(d, 0o040755, None, None) for d in ("bin", "lib", "lib/modules", "proc", "sys", "dev", "host")]
    entries.append(("bin/busybox", 0o100755, busybox.read_bytes(), None))
    for a in ("sh", "mount", "insmod", "ip", "cat", "echo", "poweroff", "chroot", "sleep", "ls", "mkdir", "sync"):
        entries.append((f"bin/{a}", 0o120777, None, "busybox"))
    for m in modules:
        entries.append((f"lib/modules/{m.name}", 0o100644, m.read_bytes(), None))
    entries.append(("modules.list", 0o100644, "\n".join(m.name for m in modules).encode() + b"\n", None))
    init = INIT.replace("@OUTMNT@", out_mount).replace("@OUTSHARE@", "1" if out_share else "0")
    entries.append(("init", 0o100755, init.encode(), None))
    script = (f"cd {shlex.quote(cwd)} || exit 125\n"
              "export HOME=/tmp MPLCONFIGDIR=/tmp/mrseat-guest-mpl PYTHONDONTWRITEBYTECODE=1 MRS_IN_GUEST=1 "
              "NUMBA_DISABLE_JIT=1\n"
              f"{command}\n")
    entries.append(("cmd.sh", 0o100644, script.encode(), None))
    return gzip.compress(_cpio_newc(entries), mtime=0)


def run(command: list[str], out: Path, cwd: Path | None = None, timeout: float = 900, memory_mb: int = 2048,
        cache: Path | None = None) -> tuple[int, str]:
    """Boot, run ``command`` (chrooted into this machine's root, vcan0 up), power off.

    ``out`` is shared writable; inside the guest it is mounted at the same absolute path, so the
    command can write to it by its host path. Returns (exit status, console text)."""
    if shutil.which("qemu-system-x86_64") is None:
        raise GuestError("qemu-system-x86_64 is not installed (apt-get install qemu-system-x86)")
    out = Path(out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    kroot, busybox, version = fetch(cache or cache_dir())
    mods = module_order(kroot, version)
    cwd = str((cwd or Path.cwd()).resolve())
    # the host's /tmp is shared writable (a clone or the output folder may live there); the output
    # folder gets its own share only when it lies outside /tmp
    out_in_tmp = str(out).startswith("/tmp/")
    img = build_initramfs(busybox, mods, " ".join(shlex.quote(c) for c in command), cwd, str(out).lstrip("/"),
                          out_share=not out_in_tmp)
    with tempfile.TemporaryDirectory() as td:
        initrd = Path(td) / "initramfs.gz"
        initrd.write_bytes(img)
        # -cpu max: TCG then offers AVX2 and FMA like this host, so glibc picks the same libm variants and
        # float results match the host bit for bit (with the default CPU, exp() differed in the last bit)
        qemu = ["qemu-system-x86_64", "-cpu", "max", "-m", str(memory_mb), "-smp", "1", "-nic", "none", "-nographic",
                "-no-reboot", "-kernel", str(kroot / "boot" / f"vmlinuz-{version}"), "-initrd", str(initrd),
                "-append", "console=ttyS0 quiet panic=-1",
                "-virtfs", "local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap",
                "-virtfs", "local,path=/tmp,mount_tag=hosttmp,security_model=none,multidevs=remap"]
        if not out_in_tmp:
            qemu += ["-virtfs", f"local,path={out},mount_tag=out,security_model=none,multidevs=remap"]
        try:
            r = subprocess.run(qemu, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired as exc:
            raise GuestError(f"the guest did not finish within {timeout} s; last output: "
                             f"{(exc.stdout or b'')[-800:]!r}") from None
    console = r.stdout + r.stderr
    err = re.search(r"GUEST-ERROR ([^\r\n]*)", console)
    if err:
        raise GuestError(f"guest set-up failed: {err.group(1)}")
    m = re.search(r"GUEST-EXIT (\d+)", console)
    if "GUEST-VCAN0-UP" not in console or not m:
        raise GuestError("the guest did not reach the command; console: " + console[-1500:])
    return int(m.group(1)), console


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.guest", description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("guest-out"), help="writable folder shared with the guest")
    ap.add_argument("--timeout", type=float, default=900)
    ap.add_argument("command", nargs=argparse.REMAINDER, help="-- COMMAND ARGS...")
    a = ap.parse_args(argv)
    cmd = a.command[1:] if a.command[:1] == ["--"] else a.command
    if not cmd:
        ap.error("give the command after --")
    try:
        status, console = run(cmd, a.out, timeout=a.timeout)
    except GuestError as exc:
        print(f"mrseat guest: error: {exc}", file=sys.stderr)
        return 2
    sys.stdout.write(console)
    return status


if __name__ == "__main__":
    sys.exit(main())
