"""Measure the firmware on the emulated targets: instructions per step, flash and RAM per module.

    python -m tools.target_cost [--build-type Release] [--work DIR] [--doc docs/target.md]

For Cortex-M4 (QEMU mps2-an386) and Cortex-M0+ (the ARMv6-M build, run on QEMU's Cortex-M0 microbit):

1. configures and builds the QEMU board port (``-DMRS_BOARD=qemu -DMRS_BUILD_TESTS=ON``) with the
   arm-none-eabi toolchain file;
2. runs the C test program on the shared vector files in QEMU with an instruction trace
   (``tools/qemu_run.py --trace``: one log line per executed instruction, limited to the firmware's
   code and the libgcc/libc routines it calls) and counts the instructions between the program's
   ``mrs_mark_begin()`` and ``mrs_mark_end()`` calls, i.e. per sample of:

   - ``ecu``: the complete control period, ``mrs_ecu_rx`` of the SENSOR frame (E2E check, decode,
     conversions) + ``mrs_ecu_period`` (sample, supervisor, absolute-motion estimate, hysteresis
     observer, the image's comfort law, limiter, analytic inverse, driver-lag inverse, CURRENT frame), on
     ``tests/vectors/ecu_frames.csv`` (a closed loop with dropped, corrupted and repeated frames);
   - ``ecu-lookup``: the same period with the lookup-compiled ANFIS in the inverse's slot,
     on ``ecu_frames_lookup.csv``;
   - ``ecu-force``: ``mrs_ecu_rx`` of the FORCE frame (E2E check, decode, the supervisor's range checks
     of force and seat acceleration), every 20 periods (100 Hz), taken after the period's current is
     out (ecu.h), on the same run;
   - ``ecu-status``: ``mrs_ecu_status``, the STATUS frame due every 200 periods (a 10 Hz diagnostic
     built outside the control step, see ecu.h), on the same run;
   - ``controller``: ``mrs_controller_step`` alone, on ``controller_adrc.csv`` (sensor faults injected),
     and the same with the PID law (``controller_pid.csv``): the law's share of the step;
   - ``anfis``: one evaluation of the compiled ANFIS inverse (32 rules), on ``anfis_default.csv``;
   - ``lookup``: one evaluation of the lookup-compiled loop-trained ANFIS inverse (``mrs_lookup_inverse``:
     the envelope inputs' two divisions and the bilinear table), on ``lookup_default.csv``;

   "typical" is the median over the samples, "worst" the maximum;
3. reads the image's linker map (``mrseat_mps2.elf.map``) for flash (.text, .rodata, .data image) and
   static RAM (.data, .bss) per module, and runs the image for its stack high-water mark.

Prints one table per target and, with ``--doc``, writes them into docs/target.md between the
``<!-- target-cost:begin -->`` and ``<!-- target-cost:end -->`` markers. Counts are exact and
repeatable for the same compiler and inputs (QEMU counts instructions, not cycles; on a real M4 most
take one cycle, loads two, and a 64-bit division in libgcc tens).
Budgets: 32 KiB flash including tables, 2 KiB RAM (issue 6); 1 000 instructions for the control period
(``mrs_ecu_period``: the sample to the CURRENT frame), 250 for the reception of one SENSOR frame (form,
E2E Profile 1, the E2E state machine, decode: issue 18) and 250 for one lookup ANFIS evaluation
(issue 17). Issue 6 had 1 000 for reception and period together; with the receiver of issue 18 (about 90
instructions more per frame) that sum is about 1 100 in the worst single-frame period, which is why the
two are budgeted apart: a port can take frames in its CAN receive interrupt as they arrive and keep the
control tick to the period (ecu.h).
"""
from __future__ import annotations

import argparse
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from mrseat.errors import MrseatError
from tools import firmware_size

REPO = Path(__file__).resolve().parents[1]
VECTORS = REPO / "tests" / "vectors"
QEMU_RUN = REPO / "tools" / "qemu_run.py"
TARGETS = {"cortex-m4": "mps2-an386", "cortex-m0plus": "microbit"}
# measured name -> (the test program's kind, vector file)
KINDS = {"ecu": ("ecu", "ecu_frames.csv"), "ecu-rx": ("ecu-rx", "ecu_frames.csv"),
         "ecu-control": ("ecu-control", "ecu_frames.csv"), "ecu-lookup": ("ecu", "ecu_frames_lookup.csv"),
         "ecu-lookup-control": ("ecu-control", "ecu_frames_lookup.csv"),
         "ecu-force": ("ecu-force", "ecu_frames.csv"),
         "ecu-status": ("ecu-status", "ecu_frames.csv"),
         "controller": ("controller", "controller_adrc.csv"),
         "controller-pid": ("controller", "controller_pid.csv"),
         "controller-comfort": ("controller", "controller_comfort.csv"),
         "controller-sky": ("controller", "controller_sky.csv"), "anfis": ("anfis", "anfis_default.csv"),
         "lookup": ("lookup", "lookup_default.csv")}
