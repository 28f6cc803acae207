"""The STM32G474 image's bounds for a safety review: time of the complete period, stack, flash and RAM.

    python -m tools.stm32_bounds [--image ELF] [--doc docs/target.md]

Builds the image (``cmake --preset stm32g474``'s configuration, in a temporary folder) unless ``--image`` is
given, then prints three tables (and with ``--doc`` writes them into the page between its markers):

- **Time**: the ECU vector sequence (``tests/vectors/ecu_frames.csv``: 1200 periods of the shipped chain in
  the closed loop on the tractor floor, the image's configuration, faults and recoveries included) run on
  the emulated part (:mod:`mrseat.fw.pil`); every instruction of every TIM6 interrupt is decoded (capstone) and charged its
  worst case on the Cortex-M4 (Arm's Cortex-M4 TRM, instruction timing) -- ALU and multiplies (long ones too)
  1 cycle, divides 12, loads and stores 2 (LDRD/STRD 3) and 1 where the TRM lets a single load or store
  pipeline behind the one before it (not after a store with a register offset, not when its address
  registers are the previous load's result), LDM/STM/PUSH/POP 1 + registers, a taken branch
  1 + 3 (the pipeline refilled, its worst), PC loaded from memory + 3 -- plus the memory system: code and
  data in CCM SRAM and SRAM have no wait state (the linker script puts the step's code in CCM SRAM), a data
  load from flash 4 wait states (170 MHz, range 1 boost, with no credit for the ART cache), a peripheral access 3
  (the AHB-APB bridge, an assumption on the safe side), and exception entry 12 and return 10 cycles. The sum
  over a period is that period's bound; the table gives the worst over all periods, in cycles and in us at
  170 MHz, and the CPU load at 2 kHz. It bounds the paths the sequences run (every law branch, fault,
  recovery and frame kind of the vectors), not paths no input reaches: a measured bound, as the M4
  instruction counts of ``target_cost`` are.
- **Stack**: the call graph of the linked image, from its code (capstone: every ``bl``/``b.w`` to a function,
  its pushes and ``sub sp``), so library code and what the compiler inlined count exactly; the worst chain
  from TIM6's handler plus the 32-byte exception frame (no FPU context: soft-float), on top of the worst chain
  from ``main`` (the interrupt can come at any point of it), against the linker script's stack
  (``MRS_STACK``). Recursion or an indirect call in a chain is refused: the bound would not hold. The
  compiler's ``-fstack-usage`` files (the link-time code generation's, ``lto-ltrans*.su``, and the startup
  file's) are read to cross-check the functions they cover.
- **Memory**: flash, RAM (data, bss, stack) and CCM SRAM (the step's code) of the image, and per module (the
  image is link-time optimised: a module's flash is that of its functions as linked, each with what the link
  inlined into it, and its constants).
"""
from __future__ import annotations

import argparse
import re
import shutil
import statistics
import sys
import tempfile
from pathlib import Path

from mrseat.errors import MrseatError
from mrseat.fw import pil
from tools import target_cost, vectors

REPO = Path(__file__).resolve().parents[1]
CPU_HZ = 170e6
PERIOD_US = 500.0
FLASH_WS = 4
PERIPH_WS = 3
ENTRY, EXIT = 12, 10
REFILL = 3
EXC_FRAME = 32  # bytes: r0-r3, r12, lr, pc, xpsr
BEGIN, END = "<!-- stm32-bounds: begin (python -m tools.stm32_bounds --doc docs/target.md) -->", \
    "<!-- stm32-bounds: end -->"


class BoundsError(MrseatError):
    """A bound that cannot be given (one line)."""


