"""MISRA C:2012 check of the firmware with cppcheck's misra addon, against a committed deviations list.

    python -m tools.misra_check [--deviations firmware/misra-deviations.txt] [--cppcheck cppcheck]

Runs ``cppcheck --addon=misra --std=c99 --platform=arm32-wchar_t4`` over ``firmware/src``,
``firmware/generated`` and every ``firmware/port/*`` (headers through ``-I``), then matches each
finding (rule, file) against ``firmware/misra-deviations.txt``: ``RULE PATH-GLOB REASON``. Exit
status 1 and a list when any finding is not covered by a deviation, or when a deviation has no
reason; deviations that cover nothing are reported (so the list can shrink) but do not fail.
cppcheck's own checks (``uninitvar``, ``nullPointer``, ...) are findings too. The MISRA rule texts are
not shipped with cppcheck (they are licensed), so messages name the rule number only.
"""
from __future__ import annotations

import argparse
import fnmatch
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from mrseat.errors import MrseatError

REPO = Path(__file__).resolve().parents[1]
FIRMWARE = REPO / "firmware"


@dataclass
class Deviation:
    rule: str
    glob: str
    reason: str
    used: int = 0


@dataclass
class Finding:
    path: str
    line: int
    rule: str
    message: str


class MisraError(MrseatError, RuntimeError):
    pass


def load_deviations(path: Path) -> list[Deviation]:
    out = []
    for n, ln in enumerate(path.read_text().splitlines(), 1):
        ln = ln.strip()
        if not ln or ln.startswith("#"):
            continue
        parts = ln.split(None, 2)
        if len(parts) < 3 or not parts[2].strip():
            raise MisraError(f"{path}:{n}: a deviation needs RULE PATH-GLOB REASON")
        if not re.fullmatch(r"\d+\.\d+|[A-Za-z]\w*", parts[0]):
            raise MisraError(f"{path}:{n}: {parts[0]!r} is not a MISRA rule number or a cppcheck id")
        out.append(Deviation(parts[0], parts[1], parts[2]))
    return out


def run_cppcheck(cppcheck: str = "cppcheck") -> list[Finding]:
    sources = [FIRMWARE / "src", FIRMWARE / "generated"] + sorted(p for p in (FIRMWARE / "port").iterdir() if p.is_dir())
    incs = [FIRMWARE / "include", FIRMWARE / "generated"] + sorted(p for p in (FIRMWARE / "port").iterdir() if p.is_dir())
    cmd = [cppcheck, "--addon=misra", "--std=c99", "--platform=arm32-wchar_t4", "-q", "--inline-suppr",
           "--template={file}\t{line}\t{id}\t{message}", *[f"-I{p}" for p in incs], *map(str, sources)]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO)
    if r.returncode != 0:
        raise MisraError(f"cppcheck failed ({r.returncode}): {r.stderr[-2000:]}")
    findings = []
    for ln in r.stderr.splitlines():
        parts = ln.split("\t")
        if len(parts) != 4:
            continue
        path = Path(parts[0])
        rel = (path if path.is_absolute() else REPO / path).resolve().relative_to(REPO).as_posix()
        rule = parts[2].replace("misra-c2012-", "")
        findings.append(Finding(rel, int(parts[1]) if parts[1].isdigit() else 0, rule, parts[3]))
    if not findings and "misra" not in " ".join(cmd):
        raise MisraError("cppcheck produced no output")
    return findings


def check(findings: list[Finding], devs: list[Deviation]) -> list[Finding]:
    """The findings no deviation covers (each deviation counts what it covers)."""
    bad = []
    for f in findings:
        d = next((d for d in devs if d.rule == f.rule and fnmatch.fnmatch(f.path, d.glob)), None)
        if d is None:
            bad.append(f)
        else:
            d.used += 1
    return bad


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.misra_check", description=__doc__.splitlines()[0])
    ap.add_argument("--deviations", type=Path, default=FIRMWARE / "misra-deviations.txt")
    ap.add_argument("--cppcheck", default="cppcheck")
    a = ap.parse_args(argv)
    if shutil.which(a.cppcheck) is None:
        print(f"error: {a.cppcheck} not found (apt-get install cppcheck)", file=sys.stderr)
        return 2
    try:
        devs = load_deviations(a.deviations)
        findings = run_cppcheck(a.cppcheck)
    except (MisraError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    bad = check(findings, devs)
    for d in devs:
        print(f"deviation {d.rule:6s} {d.glob:36s} covers {d.used:3d} finding(s)")
        if d.used == 0:
            print("  note: covers nothing now; it can be removed")
    for f in bad:
        print(f"{f.path}:{f.line}: {f.rule}: {f.message}  -- not covered by a deviation", file=sys.stderr)
    print(f"{len(findings)} finding(s), {len(findings) - len(bad)} covered by {len(devs)} deviation(s), "
          f"{len(bad)} new")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