MAX_ROWS = {"anfis": 400, "controller": 1500, "controller-pid": 1500, "controller-comfort": 1500, "controller-sky": 1500,
             "lookup": 1500}  # the first rows only: shorter traces
BUDGET_INSTR, BUDGET_FLASH, BUDGET_RAM = 1000, 32 * 1024, 2 * 1024
BUDGET_LOOKUP = 250  # one evaluation of the lookup ANFIS inverse (issue 17)
BUDGET_RX_FRAME = 250  # the reception of one SENSOR frame (issue 18: form, E2E, state machine, decode)
ROWS = [  # (measured name, row label, budget)
    ("ecu-control", "control period (`ecu-control`, `mrs_ecu_period`: sample to CURRENT frame), the image's chain", BUDGET_INSTR),
    ("ecu-rx", "SENSOR reception (`ecu-rx`, `mrs_ecu_rx`: form, E2E, state machine, decode; periods with frames)",
     None),
    ("ecu", "complete step (`ecu`): reception + control period, in the tick as the QEMU port runs them",
     BUDGET_INSTR),
    ("ecu-lookup-control", "control period with the lookup ANFIS in the inverse's slot", BUDGET_INSTR),
    ("ecu-lookup", "complete step with the lookup ANFIS in the slot", BUDGET_INSTR),
    ("controller", "`mrs_controller_step`, ADRC", None),
    ("controller-pid", "`mrs_controller_step`, PID", None),
    ("controller-comfort", "`mrs_controller_step`, comfort law with the driver-lag inverse", None),
    ("controller-sky", "`mrs_controller_step`, adaptive skyhook (bands, end zone, mass scale), driver-lag inverse",
     None),
    ("ecu-force", "FORCE frame (100 Hz, after the current)", None),
    ("ecu-status", "STATUS frame (10 Hz, outside the step)", None),
    ("anfis", "ANFIS inverse, rules form (32 rules, the paper's network)", None),
    ("lookup", "ANFIS inverse, lookup form (`mrs_lookup_inverse`)", BUDGET_LOOKUP),
]
BEGIN, END = "<!-- target-cost:begin -->", "<!-- target-cost:end -->"


class CostError(MrseatError, RuntimeError):
    pass


@dataclass
class TargetCost:
    cpu: str
    machine: str
    counts: dict[str, list[int]] = field(default_factory=dict)
    modules: dict[str, tuple[int, int]] = field(default_factory=dict)  # name -> (flash, ram) bytes
    stack: int = 0
    top: dict[str, float] = field(default_factory=dict)  # per-function instructions per ecu step
    worst_fn: dict[str, int] = field(default_factory=dict)  # per-function instructions in the worst ecu step

    def per_frame(self, kind: str = "ecu-rx") -> list[float]:
        """A reception count per frame: each period's count over the frames it received (ecu_frames.csv)."""
        return [c / n for c, n in zip(self.counts[kind], sensor_frames_per_period())]

    def flash(self) -> int:
        return sum(f for f, _ in self.modules.values())

    def ram(self) -> int:
        return sum(r for _, r in self.modules.values()) + self.stack


def frames_per_period(vec_name: str = "ecu_frames.csv") -> list[int]:
    """How many SENSOR frames each period of the vector file delivers (0 for a period without one)."""
    rows = [ln.split(",") for ln in (VECTORS / vec_name).read_text().splitlines() if not ln.startswith("#")][1:]
    return [0 if r[0] == "-" else r[0].count("|") + 1 for r in rows]


def sensor_frames_per_period(vec_name: str = "ecu_frames.csv") -> list[int]:
    """How many SENSOR frames each period of the vector file delivers, for the periods with any."""
    return [n for n in frames_per_period(vec_name) if n > 0]


def _run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        raise CostError(f"{' '.join(map(str, cmd))} failed ({r.returncode}):\n{r.stdout[-2000:]}{r.stderr[-2000:]}")
    return r.stdout


