"""Check and measure the cross-compiled firmware core.

    python -m tools.firmware_size BUILD_DIR [--nm arm-none-eabi-nm] [--size arm-none-eabi-size]

For every object of the ``mrs_firmware`` library in BUILD_DIR:

- fails (exit 1) if any object references a soft-float or soft-double helper
  (``__aeabi_f*``, ``__aeabi_d*``, or the libgcc ``__*sf*``/``__*df*`` family):
  the core must contain no floating point;
- prints text / data / bss bytes per module (the object's file name) and the total. A unity-build
  object (the cross build compiles the core as one translation unit) is split back into its modules by
  its sections (-ffunction-sections -fdata-sections: one section per function and object).
"""
from __future__ import annotations

import argparse
import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SOFT_FLOAT = re.compile(r"^(__aeabi_[fd]\w*|__\w*(sf|df)\w*\d?)$")


def objects(build: Path) -> list[Path]:
    """The object files of the mrs_firmware library target (``.o`` or ``.obj``)."""
    return sorted(p for p in build.rglob("*") if p.suffix in (".o", ".obj") and "mrs_firmware.dir" in p.as_posix())


def undefined_symbols(nm: str, obj: Path) -> list[str]:
    out = subprocess.run([nm, "-u", str(obj)], capture_output=True, text=True, check=True).stdout
    return [ln.split()[-1] for ln in out.splitlines() if ln.strip()]


# a definition at file scope: a function, an array, an initialised or a plain object (`static T name;`)
_DEF = re.compile(r"^(?!typedef\b|return\b|extern\b)[A-Za-z_][\w \t*]*?\b([A-Za-z_]\w*)\s*[(\[=;]", re.M)
# main is in .text.startup.main
_SEC_SYMBOL = re.compile(r"^\.(?:text(?:\.startup)?|rodata|data\.rel\.ro\.local|data\.rel\.ro|data|bss)\.(\w+)")


def symbol_modules(repo: Path = REPO, extra: tuple[Path, ...] = ()) -> dict[str, str]:
    """Which module defines each top-level function or object of the firmware core: the sources of
    firmware/src and firmware/generated, the static inline functions of firmware/include/mrs, and the ``*.c``
    files of the ``extra`` folders (a board port's)."""
    out: dict[str, str] = {}
    files = [*(repo / "firmware" / "src").glob("*.c"), *(repo / "firmware" / "generated").glob("*.c"),
             *(repo / "firmware" / "include" / "mrs").glob("*.h"), *(f for d in extra for f in Path(d).glob("*.c"))]
    for f in sorted(files):
        for name in _DEF.findall(f.read_text()):
            out.setdefault(name, f.stem)
    return out


def unity_module(section: str, syms: dict[str, str]) -> str:
    """The module of a section of the unity object (one translation unit of the whole core, compiled
    with -ffunction-sections -fdata-sections): '.text.mrs_adrc_update' -> 'adrc'; a section of no known
    symbol (string literals, the unity file's own) -> 'unity (shared)'."""
    m = _SEC_SYMBOL.match(section)
    if m is None:
        return "unity (shared)"
    name = re.sub(r"\.(part|constprop|isra|cold)(\.\d+)?$", "", m.group(1))
    return syms.get(name, "unity (shared)")


def _unity_sizes(size: str, obj: Path) -> list[tuple[str, int, int, int]]:
    out = subprocess.run([size, "-A", str(obj)], capture_output=True, text=True, check=True).stdout
    syms = symbol_modules()
    mods: dict[str, list[int]] = {}
    for ln in out.splitlines():
        parts = ln.split()
        if len(parts) != 3 or not parts[1].isdigit() or not parts[0].startswith("."):
            continue
        sec, n = parts[0], int(parts[1])
        kind = 0 if sec.startswith((".text", ".rodata")) else 1 if sec.startswith(".data") else \
            2 if sec.startswith(".bss") else None
        if kind is None or n == 0:
            continue
        mods.setdefault(unity_module(sec, syms), [0, 0, 0])[kind] += n
    return [(m, t, d, b) for m, (t, d, b) in sorted(mods.items())]


def sizes(size: str, objs: list[Path]) -> list[tuple[str, int, int, int]]:
    rows = []
    plain = [o for o in objs if not o.name.startswith("unity_")]
    for o in objs:
        if o.name.startswith("unity_"):
            rows += _unity_sizes(size, o)
    if plain:
        out = subprocess.run([size, "-B", *map(str, plain)], capture_output=True, text=True, check=True).stdout
        for ln in out.splitlines()[1:]:
            parts = ln.split()
            text, data, bss = int(parts[0]), int(parts[1]), int(parts[2])
            name = Path(parts[-1]).name.split(".")[0]
            rows.append((name, text, data, bss))
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("build", type=Path)
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    ap.add_argument("--size", default="arm-none-eabi-size")
    a = ap.parse_args(argv)
    objs = objects(a.build)
    if not objs:
        print(f"error: no firmware objects under {a.build}", file=sys.stderr)
        return 2
    bad = []
    for o in objs:
        for sym in undefined_symbols(a.nm, o):
            if SOFT_FLOAT.match(sym):
                bad.append(f"{o.name}: {sym}")
    rows = sizes(a.size, objs)
    print(f"{'module':16s} {'text':>7s} {'data':>6s} {'bss':>6s}")
    for name, t, d, b in rows:
        print(f"{name:16s} {t:7d} {d:6d} {b:6d}")
    print(f"{'total':16s} {sum(r[1] for r in rows):7d} {sum(r[2] for r in rows):6d} {sum(r[3] for r in rows):6d}")
    if bad:
        print("error: soft-float helpers referenced (the core must be integer-only):\n  " + "\n  ".join(bad),
              file=sys.stderr)
        return 1
    print("no soft-float or soft-double helpers referenced")
    return 0


if __name__ == "__main__":
    sys.exit(main())
