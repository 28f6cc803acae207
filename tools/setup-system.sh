#!/usr/bin/env bash
# Install the system packages mrseat needs, only those that are missing.
# Debian/Ubuntu (apt-get); needs root or sudo when something is missing.
#   cmake, gcc     build the firmware and the cffi extension during pip install
#   python3-venv   the project's virtual environment (.venv)
#   gcc-arm-none-eabi, libnewlib-arm-none-eabi
#                  the cross-compile gate for Cortex-M4/M0+ (tests/test_cross.py)
#   clang, libclang-rt-14-dev
#                  the libFuzzer target (tests/test_fuzz.py)
#   qemu-system-arm, cppcheck
#                  the on-target tests and cost (tests/test_target.py), the MISRA check
#   qemu-system-x86
#                  the SocketCAN guest (tests/test_guest.py, python -m mrseat.hil.guest)
set -euo pipefail

need=()
command -v cmake >/dev/null 2>&1 || need+=(cmake)
command -v gcc >/dev/null 2>&1 || need+=(gcc)
command -v make >/dev/null 2>&1 || need+=(make)
command -v arm-none-eabi-gcc >/dev/null 2>&1 || need+=(gcc-arm-none-eabi libnewlib-arm-none-eabi)
command -v clang >/dev/null 2>&1 || need+=(clang)
command -v qemu-system-x86_64 >/dev/null 2>&1 || need+=(qemu-system-x86)
command -v qemu-system-arm >/dev/null 2>&1 || need+=(qemu-system-arm)
command -v cppcheck >/dev/null 2>&1 || need+=(cppcheck)
if ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  need+=(libclang-rt-14-dev)
fi
python3 -c 'import venv, ensurepip' >/dev/null 2>&1 || need+=(python3-venv)
python3 -c 'import sysconfig, os, sys; sys.exit(0 if os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h")) else 1)' \
  >/dev/null 2>&1 || need+=(python3-dev)

if [ ${#need[@]} -eq 0 ]; then
  exit 0
fi
echo "setup-system: installing ${need[*]}" >&2
if ! command -v apt-get >/dev/null 2>&1; then
  echo "setup-system: missing ${need[*]} and no apt-get here; install them with your package manager" >&2
  exit 1
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${need[@]}"