def memory(elf: Path) -> dict:
    """Bytes of flash (everything loaded from it), RAM (SRAM: data, bss, stack) and CCM SRAM (the step's code)."""
    segs, _, _ = pil.elf_layout(Path(elf))
    flash = sum(len(d) for p, _v, d, _m in segs if pil.FLASH <= p < pil.FLASH + pil.FLASH_SIZE)
    ram = sum(m for _p, v, _d, m in segs if pil.SRAM <= v < pil.SRAM + pil.SRAM_SIZE)
    ccm = sum(m for _p, v, _d, m in segs if pil.CCM <= v < pil.CCM + pil.CCM_SIZE)
    return {"flash": flash, "ram": ram, "ccm": ccm}


def _code(elf: Path):
    """(read(addr, n) over the image's loaded bytes at their run addresses, symbols, function sizes)."""
    segs, syms, funcs = pil.elf_layout(Path(elf))
    spans = [(v, d) for _p, v, d, _m in segs if d]

    def read(addr: int, n: int) -> bytes:
        for v, d in spans:
            if v <= addr and addr + n <= v + len(d):
                return d[addr - v:addr - v + n]
        raise BoundsError(f"no code at 0x{addr:08x}")
    return read, syms, funcs


def _disasm():
    import capstone  # the disassembler: an optional dependency (pip install .[pil]), needed only here

    md = capstone.Cs(capstone.CS_ARCH_ARM, capstone.CS_MODE_THUMB | capstone.CS_MODE_MCLASS)
    md.detail = True
    return md, capstone


def call_graph(elf: Path) -> dict[str, dict]:
    """Per function of the image: its own stack [bytes] (pushes, ``sub sp``, ``vpush``), the functions it calls
    or tail-calls, and what makes its stack unbounded (an indirect call, a frame sized at run time) or False."""
    read, syms, funcs = _code(elf)
    md, cs = _disasm()
    # an assembly routine (libgcc's __aeabi_ldivmod) has no size: it ends where the next function starts
    starts = sorted({syms[n] & ~1 for n in funcs})
    funcs = {n: (sz or next((a for a in starts if a > (syms[n] & ~1)), syms[n] & ~1) - (syms[n] & ~1))
             for n, sz in funcs.items()}
    by_addr = {syms[n] & ~1: n for n in funcs if funcs[n]}
    graph = {}
    for name, size in funcs.items():
        if not size:
            continue
        start = syms[name] & ~1
        own, calls, indirect = 0, set(), False
        if name.endswith("_veneer"):  # a linker stub between flash and CCM SRAM: ldr.w pc, [pc, #0]; .word target
            tgt = int.from_bytes(read(start + 4, 4), "little")
            graph[name] = {"own": 0, "calls": {by_addr.get(tgt & ~1, f"0x{tgt:x}")}, "indirect": False}
            continue
        for ins in md.disasm(read(start, size), start):
            m, ops = ins.mnemonic, ins.op_str
            if m in ("push", "push.w", "stmdb") and (m != "stmdb" or ops.startswith("sp!")):
                own += 4 * (ops.count(",") + 1) if "-" not in ops else 4 * _reg_count(ops)
            elif m in ("vpush", "vpush.64"):
                own += 8 * _reg_count(ops)
            elif re.match(r"subw?(\.w)?$", m) and re.match(r"sp, (sp, )?#", ops):
                own += int(ops.split("#")[1], 0)
            elif m.startswith(("sub", "add", "mov")) and ops.startswith("sp,") and "#" not in ops:
                indirect = "a stack frame sized at run time"  # sp from a register: a VLA or alloca
            elif m in ("bl", "blx") and ops.startswith("#"):
                tgt = int(ops[1:], 0)
                calls.add(by_addr.get(tgt & ~1, f"0x{tgt:x}"))
            elif m == "blx" and not ops.startswith("#"):
                indirect = "an indirect call"
            elif m in ("b", "b.w") and ops.startswith("#"):
                tgt = int(ops[1:], 0)
                if not start <= tgt < start + size and (tgt & ~1) in by_addr:  # a tail call
                    calls.add(by_addr[tgt & ~1])
        graph[name] = {"own": own, "calls": calls, "indirect": indirect}
    return graph


