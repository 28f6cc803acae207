"""The STM32G474 image in the loop: its ARM code run by an emulator, the peripherals it touches modelled at
their registers (processor in the loop, issue 30).

    emu = Stm32g4("build-stm32g474/firmware/mrseat_stm32g474.elf")   # reset: runs to main's idle loop
    emu.receive(0x110, data)              # a frame into FDCAN1's RX FIFO 0 (the filter decides, as the part's)
    sent = emu.period()                   # TIM6's interrupt: one mrs_ecu_service period; the frames it sent
    emu.current_code                      # DAC1's 12-bit reference, the coil current the driver is asked for

The code that runs is the image's own: the reset handler, the clock set-up, the FDCAN driver, the tick's
interrupt handler, the ECU. `unicorn <https://www.unicorn-engine.org>`_ executes it (QEMU's ARM core as a
library: the machine QEMU has no STM32G4 with FDCAN); the peripherals are Python models of the registers
this port uses, from RM0440 as ``firmware/port/stm32g4/regs.h`` states them:

- RCC: a ready flag follows its enable (HSE, PLL, LSI); the clock switch status follows the switch;
- FLASH, PWR, GPIOA, DAC1, TIM6, NVIC, SCB: registers that hold what is written (DAC1's DHR12R1 is the
  current reference, SCB_AIRCR's reset request resets the emulated part);
- FDCAN1: CCCR's INIT/CCE handshake, the 212-word message RAM, the standard filter list (the part's rule:
  the first matching element; no match, an extended or a remote frame: rejected as RXGFC says), RX FIFO 0
  with its fill level, get index and acknowledge, and its overflow (the frame lost, IR.RF0L), the TX FIFO with
  its put index and TXBAR, the protocol status (error passive, bus-off: :meth:`Stm32g4.bus_state`);
- IWDG: the key register and the reload; the counter runs down at 8 kHz of emulated time (the period's
  length each period) and a reset follows when it reaches 0 (:attr:`Stm32g4.watchdog_resets`);
- DWT: CYCCNT counts the instructions executed (the cycle bound is in :mod:`tools.stm32_bounds`).

Exception entry is modelled as a call: the tick's handler runs on the idle loop's stack with the return
address set to the idle loop's ``wfi`` (an AAPCS handler, as every Cortex-M4 handler is, needs nothing
else); the 32-byte exception frame the hardware would push is not written (the stack bound adds it).
Assumptions are named where they are made; the model refuses what it does not implement (an access to an
unmodelled peripheral stops the run with :class:`PilError`, never a silent zero).
"""
from __future__ import annotations

import struct
from dataclasses import dataclass, field
from pathlib import Path

from ..checkout import checkout
from ..errors import InputError

FLASH, FLASH_SIZE = 0x08000000, 512 * 1024
SRAM, SRAM_SIZE = 0x20000000, 96 * 1024
CCM, CCM_SIZE = 0x10000000, 32 * 1024
SRAMCAN, SRAMCAN_SIZE = 0x4000A400, 0x350
RF0SA, TBSA, ELEMENT = 0x0B0, 0x278, 72
TIM6_IRQ = 54
IWDG_HZ = 8000.0  # LSI 32 kHz / 4 (board.h MRS_BOARD_IWDG_PR)
WFI = b"\x30\xbf"  # Thumb WFI
#: periods a bus-off recovery takes: 128 x 11 recessive bits at 1 Mbit/s = 1.4 ms, within 3 periods of 500 us
RECOVERY_PERIODS = 3


class PilError(InputError):
    """The emulated image did something the models do not cover, or stopped (one line)."""


def _elf(path: Path):
    """(load segments [(paddr, bytes)], symbols {name: value}, function sizes {name: bytes}) of a 32-bit ARM ELF."""
    segs, syms, funcs = elf_layout(path)
    return [(paddr, data) for paddr, _vaddr, data, _memsz in segs if data], syms, funcs