def build(cpu: str, build_dir: Path, build_type: str) -> None:
    _run(["cmake", "-S", str(REPO), "-B", str(build_dir), f"-DCMAKE_TOOLCHAIN_FILE={REPO}/firmware/cmake/arm-none-eabi.cmake",
          f"-DMRS_CPU={cpu}", f"-DCMAKE_BUILD_TYPE={build_type}", "-DMRS_BOARD=qemu", "-DMRS_BUILD_TESTS=ON"])
    _run(["cmake", "--build", str(build_dir), "-j2"])


def symbols(elf: Path) -> dict[str, int]:
    out = _run(["arm-none-eabi-nm", str(elf)])
    syms = {}
    for ln in out.splitlines():
        parts = ln.split()
        if len(parts) == 3:
            syms[parts[2]] = int(parts[0], 16)
    return syms


_TRACE = re.compile(r"\[[0-9a-f]+/([0-9a-f]+)/[0-9a-f]+/[0-9a-f]+\]\s*(\S*)")


def count_between_marks(log: Path, begin: int, end: int) -> tuple[list[int], dict[str, int], dict[str, int]]:
    """Instructions executed between each begin mark and the next end mark; per function over all of
    them; and per function in the costliest (the first of them on a tie)."""
    counts, per_fn, worst = [], {}, {}
    n, cur = None, {}
    with open(log) as f:
        for line in f:
            m = _TRACE.search(line)
            if m is None:
                continue
            pc = int(m.group(1), 16)
            if pc == begin:
                n, cur = 0, {}
            elif pc == end:
                if n is not None:
                    if not counts or n > max(counts):
                        worst = cur
                    counts.append(n)
                n = None
            elif n is not None:
                n += 1
                fn = m.group(2)
                per_fn[fn] = per_fn.get(fn, 0) + 1
                cur[fn] = cur.get(fn, 0) + 1
    return counts, per_fn, worst


def trace_kind(machine: str, elf: Path, kind: str, work: Path) -> tuple[list[int], dict[str, int], dict[str, int]]:
    s = symbols(elf)
    for name in ("__mrs_text_start", "__mrs_text_end", "mrs_mark_begin", "mrs_mark_end"):
        if name not in s:
            raise CostError(f"{elf}: symbol {name} missing")
    log = work / f"trace-{machine}-{kind}.log"
    prog_kind, vec_name = KINDS[kind]
    vec = VECTORS / vec_name
    if kind in MAX_ROWS:  # a shortened copy: the comment and coefficient lines, the header, the first rows
        lines = vec.read_text().splitlines(keepends=True)
        head = next(i for i, ln in enumerate(lines) if not ln.startswith("#"))
        vec = work / vec_name
        vec.write_text("".join(lines[:head + 1 + MAX_ROWS[kind]]))
    # the firmware's code and the two marks alone (each a `bx lr`, side by side): not the test program's code
    # that the linker happens to put after them, which would count as the firmware's by where it lies
    begin, end = s["mrs_mark_begin"] & ~1, s["mrs_mark_end"] & ~1
    if not 0 < end - begin <= 0x10:
        raise CostError(f"{elf}: mrs_mark_begin and mrs_mark_end are not side by side ({begin:#x}, {end:#x})")
    rng = f"0x{s['__mrs_text_start']:x}..0x{s['__mrs_text_end']:x},0x{begin:x}..0x{end + 4:x}"
    r = subprocess.run([sys.executable, str(QEMU_RUN), "--machine", machine, "--trace", str(log), "--trace-range", rng,
                        "--", str(elf), prog_kind, str(vec)], capture_output=True, text=True, timeout=900)
    if r.returncode != 0 or " 0 failed" not in r.stdout:
        raise CostError(f"{kind} on {machine} did not pass:\n{r.stdout}{r.stderr}")
    counts, per_fn, worst = count_between_marks(log, s["mrs_mark_begin"] & ~1, s["mrs_mark_end"] & ~1)
    log.unlink()
    if not counts:
        raise CostError(f"{kind} on {machine}: no marked samples in the trace")
    return counts, per_fn, worst


_SECTION = re.compile(r"^ (\.[\w.$]+|COMMON)\s*(?:\n\s+|\s+)(0x[0-9a-f]+)\s+(0x[0-9a-f]+)\s+(\S.*)$", re.M)