def _reg_count(ops: str) -> int:
    """Registers in a register list such as ``{r4, r5, r6, r7, lr}`` or ``{d8-d11}``."""
    n = 0
    for part in ops.strip("{} ").split(","):
        part = part.strip()
        if "-" in part:
            a, b = part.split("-")
            n += int(re.sub(r"\D", "", b)) - int(re.sub(r"\D", "", a)) + 1
        elif part:
            n += 1
    return n


def worst_chain(graph: dict, root: str) -> tuple[int, list[str]]:
    """The deepest stack from ``root`` [bytes] and its chain; refuses recursion and indirect calls."""
    memo: dict[str, tuple[int, list[str]]] = {}

    def walk(f: str, path: tuple) -> tuple[int, list[str]]:
        if f in path:
            raise BoundsError(f"recursion: {' -> '.join(path + (f,))}")
        if f not in graph:
            raise BoundsError(f"{' -> '.join(path + (f,))}: a call to code with no symbol")
        if graph[f]["indirect"]:
            raise BoundsError(f"{' -> '.join(path + (f,))}: {graph[f]['indirect']}, unbounded")
        if f in memo:
            return memo[f]
        best = (0, [])
        for c in sorted(graph[f]["calls"]):
            d, ch = walk(c, path + (f,))
            best = max(best, (d, ch))
        memo[f] = (graph[f]["own"] + best[0], [f] + best[1])
        return memo[f]
    return walk(root, ())


def stack_usage_files(build: Path) -> dict[str, int]:
    """The compiler's own figures (``-fstack-usage``): function -> bytes, where a .su file was written (the
    link's code generation writes ``lto-ltrans*.su`` beside the image: board.cmake)."""
    out = {}
    for su in build.rglob("*.su"):
        for line in su.read_text().splitlines():
            parts = line.split("\t")
            if len(parts) >= 2:
                out[parts[0].rsplit(":", 1)[-1]] = max(out.get(parts[0].rsplit(":", 1)[-1], 0), int(parts[1]))
    return out


def compared_with_compiler(su: dict[str, int], graph: dict) -> tuple[int, list[str]]:
    """(how many of the image's functions the compiler's figures ``su`` cover, those whose compiler figure is
    above the code's). A clone the compiler names ``sample_in.constprop`` is ``sample_in.constprop.0`` in the
    image."""
    covered, above = 0, []
    for f, node in graph.items():
        n = su.get(f, su.get(re.sub(r"\.\d+$", "", f)))
        if n is not None:
            covered += 1
            if n > node["own"]:
                above.append(f"{f} ({n} vs {node['own']})")
    return covered, above


def modules(map_file: Path) -> dict[str, tuple[int, int]]:
    """Flash and RAM per module of the image, from its map (:func:`tools.target_cost.map_sizes`, with the port's
    sources: the link-time-optimised code is attributed by function, each holding what the link inlined)."""
    port = REPO / "firmware" / "port"
    return target_cost.map_sizes(map_file, (port / "stm32g4", port / "common"))


def stack(elf: Path) -> dict:
    """The worst stack of the image (the module docstring) against ``MRS_STACK``."""
    graph = call_graph(elf)
    isr, isr_chain = worst_chain(graph, "TIM6_DAC_IRQHandler")
    main, main_chain = worst_chain(graph, "main")
    _, syms, _ = pil.elf_layout(Path(elf))
    size = syms["__stack_top"] - syms["__stack_limit"]
    worst = main + EXC_FRAME + isr
    return {"isr": isr, "isr_chain": isr_chain, "main": main, "main_chain": main_chain, "worst": worst,
            "stack": size, "graph": graph}


