#!/usr/bin/env bash
# Install the system packages a layer of mrseat needs, only those that are missing.
#
#   tools/setup-system.sh core    what pip install and `make demo` need: cmake, a C compiler (gcc or cc),
#                                 make, Python's venv and headers
#   tools/setup-system.sh test    core, and what the whole test suite and CI run:
#     gcc-arm-none-eabi, libnewlib-arm-none-eabi   the cross-compile gate for Cortex-M4/M0+
#     clang, libclang-rt-14-dev                    the libFuzzer target
#     qemu-system-arm, cppcheck                    the on-target tests and cost, the MISRA check
#     qemu-system-x86                              the SocketCAN guest (python -m tools.guest)
#     rt-tests                                     the real-time bench's machine baseline (oslat, cyclictest)
#     chromium, chromium-driver                    the headless browser the live view's test drives
#
# Debian/Ubuntu: apt-get install --no-install-recommends --no-upgrade (nothing already installed is
# upgraded). As root it installs; otherwise it asks before using sudo (and, without a terminal to ask
# on, prints the command and stops). Without apt-get it names what is missing and stops.
set -euo pipefail

layer="${1:-core}"
case "$layer" in
  core|test) ;;
  *) echo "setup-system: unknown layer '$layer' (core or test)" >&2; exit 2 ;;
esac

need=()
command -v cmake >/dev/null 2>&1 || need+=(cmake)
{ command -v cc >/dev/null 2>&1 || command -v gcc >/dev/null 2>&1; } || need+=(gcc)
command -v make >/dev/null 2>&1 || need+=(make)
python3 -c 'import venv, ensurepip' >/dev/null 2>&1 || need+=(python3-venv)
python3 -c 'import sysconfig, os, sys; sys.exit(0 if os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h")) else 1)' \
  >/dev/null 2>&1 || need+=(python3-dev)
if [ "$layer" = test ]; then
  command -v arm-none-eabi-gcc >/dev/null 2>&1 || need+=(gcc-arm-none-eabi libnewlib-arm-none-eabi)
  command -v clang >/dev/null 2>&1 || need+=(clang)
  command -v qemu-system-x86_64 >/dev/null 2>&1 || need+=(qemu-system-x86)
  command -v qemu-system-arm >/dev/null 2>&1 || need+=(qemu-system-arm)
  command -v cppcheck >/dev/null 2>&1 || need+=(cppcheck)
  command -v oslat >/dev/null 2>&1 || need+=(rt-tests)
  command -v chromium >/dev/null 2>&1 || need+=(chromium)
  command -v chromedriver >/dev/null 2>&1 || need+=(chromium-driver)
  if ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
    need+=(libclang-rt-14-dev)
  fi
fi

if [ ${#need[@]} -eq 0 ]; then
  exit 0
fi
cmd="apt-get install -y -qq --no-install-recommends --no-upgrade ${need[*]}"
if ! command -v apt-get >/dev/null 2>&1; then
  echo "setup-system: the $layer layer needs ${need[*]} (Debian package names) and there is no apt-get here;" \
       "install them with your package manager" >&2
  exit 1
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if [ -t 0 ]; then
    read -r -p "setup-system: install ${need[*]} with: sudo $cmd ? [y/N] " answer
    case "$answer" in y|Y|yes) ;; *) echo "setup-system: not installed; run it yourself: sudo $cmd" >&2; exit 1 ;; esac
  else
    echo "setup-system: the $layer layer needs ${need[*]}; run: sudo apt-get update && sudo $cmd" >&2
    exit 1
  fi
  SUDO="sudo"
fi
echo "setup-system: installing ${need[*]} ($layer layer)" >&2
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO $cmd