def _module(src: str) -> str:
    """The module name of a map-file input: 'libmrs_firmware.a(adrc.c.obj)' -> 'adrc'."""
    m = re.search(r"\(([^)]+)\)$", src)
    name = m.group(1) if m else Path(src).name
    return re.sub(r"\.(c\.obj|c\.o|o|obj)$", "", name)


def map_sizes(map_file: Path, sources: tuple[Path, ...] = ()) -> dict[str, tuple[int, int]]:
    """Flash and static RAM bytes per module from a GNU ld map (only what the link kept). The sections of
    a unity-build object (CMake's unity_*_c.c.obj) and of a link-time-optimised one (``*.ltrans.o``, whose
    functions hold what the link inlined into them) are attributed to their modules by symbol, the core's
    and those of the ``sources`` folders (a board port's)."""
    syms = firmware_size.symbol_modules(extra=sources)
    text = map_file.read_text()
    at = text.find("Linker script and memory map")
    if at < 0:
        raise CostError(f"{map_file}: not a GNU ld map file")
    mods: dict[str, list[int]] = {}
    for sec, addr, size, src in _SECTION.findall(text[at:]):
        n = int(size, 16)
        if n == 0 or src.startswith("load address") or "linker stubs" in src:
            continue
        mod = _module(src.strip())
        if mod.startswith("unity_") or ".ltrans" in mod:
            mod = firmware_size.unity_module(sec, syms)
        f_r = mods.setdefault(mod, [0, 0])
        if sec.startswith((".text", ".rodata", ".isr_vector", ".ARM.exidx", ".ARM.extab")):  # not .ARM.attributes
            f_r[0] += n
        elif sec.startswith(".data"):
            f_r[0] += n
            f_r[1] += n
        elif sec.startswith((".bss", "COMMON")):
            f_r[1] += n
    return {k: (v[0], v[1]) for k, v in mods.items() if v[0] or v[1]}


def image_stack(machine: str, elf: Path) -> int:
    r = subprocess.run([sys.executable, str(QEMU_RUN), "--machine", machine, "--", str(elf)], capture_output=True,
                       text=True, timeout=300)
    m = re.search(r"stack peak bytes (\d+)", r.stdout + r.stderr)  # QEMU prints SYS_WRITE0 on stderr
    if r.returncode != 0 or m is None:
        raise CostError(f"the image did not run on {machine}:\n{r.stdout}{r.stderr}")
    return int(m.group(1))


def measure(cpu: str, work: Path, build_type: str) -> TargetCost:
    machine = TARGETS[cpu]
    b = work / f"build-{cpu}"
    build(cpu, b, build_type)
    tc = TargetCost(cpu, machine)
    tests = b / "firmware" / "tests" / "test_controllers.elf"
    for kind in KINDS:
        tc.counts[kind], per_fn, worst = trace_kind(machine, tests, kind, work)
        if kind == "ecu":
            tc.top = {k: v / len(tc.counts[kind]) for k, v in sorted(per_fn.items(), key=lambda kv: -kv[1])}
            tc.worst_fn = worst
    image = b / "firmware" / "port" / "mps2-an386" / "mrseat_mps2.elf"
    tc.modules = map_sizes(Path(str(image) + ".map"))
    tc.stack = image_stack(machine, image)
    return tc


def _group(mod: str) -> str:
    """A module of ours (firmware/src, firmware/generated, the port) or the toolchain's run-time library."""
    ours = {p.stem for d in ("src", "generated", "port/mps2-an386") for p in (REPO / "firmware" / d).glob("*.c")}
    return mod if mod in ours else "libgcc / libc"