class CycleModel:
    """The per-instruction worst-case cycles of the module docstring, charged as the emulator runs."""

    def __init__(self, emu):
        self.md, self.cs = _disasm()
        self.emu = emu
        self.cache: dict[int, tuple] = {}
        self.cycles = 0
        self.prev = None  # (address, size, base cost, branch)

    def _decode(self, uc, address, size):
        ins = next(self.md.disasm(bytes(uc.mem_read(address, size)), address), None)
        if ins is None:
            raise BoundsError(f"cannot decode the instruction at 0x{address:08x}")
        m = ins.mnemonic.split(".")[0]
        ops = ins.op_str
        single = m in ("ldr", "ldrb", "ldrh", "ldrsb", "ldrsh", "str", "strb", "strh")
        regs = re.findall(r"\b(r\d+|sb|sl|fp|ip|sp|lr)\b", ops)
        # the registers forming the address, and what a load writes; a store with a register offset
        # does not let the next one pipeline (TRM)
        addr_regs = set(re.findall(r"\b(?:r\d+|sb|sl|fp|ip|sp)\b", ops[ops.find("["):])) if "[" in ops else set()
        dest = regs[0] if (single and m.startswith("ldr") and regs) else None
        no_follow = m.startswith("str") and "[" in ops and re.search(r"\[\w+, (r\d+|sb|sl|fp|ip)", ops) is not None
        branch = m in ("b", "bl", "bx", "blx", "cbz", "cbnz", "tbb", "tbh") or (
            m in ("pop", "ldm", "ldmia") and "pc" in ops) or (m.startswith("ldr") and ops.startswith("pc"))
        if m in ("sdiv", "udiv"):
            base = 12
        elif m in ("ldrd", "strd"):
            base = 3
        elif m.startswith(("ldr", "str", "ldrex", "strex")):
            base = 2
        elif m in ("push", "pop", "ldm", "ldmia", "ldmdb", "stm", "stmia", "stmdb"):
            base = 1 + _reg_count(ops[ops.index("{"):]) if "{" in ops else 2
        elif m in ("dsb", "isb", "dmb"):
            base = 4
        elif m in ("mrs", "msr"):
            base = 2
        else:
            base = 1
        return (size, base, branch, single, addr_regs, dest, no_follow)

    def on_code(self, uc, address, size, user):
        d = self.cache.get(address)
        if d is None:
            d = self.cache[address] = self._decode(uc, address, size)
        cost = d[1]
        if self.prev is not None:
            pa, pd = self.prev
            if pd[2] and address != pa + pd[0]:  # the branch was taken: the pipeline refilled
                cost += REFILL
            elif d[3] and pd[3] and not pd[6] and (pd[5] is None or pd[5] not in d[4]):
                cost = 1  # pipelined behind the load or store before it
        self.cycles += cost
        self.prev = (address, d)

    def on_read(self, uc, access, address, size, value, user):
        """Unicorn's memory-read hook: a data load from flash waits ``FLASH_WS`` cycles."""
        if pil.FLASH <= address < pil.FLASH + pil.FLASH_SIZE:
            self.cycles += FLASH_WS

    def on_periph(self, address):
        self.cycles += PERIPH_WS


def timing(elf: Path) -> dict:
    """Worst and median cycles of a period over the vector sequence and the shipped scenario's periods."""
    import unicorn  # the emulator's hook constants: an optional dependency, needed only here

    emu = pil.EmulatedEcu(elf)
    model = CycleModel(emu.emu)
    uc = emu.emu.uc
    uc.hook_add(unicorn.UC_HOOK_CODE, model.on_code)
    # the read hook over flash only: unicorn 2.1.4 (not 2.1.0) mis-executes a Thumb beq.w under a read hook
    # on every address; flash is the only region with wait states anyway
    uc.hook_add(unicorn.UC_HOOK_MEM_READ, model.on_read, begin=pil.FLASH, end=pil.FLASH + pil.FLASH_SIZE - 1)
    emu.emu.on_access = model.on_periph
    per = []
    for row in vectors.read_ecu():
        for cid, data, ext, rtr in row["frames"]:
            emu.rx(cid, data, ext, rtr)
        model.cycles, model.prev = 0, None
        cur, _ = emu.period()
        if cur is None:
            raise BoundsError("a vector period sent no CURRENT frame on the emulated part")
        per.append(model.cycles + ENTRY + EXIT)
    return {"periods": len(per), "worst": max(per), "median": statistics.median(per),
            "worst_us": max(per) / CPU_HZ * 1e6, "load": max(per) / CPU_HZ / (PERIOD_US * 1e-6)}