def elf_layout(path: Path):
    """(load segments [(paddr, vaddr, bytes, memsz)], symbols {name: value}, function sizes {name: bytes}) of
    a 32-bit little-endian ARM ELF (:class:`PilError` if it is not one)."""
    try:
        b = Path(path).read_bytes()
    except OSError as exc:
        raise PilError(f"cannot read the image {path}: {exc.strerror}") from None
    if len(b) < 52 or b[:4] != b"\x7fELF" or b[4] != 1 or b[5] != 1 or struct.unpack_from("<H", b, 18)[0] != 40:
        raise PilError(f"{path}: not a 32-bit little-endian ARM ELF")
    phoff, shoff = struct.unpack_from("<II", b, 28)
    phentsize, phnum, shentsize, shnum = struct.unpack_from("<HHHH", b, 42)
    segs = []
    for k in range(phnum):
        p_type, off, vaddr, paddr, filesz, memsz = struct.unpack_from("<IIIIII", b, phoff + k * phentsize)
        if p_type == 1:
            segs.append((paddr, vaddr, b[off:off + filesz], memsz))
    sections = [struct.unpack_from("<IIIIIIIIII", b, shoff + k * shentsize) for k in range(shnum)]
    syms, funcs = {}, {}
    for sh in sections:
        if sh[1] == 2:  # SHT_SYMTAB
            strtab = sections[sh[6]]
            for j in range(sh[5] // 16):
                name, value, size, info, _other, _shndx = struct.unpack_from("<IIIBBH", b, sh[4] + 16 * j)
                s0 = strtab[4] + name
                nm = b[s0:b.index(b"\0", s0)].decode()
                if nm:
                    syms[nm] = value
                    if info & 0xF == 2:  # STT_FUNC
                        funcs[nm] = size
    return segs, syms, funcs


@dataclass
class Fdcan:
    """FDCAN1's registers and message RAM as far as the port uses them (the module docstring)."""

    ram: bytearray = field(default_factory=lambda: bytearray(SRAMCAN_SIZE))
    cccr: int = 0x1      # INIT after reset
    nbtp: int = 0
    rxgfc: int = 0
    txbc: int = 0
    ir: int = 0
    psr: int = 0x7       # LEC "no change"
    rx: list = field(default_factory=list)   # get indices of the elements held, oldest first
    rx_put: int = 0
    tx_put: int = 0
    sent: list = field(default_factory=list)  # (id, bytes) the port transmitted
    lost: int = 0
    rejected: int = 0
    bus_off: bool = False
    recovering: int = 0  # periods of the bus-off recovery left (128 x 11 recessive bits: 1.4 ms at 1 Mbit/s)

    def go_bus_off(self) -> None:
        """The transmit error counter passed 255: the controller leaves the bus and sets CCCR.INIT."""
        self.bus_off = True
        self.recovering = 0
        self.cccr |= 1
        self.ir |= 1 << 19

    def tick(self) -> None:
        """One period of emulated time: a recovery under way goes on, and ends after its length."""
        if self.bus_off and self.recovering:
            self.recovering -= 1
            if self.recovering == 0:
                self.bus_off = False

    def word(self, off: int) -> int:
        """The message RAM's 32-bit word at byte offset ``off``."""
        return struct.unpack_from("<I", self.ram, off)[0]

    def accept(self, can_id: int, extended: bool, remote: bool) -> bool:
        """Whether the part takes a frame with identifier ``can_id`` (``extended``: 29 bits, ``remote``: a remote
        frame): standard data frames through the standard filter list (RXGFC.LSS elements, the first match
        decides); the rest as RXGFC's ANFS/ANFE/RRFS/RRFE say (the port rejects them)."""
        if extended:
            return (self.rxgfc >> 2) & 3 in (0, 1) and not (remote and self.rxgfc & 1)
        if remote and self.rxgfc & 2:
            return False
        for k in range((self.rxgfc >> 16) & 0x1F):
            e = self.word(4 * k)
            sft, sfec, id1, id2 = e >> 30, (e >> 27) & 7, (e >> 16) & 0x7FF, e & 0x7FF
            hit = {0: id1 <= can_id <= id2, 1: can_id in (id1, id2), 2: (can_id & id2) == (id1 & id2)}.get(sft, False)
            if hit:
                if sfec != 1:
                    raise PilError(f"filter element {k}: SFEC {sfec} is not modelled (store in RX FIFO 0 is)")
                return True
        return (self.rxgfc >> 4) & 3 in (0, 1)

    def deliver(self, can_id: int, data: bytes, extended=False, remote=False) -> bool:
        """A frame off the bus (``can_id``, ``data`` bytes, ``extended``, ``remote``: as :meth:`accept`); False if
        the filter rejected it or RX FIFO 0 was full (lost, IR.RF0L)."""
        if self.cccr & 1 or self.bus_off:
            self.rejected += 1  # not on the bus: the frame never reaches the controller
            return False
        if not self.accept(can_id, extended, remote):
            self.rejected += 1
            return False
        if len(self.rx) >= 3:  # blocking mode (RXGFC.F0OM = 0): the new frame is lost
            self.ir |= 1 << 2
            self.lost += 1
            return False
        el = RF0SA + self.rx_put * ELEMENT
        r0 = ((can_id & 0x1FFFFFFF) | (1 << 30)) if extended else (can_id & 0x7FF) << 18
        r0 |= (1 << 29) if remote else 0
        struct.pack_into("<II", self.ram, el, r0, (len(data) & 0xF) << 16)
        self.ram[el + 8:el + 16] = bytes(data).ljust(8, b"\0")[:8]
        self.rx.append(self.rx_put)
        self.rx_put = (self.rx_put + 1) % 3
        self.ir |= 1
        return True

    def read(self, off: int) -> int:
        """The register at offset ``off`` from FDCAN1's base, as the part would return it."""
        if off == 0x018:
            return self.cccr
        if off == 0x01C:
            return self.nbtp
        if off == 0x044:
            return self.psr | ((1 << 7) if self.bus_off else 0)
        if off == 0x040:
            return 0xFF if self.bus_off else 0  # TEC: at its ceiling while bus-off
        if off == 0x050:
            return self.ir
        if off == 0x080:
            return self.rxgfc
        if off == 0x090:  # RXF0S: fill level, get index, full
            gi = self.rx[0] if self.rx else self.rx_put
            return len(self.rx) | (gi << 8) | (self.rx_put << 16) | ((1 << 24) if len(self.rx) == 3 else 0)
        if off == 0x098:
            return 0
        if off == 0x0C0:
            return self.txbc
        if off == 0x0C4:  # TXFQS: the bus takes every frame at once: 3 free, never full (bus-off: full)
            return (0 if self.bus_off else 3) | (self.tx_put << 16) | ((1 << 21) if self.bus_off else 0)
        raise PilError(f"FDCAN1 register 0x{off:03x} read: not modelled")

    def write(self, off: int, v: int) -> None:
        """The port writes ``v`` to the register at offset ``off``: what the part does with it."""
        if off == 0x018:
            init = v & 1
            if not init and self.bus_off and not self.recovering:
                self.recovering = RECOVERY_PERIODS  # it starts when software clears INIT (ISO 11898-1)
            self.cccr = (v & ~0x2) | ((v & 0x2) if init else 0)  # CCE only with INIT
        elif off == 0x01C:
            if not self.cccr & 2:
                raise PilError("NBTP written without CCCR.CCE: the part ignores it")
            self.nbtp = v
        elif off == 0x050:
            self.ir &= ~v  # write 1 to clear
        elif off == 0x080:
            self.rxgfc = v
        elif off == 0x094:  # RXF0A
            if not self.rx or self.rx[0] != (v & 7):
                raise PilError(f"RXF0A acknowledges element {v & 7}, the oldest is {self.rx[:1]}")
            self.rx.pop(0)
        elif off == 0x0C0:
            self.txbc = v
        elif off == 0x0CC:  # TXBAR: the element at the put index goes out
            if v != 1 << self.tx_put:
                raise PilError(f"TXBAR 0x{v:x} is not the put index's bit ({self.tx_put})")
            el = TBSA + self.tx_put * ELEMENT
            t0, t1 = struct.unpack_from("<II", self.ram, el)
            dlc = (t1 >> 16) & 0xF
            self.sent.append(((t0 >> 18) & 0x7FF, bytes(self.ram[el + 8:el + 8 + min(dlc, 8)])))
            self.tx_put = (self.tx_put + 1) % 3
        else:
            raise PilError(f"FDCAN1 register 0x{off:03x} written: not modelled")


class Stm32g4:
    """The image on an emulated STM32G474 (module docstring). ``period_us``: the emulated time a period takes
    for the watchdog [us]."""

    def __init__(self, elf: str | Path, period_us: float = 500.0):
        # unicorn only for the processor in the loop: an optional dependency (pip install .[pil])
        try:
            import unicorn  # the emulator: an optional dependency, needed only here
            from unicorn import arm_const  # (the same)
        except ImportError:
            raise PilError("the processor in the loop needs unicorn: pip install -e '.[pil]'") from None
        self.uc_mod, self.arm = unicorn, arm_const
        self.path = Path(elf)
        if not self.path.is_file():
            raise PilError(f"no image at {self.path}: build it with cmake --preset stm32g474 && "
                           f"cmake --build --preset stm32g474")
        self.segments, self.symbols, self.functions = _elf(self.path)
        self.period_us = float(period_us)
        #: instructions a period can take at most: one a cycle at 170 MHz (the Cortex-M4 retires no more)
        self.period_budget = int(170e6 * self.period_us * 1e-6)
        #: the core is stuck (a period that did not end within its budget): only the watchdog brings it back
        self.hung = False
        self.hangs = 0
        #: called with the address of every peripheral access (a cycle model's hook), or None
        self.on_access = None
        self.watchdog_resets = 0
        self.instructions = 0
        self.resets = 0
        self._reset()

    # ---- the part ----
    def _reset(self):
        u, a = self.uc_mod, self.arm
        uc = u.Uc(u.UC_ARCH_ARM, u.UC_MODE_THUMB | u.UC_MODE_MCLASS)
        uc.ctl_set_cpu_model(a.UC_CPU_ARM_CORTEX_M4)
        for base, size in ((FLASH, FLASH_SIZE), (SRAM, SRAM_SIZE), (CCM, CCM_SIZE), (0x48000000, 0x2000)):
            uc.mem_map(base, size)
        for paddr, data in self.segments:
            if not FLASH <= paddr < FLASH + FLASH_SIZE:
                raise PilError(f"a load segment at 0x{paddr:08x} is not in flash")
            uc.mem_write(paddr, data)
        self.regs: dict[int, int] = {}
        self.can = Fdcan()
        self.current_code = 0
        self.iwdg = {"running": False, "counter": 0.0, "reload": 0xFFF, "pr": 0}
        self._reset_request = False
        self.hung = False
        for base, size in ((0x40000000, 0x30000), (0x50000000, 0x2000), (0xE0000000, 0x100000)):
            # unicorn hands each callback the offset in its region: user data carries the region's base
            uc.mmio_map(base, size, self._mmio_read, base, self._mmio_write, base)
        uc.hook_add(u.UC_HOOK_CODE, self._count)
        self.uc = uc
        vt = bytes(uc.mem_read(FLASH, 4 * (16 + 102)))
        self.vectors = struct.unpack("<118I", vt)
        self.handler = self.vectors[16 + TIM6_IRQ]
        self.idle = self._find_wfi()
        uc.reg_write(a.UC_ARM_REG_SP, self.vectors[0])
        self._run(self.vectors[1], "the reset")
        self.resets += 1

    def _find_wfi(self) -> int:
        main = self.symbols.get("main")
        if main is None:
            raise PilError(f"{self.path}: no symbol main")
        # main runs from flash (stm32g474.ld), so its code is there before the reset; the initialisation the link
        # inlined into it comes before its idle loop
        code = bytes(self.uc.mem_read(main & ~1, max(2, self.functions.get("main", 0))))
        k = code.find(WFI)
        while k > 0 and k % 2:  # an instruction starts at an even address
            k = code.find(WFI, k + 1)
        if k < 0:
            raise PilError(f"{self.path}: no wfi in main (the idle loop)")
        return (main & ~1) + k

    def _count(self, uc, address, size, user):
        self.instructions += 1

    def _run(self, start: int, what: str, budget: int = 2_000_000) -> bool:
        """Run from ``start`` until the idle loop's wfi; False if ``budget`` instructions ran out first."""
        try:
            self.uc.emu_start(start | 1, self.idle, count=budget)
        except self.uc_mod.UcError as exc:
            pc = self.uc.reg_read(self.arm.UC_ARM_REG_PC)
            raise PilError(f"{what} stopped at 0x{pc:08x}: {exc}") from None
        pc = self.uc.reg_read(self.arm.UC_ARM_REG_PC)
        if self._reset_request:
            self._reset_request = False
            self._reset()
            return True
        return pc == self.idle

    # ---- peripherals ----
    def _mmio_read(self, uc, offset, size, user):
        addr = user + offset
        if self.on_access is not None:
            self.on_access(addr)
        if SRAMCAN <= addr < SRAMCAN + SRAMCAN_SIZE:
            o = addr - SRAMCAN
            return int.from_bytes(self.can.ram[o:o + size], "little")
        if 0x40006400 <= addr < 0x40006800:
            return self.can.read(addr - 0x40006400)
        if addr == 0x40021000:  # RCC_CR: a ready flag follows its enable
            v = self.regs.get(addr, 0x00000063)
            return v | ((v >> 2) & (1 << 10)) | ((v << 1) & (1 << 17)) | ((v << 1) & (1 << 25))
        if addr == 0x40021008:  # RCC_CFGR: SWS follows SW
            v = self.regs.get(addr, 0)
            return (v & ~0xC) | ((v & 3) << 2)
        if addr == 0x40021094:  # RCC_CSR: LSIRDY follows LSION; the reset flags
            v = self.regs.get(addr, 0)
            return (v & ~(1 << 29)) | ((v & 1) << 1) | ((1 << 29) if self.watchdog_resets else 0)
        if addr == 0x4000300C:  # IWDG_SR: updates done at once
            return 0
        if addr == 0xE0001004:
            return self.instructions & 0xFFFFFFFF
        if self._modelled(addr):
            return self.regs.get(addr, 0)
        raise PilError(f"read of 0x{addr:08x}: no model of that register")

    def _mmio_write(self, uc, offset, size, value, user):
        addr = user + offset
        if self.on_access is not None:
            self.on_access(addr)
        if SRAMCAN <= addr < SRAMCAN + SRAMCAN_SIZE:
            o = addr - SRAMCAN
            self.can.ram[o:o + size] = value.to_bytes(size, "little")
            return
        if 0x40006400 <= addr < 0x40006800:
            self.can.write(addr - 0x40006400, value)
            return
        if addr == 0x40003000:  # IWDG_KR
            if value == 0xCCCC:
                self.iwdg["running"] = True
                self.iwdg["counter"] = float(self.iwdg["reload"])
            elif value == 0xAAAA:
                self.iwdg["counter"] = float(self.iwdg["reload"])
            return
        if addr == 0x40003008:
            self.iwdg["reload"] = value & 0xFFF
        if addr == 0x50000808:  # DAC1_DHR12R1
            self.current_code = value & 0xFFF
        if addr == 0xE000ED0C and (value & 0xFFFF0004) == 0x05FA0004:
            self._reset_request = True
            self.uc.emu_stop()
        if not self._modelled(addr):
            raise PilError(f"write of 0x{value:x} to 0x{addr:08x}: no model of that register")
        self.regs[addr] = value

    @staticmethod
    def _modelled(addr: int) -> bool:
        return (0x40021000 <= addr < 0x40021100 or addr == 0x40022000 or 0x40007000 <= addr < 0x40007100
                or 0x40001000 <= addr < 0x40001400 or 0x40003000 <= addr < 0x40003014
                or 0x50000800 <= addr < 0x50000C00 or 0xE000E000 <= addr < 0xE000F000
                or 0xE0001000 <= addr < 0xE0001008)

    # ---- what the harness does ----
    def receive(self, can_id: int, data: bytes, extended: bool = False, remote: bool = False) -> bool:
        """A frame from the bus into FDCAN1: ``can_id``, ``data``, ``extended``, ``remote`` as
        :meth:`Fdcan.deliver` takes them."""
        return self.can.deliver(can_id, data, extended, remote)

    def _time_passes(self) -> bool:
        """One period of emulated time for the watchdog and the CAN controller; False if the watchdog reset
        the part (it has then run its reset to the idle loop)."""
        self.can.tick()
        w = self.iwdg
        if w["running"]:
            w["counter"] -= self.period_us * 1e-6 * IWDG_HZ
            if w["counter"] <= 0:
                self.watchdog_resets += 1
                self._reset()
                return False
        return True

    def stall(self, periods: int) -> int:
        """``periods`` of emulated time with no tick interrupt (a stuck timer); the watchdog resets it sees."""
        before = self.watchdog_resets
        for _ in range(periods):
            self._time_passes()
        return self.watchdog_resets - before

    def period(self) -> list[tuple[int, bytes]]:
        """TIM6's update interrupt: the handler runs one period; the frames it transmitted, in order. The
        watchdog's counter runs down by one period of emulated time first (a reset when it reaches 0)."""
        if not self._time_passes():
            return []
        self.can.sent = []
        if self.hung or not self.regs.get(0x40001000, 0) & 1:
            return []  # stuck, or the tick is not running: no period
        self.regs[0x40001010] = 1  # TIM6_SR.UIF
        a = self.arm
        saved = {r: self.uc.reg_read(r) for r in (a.UC_ARM_REG_SP, a.UC_ARM_REG_R4, a.UC_ARM_REG_R7)}
        self.uc.reg_write(a.UC_ARM_REG_LR, self.idle | 1)
        if not self._run(self.handler, "the tick's interrupt", budget=self.period_budget):
            self.hung = True  # the period never ended: what it sent went out, the rest is the watchdog's
            self.hangs += 1
            return list(self.can.sent)
        for r, v in saved.items():
            self.uc.reg_write(r, v)
        return list(self.can.sent)

    def patch(self, symbol: str, code: bytes) -> None:
        """Overwrite the start of ``symbol``'s code in RAM (the control step runs from CCM SRAM): a fault
        injection, for example ``b .`` (``b"\\xfe\\xe7"``) for a hang. A reset copies the code from flash again."""
        addr = self.symbols[symbol] & ~1
        if not CCM <= addr < CCM + CCM_SIZE:
            raise PilError(f"{symbol} runs from flash: only the code in CCM SRAM can be patched")
        self.uc.mem_write(addr, code)
        self.uc.ctl_remove_cache(addr, addr + len(code))  # code already translated runs the new bytes

    def read_u32(self, symbol: str, offset: int = 0) -> int:
        """A 32-bit word of the image's RAM at ``symbol`` + ``offset`` [bytes]."""
        return struct.unpack("<I", bytes(self.uc.mem_read(self.symbols[symbol] + offset, 4)))[0]

    def output(self) -> tuple[int, int, int, int, int]:
        """The ECU's last output (mrs_output_t through ``mrs_board_out``): current [Q15.16 A], force demand and
        limited force [Q15.16 N], faults, state."""
        addr = self.read_u32("mrs_board_out")
        cur, fd, fs, fl = struct.unpack("<iiiI", bytes(self.uc.mem_read(addr, 16)))
        return cur, fd, fs, fl & 0xFFFF, (fl >> 16) & 0xFF


@dataclass
class Output:
    """The fields of mrs_output_t the HIL reads (the host ECU's ``out``), from the emulated image."""

    current: int = 0
    f_demand: int = 0
    f_desired: int = 0
    faults: int = 0
    state: int = 0


class EmulatedEcu:
    """The emulated image behind the interface the HIL's ECU node drives (:class:`mrseat.hil.nodes.EcuNode`):
    ``rx`` puts a frame on FDCAN1 (its outcome is the ECU's own, reported in STATUS: None here), ``period``
    runs TIM6's interrupt and returns the CURRENT frame's bytes (None when the image sent none: a failed
    period, a reset) and whether a STATUS frame went out, ``status`` that frame, ``out`` the ECU's output."""

    def __init__(self, image: str | Path, period_us: float = 500.0):
        from ..can import frames  # the DBC's identifiers (cantools: loaded when a PIL run starts)

        self.emu = Stm32g4(image, period_us)
        self.ids = {n: frames.message(n).frame_id for n in ("CURRENT", "STATUS")}
        self._status: bytes | None = None
        self.out = Output()

    def rx(self, can_id: int, data: bytes, extended: bool = False, remote: bool = False):
        """A frame heard on the bus (``can_id``, ``data``, ``extended``, ``remote``) into the image's CAN
        controller; None (the outcome is the image's)."""
        self.emu.receive(can_id, bytes(data), extended, remote)
        return None

    def period(self) -> tuple[bytes | None, bool]:
        """One tick interrupt: (the CURRENT frame's bytes or None, a STATUS frame went out)."""
        sent = self.emu.period()
        cur = next((d for i, d in sent if i == self.ids["CURRENT"]), None)
        self._status = next((d for i, d in sent if i == self.ids["STATUS"]), None)
        self.out = Output(*self.emu.output())
        return cur, self._status is not None

    def status(self) -> bytes:
        """The STATUS frame the last period sent."""
        if self._status is None:
            raise PilError("no STATUS frame was sent this period")
        return self._status


#: the ECUs the HIL's ECU node can drive: the C ECU of the host build (cffi), or the emulated STM32G474 image
ECUS = ("host", "stm32g4-emu")
#: where `cmake --preset stm32g474` puts the image, from the repository's root
DEFAULT_IMAGE = Path("build-stm32g474") / "firmware" / "mrseat_stm32g474.elf"


def check_configuration(host_ecu) -> None:
    """Refuse (:class:`PilError`) when the host ECU ``host_ecu`` (:class:`mrseat.fw.binding.Ecu`, built for the
    run's scenario and controller) is not configured as the image is (``mrs_ecu_config_default``, compiled
    in): lock-step equality is a claim about the same configuration."""
    # the host build through cffi: only to compare configurations
    from .binding import ffi, lib

    n = ffi.offsetof("mrs_controller_cfg_t", "anfis")  # the table pointers differ by address, not content
    mine = bytes(ffi.buffer(host_ecu._cfg))[:n]
    image = bytes(ffi.buffer(ffi.addressof(lib.mrs_config_default)))[:n]
    d = lib.mrs_ecu_config_default
    same_ecu = (bytes(ffi.buffer(ffi.addressof(host_ecu._ecfg, "can"), ffi.sizeof("mrs_canio_cfg_t")))
                == bytes(ffi.buffer(ffi.addressof(d, "can"), ffi.sizeof("mrs_canio_cfg_t")))
                and host_ecu._ecfg.status_every == d.status_every)
    if mine != image or not same_ecu:
        raise PilError("the image runs the configuration compiled into it (firmware/generated/mrs_config_default.c: "
                       "fw-sky-adapt on the MR seat as built, 80 kg, 2 kHz, STATUS at 10 Hz); this run's differs")


def build_image(build_dir: str | Path, repo: str | Path | None = None) -> Path:
    """Configure and build the STM32G474 image of the sources at ``repo`` (None: this checkout) in ``build_dir``
    (CMake and the Arm GNU toolchain); its ELF."""
    import subprocess  # a build tool's helper: only when an image is built

    repo = Path(repo) if repo else checkout()
    b = Path(build_dir)
    for cmd in (["cmake", "-S", str(repo), "-B", str(b), f"-DCMAKE_TOOLCHAIN_FILE={repo}/firmware/cmake/arm-none-eabi.cmake",
                 "-DMRS_CPU=cortex-m4", "-DMRS_BOARD=stm32g4", "-DMRS_BUILD_TESTS=OFF", "-DCMAKE_BUILD_TYPE=Release"],
                ["cmake", "--build", str(b), "-j2"]):
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode:
            raise PilError(f"{' '.join(cmd[:2])} failed: {(r.stderr or r.stdout).strip().splitlines()[-1:]}")
    return b / "firmware" / "mrseat_stm32g474.elf"