def render(results: list[TargetCost], build_type: str, compiler: str) -> str:
    lines = [f"Measured by `python -m tools.target_cost` ({compiler}, CMAKE_BUILD_TYPE={build_type}, "
             "QEMU 7.2 instruction trace).", "",
             "Instructions per call (typical = median, worst = maximum over the vector file's samples):", "",
             "| measured | " + " | ".join(f"{r.cpu}, typical | worst" for r in results) + " | budget |",
             "|---|" + "---:|---:|" * len(results) + "---:|"]
    for k, label, budget in ROWS:
        cells = [f"{int(statistics.median(r.counts[k]))} | {max(r.counts[k])}" for r in results]
        lines.append(f"| {label} | " + " | ".join(cells) + f" | {budget or '-'} |")
    cells = [f"{statistics.median(r.per_frame()):.0f} | {max(r.per_frame()):.0f}" for r in results]
    lines.append("| SENSOR reception per frame received (a period with a replayed frame takes two) | "
                 + " | ".join(cells) + f" | {BUDGET_RX_FRAME} |")
    lines += ["", "A period that also takes a FORCE frame and builds a STATUS frame costs at most "
              + ", ".join(f"{max(r.counts['ecu']) + max(r.counts['ecu-force']) + max(r.counts['ecu-status'])} "
                          f"on {r.cpu}" for r in results)
              + " (the sum of the three worsts, a bound: only the step is on the sample-to-current path)."]
    lines += ["", "Where the complete step's instructions go (per step: the mean over the run, and in the worst step; "
              "the largest; the core is one translation unit on target, so a function's count includes what the "
              "compiler inlined into it):", "",
              "| function | " + " | ".join(f"{r.cpu}, mean | worst step" for r in results) + " |",
              "|---|" + "---:|---:|" * len(results)]
    names = list(results[0].top)[:12]
    names += [n for r in results for n in r.worst_fn if n not in names and r.worst_fn[n] > r.top.get(n, 0.0) + 20]
    for n in names:
        lines.append(f"| `{n}` | " + " | ".join(f"{r.top.get(n, 0.0):.0f} | {r.worst_fn.get(n, 0)}" for r in results)
                     + " |")
    lines += ["", "Flash and static RAM of the flashable image (`mrseat_mps2.elf`, from its map file), bytes:", "",
              "| module | " + " | ".join(f"{r.cpu} flash | RAM" for r in results) + " |",
              "|---|" + "---:|---:|" * len(results)]
    groups: dict[str, dict[str, tuple[int, int]]] = {}
    for r in results:
        for mod, (f, ram) in r.modules.items():
            g = groups.setdefault(_group(mod), {})
            f0, r0 = g.get(r.cpu, (0, 0))
            g[r.cpu] = (f0 + f, r0 + ram)
    for g in sorted(groups, key=lambda k: (k == "libgcc / libc", -groups[k].get(results[0].cpu, (0, 0))[0])):
        lines.append(f"| {g} | " + " | ".join(f"{groups[g].get(r.cpu, (0, 0))[0]} | {groups[g].get(r.cpu, (0, 0))[1]}"
                                              for r in results) + " |")
    lines.append("| stack (high-water mark) | " + " | ".join(f"- | {r.stack}" for r in results) + " |")
    lines.append("| **total** | " + " | ".join(f"**{r.flash()}** | **{r.ram()}**" for r in results) + " |")
    lines.append("| budget | " + " | ".join(f"{BUDGET_FLASH} | {BUDGET_RAM}" for _ in results) + " |")
    return "\n".join(lines) + "\n"


def write_readme(readme: Path, table: str) -> None:
    text = readme.read_text()
    a, b = text.find(BEGIN), text.find(END)
    if a < 0 or b < a:
        raise CostError(f"{readme}: markers {BEGIN} ... {END} not found")
    readme.write_text(text[:a + len(BEGIN)] + "\n" + table + text[b:])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.target_cost", description=__doc__.splitlines()[0])
    ap.add_argument("--build-type", default="Release", help="CMAKE_BUILD_TYPE of the measured build")
    ap.add_argument("--work", type=Path, default=None, help="build folder (default: a temporary one)")
    ap.add_argument("--cpu", choices=list(TARGETS), action="append", help="only this target (repeatable)")
    ap.add_argument("--doc", "--readme", dest="readme", type=Path, default=None,
                    help="write the tables into this page (docs/target.md) between its target-cost markers")
    a = ap.parse_args(argv)
    for tool in ("arm-none-eabi-gcc", "qemu-system-arm", "cmake"):
        if shutil.which(tool) is None:
            print(f"error: {tool} not found (apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi "
                  "qemu-system-arm cmake)", file=sys.stderr)
            return 2
    cpus = a.cpu or list(TARGETS)
    with tempfile.TemporaryDirectory(prefix="mrs-cost-") as tmp:
        work = a.work or Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        try:
            results = [measure(cpu, work, a.build_type) for cpu in cpus]
        except (CostError, subprocess.TimeoutExpired) as e:
            print(f"error: {e}", file=sys.stderr)
            return 1
    compiler = _run(["arm-none-eabi-gcc", "--version"]).splitlines()[0]
    table = render(results, a.build_type, compiler)
    print(table)
    if a.readme is not None:
        try:
            write_readme(a.readme, table)
        except CostError as e:
            print(f"error: {e}", file=sys.stderr)
            return 1
        print(f"wrote the tables into {a.readme}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