def render(mem: dict, st: dict, tm: dict, mods: dict | None) -> str:
    """The three tables (Markdown)."""
    lines = ["| time of the complete period (TIM6 interrupt) | value |", "|---|---|",
             f"| periods measured (ECU vector sequence) | {tm['periods']} |",
             f"| worst case | {tm['worst']} cycles = {tm['worst_us']:.2f} us at 170 MHz |",
             f"| median | {tm['median']:.0f} cycles = {tm['median'] / CPU_HZ * 1e6:.2f} us |",
             f"| CPU load at 2 kHz (worst period) | {100 * tm['load']:.2f} % |", "",
             "| stack | bytes |", "|---|---|",
             f"| worst chain from main | {st['main']} ({' > '.join(st['main_chain'])}) |",
             f"| exception frame (no FPU context) | {EXC_FRAME} |",
             f"| worst chain from TIM6_DAC_IRQHandler | {st['isr']} ({' > '.join(st['isr_chain'])}) |",
             f"| worst in all | **{st['worst']}** of the linker script's {st['stack']} |", "",
             "| memory | bytes |", "|---|---|",
             f"| flash (code, constants, the CCM code's load image) | {mem['flash']} |",
             f"| RAM (data, bss, stack) | {mem['ram']} |",
             f"| CCM SRAM (the control step's code, copied at reset) | {mem['ccm']} |"]
    if mods:
        lines += ["", "| module | flash | RAM |", "|---|---|---|"]
        lines += [f"| {k} | {f} | {r} |" for k, (f, r) in sorted(mods.items(), key=lambda kv: -kv[1][0])]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.stm32_bounds", description=__doc__.splitlines()[0])
    ap.add_argument("--image", type=Path, default=None, help="the image (default: build one in a temporary folder)")
    ap.add_argument("--doc", type=Path, default=None, help="write the tables into this page between its markers")
    a = ap.parse_args(argv)
    for tool in ("arm-none-eabi-gcc", "cmake"):
        if a.image is None and shutil.which(tool) is None:
            print(f"error: {tool} not found (apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi cmake)",
                  file=sys.stderr)
            return 2
    try:
        with tempfile.TemporaryDirectory(prefix="mrs-g4-") as tmp:
            elf = a.image or pil.build_image(Path(tmp), REPO)
            mem, st, tm = memory(elf), stack(elf), timing(elf)
            map_file = Path(str(elf) + ".map")
            mods = modules(map_file) if map_file.is_file() else None
            su = stack_usage_files(elf.parent)
    except (BoundsError, pil.PilError, target_cost.CostError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    # the code's figure is the one used; the compiler's may only be smaller (it leaves out what its own
    # pushes of the callee-saved registers in a shrink-wrapped path do not reach)
    _, mismatch = compared_with_compiler(su, st["graph"])
    table = render(mem, st, tm, mods)
    print(table)
    if mismatch:
        print(f"error: -fstack-usage is larger than the code's figure for {', '.join(mismatch[:6])}",
              file=sys.stderr)
        return 1
    if st["worst"] > st["stack"]:
        print(f"error: the worst stack ({st['worst']} bytes) exceeds the linker script's {st['stack']}", file=sys.stderr)
        return 1
    if a.doc is not None:
        text = a.doc.read_text() if a.doc.is_file() else ""
        if BEGIN not in text or END not in text:
            print(f"error: {a.doc} has no stm32-bounds markers", file=sys.stderr)
            return 1
        head, rest = text.split(BEGIN, 1)
        a.doc.write_text(head + BEGIN + "\n" + table + "\n" + END + rest.split(END, 1)[1])
        print(f"wrote the tables into {a.doc}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
