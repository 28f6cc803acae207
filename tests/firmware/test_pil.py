"""The STM32G474 image in the loop (mrseat.fw.pil): built from the port with -Werror, run on its emulated part.

Needs arm-none-eabi-gcc (the image) and unicorn (the emulator). CI sets MRS_REQUIRE=1 (conftest.need): a
missing tool fails there; elsewhere these tests skip and say how to install it.
"""
from pathlib import Path

import pytest
from conftest import need

REPO = Path(__file__).resolve().parents[2]
VEC = REPO / "tests" / "vectors"


@pytest.fixture(scope="module")
def image(tmp_path_factory):
    need("arm-none-eabi-gcc", "cmake", modules=("unicorn",))
    from mrseat.fw import pil

    return pil.build_image(tmp_path_factory.mktemp("stm32g474"), REPO)


def _host_ecu():
    from mrseat.fw.binding import ffi, lib

    e = ffi.new("mrs_ecu_t *")
    assert lib.mrs_ecu_init(e, ffi.addressof(lib.mrs_ecu_config_default)) == lib.MRS_OK
    return e


def test_image_builds_within_budget(image):
    """The flashable outputs are there, flash <= 64 KiB and RAM <= 16 KiB (the issue's budget); the map
    says where every section went."""
    for name in ("mrseat_stm32g474.hex", "mrseat_stm32g474.bin", "mrseat_stm32g474.elf.map"):
        assert (image.parent / name).stat().st_size > 0
    from tools import stm32_bounds

    mem = stm32_bounds.memory(image)
    assert mem["flash"] <= 64 * 1024 and mem["ram"] <= 16 * 1024, mem
    assert mem["ccm"] > 0  # the control step's code runs from CCM SRAM


def test_pil_equals_host_ecu_on_the_vectors(image):
    """Each of the 1200 periods of the recorded ECU sequence, frames into FDCAN1 and TIM6's interrupt on the
    emulated part, against the host build's ECU fed the frames the part's filter lets through: every
    CURRENT and STATUS frame, state and faults equal bit for bit; the filter rejects the extended, remote and
    unknown frames (the short ones pass, as on the part, and the ECU refuses them)."""
    from mrseat.fw.binding import ffi, lib
    from mrseat.fw.pil import EmulatedEcu
    from tools import vectors

    emu = EmulatedEcu(image)
    e = _host_ecu()
    tx, fr = ffi.new("mrs_ecu_tx_t *"), ffi.new("mrs_can_frame_t *")
    statuses = 0
    for k, row in enumerate(vectors.read_ecu(VEC / "ecu_frames.csv")):
        for fid, data, ext, rtr in row["frames"]:  # the FORCE frame came after the previous period's CURRENT
            emu.rx(fid, data, ext, rtr)
            if not (ext or rtr or fid == vectors.UNKNOWN_ID):  # what the part's filter lets through
                fr.id, fr.dlc = fid, len(data)
                ffi.memmove(fr.data, data.ljust(8, b"\0"), 8)
                lib.mrs_ecu_rx(e, fr)
        assert lib.mrs_ecu_period(e, tx) == lib.MRS_OK
        cur, due = emu.period()
        assert cur == bytes(tx.current), k
        assert due == bool(tx.status_due), k
        if due:
            st = ffi.new("uint8_t[8]")
            assert lib.mrs_ecu_status(e, st) == lib.MRS_OK
            assert emu.status() == bytes(st), k
            statuses += 1
        assert (emu.out.state, emu.out.faults) == (e.out.state, e.out.faults), k
    assert statuses == 6 and emu.emu.can.rejected == 3 and emu.emu.can.lost == 0
    assert emu.emu.watchdog_resets == 0 and emu.emu.hangs == 0


def test_lockstep_hil_with_the_emulated_ecu_equals_the_host_ecu(image, tmp_path):
    """`mrseat hil run --ecu stm32g4-emu` on the shipped scenario: every CURRENT and STATUS frame on the bus
    and the whole time history equal to the host ECU's run, bit for bit."""
    import can
    from mrseat.cli import main

    outs = {}
    for ecu in ("host", "stm32g4-emu"):
        out = tmp_path / ecu
        args = ["hil", "run", "--duration", "2", "--out", str(out), "--no-plots", "--no-progress", "--ecu", ecu]
        assert main(args + (["--image", str(image)] if ecu != "host" else [])) == 0
        outs[ecu] = out
    for ident in (0x120, 0x130):
        a, b = ([bytes(m.data) for m in can.BLFReader(outs[e] / "frames.blf") if m.arbitration_id == ident]
                for e in ("host", "stm32g4-emu"))
        assert len(a) > 0 and a == b
    assert (outs["host"] / "timeseries.csv").read_bytes() == (outs["stm32g4-emu"] / "timeseries.csv").read_bytes()


def test_emulated_ecu_refuses_another_configuration(image):
    from mrseat.controllers.c_chain import FirmwareController
    from mrseat.fw.pil import PilError, check_configuration
    from mrseat.scenario import Scenario

    ctx = Scenario.from_preset("tractor", mass=55.0).replace(frames=True).context()
    c = FirmwareController("fw-sky-adapt")
    c.reset(ctx)
    with pytest.raises(PilError, match="configuration compiled into it"):
        check_configuration(c.ecu(status_every=200))


class Rest:
    """The plant of a seat at rest on the bus: FORCE every 20th period (it follows the last CURRENT), SENSOR
    every period, E2E counters running, as the HIL's plant node sends them."""

    def __init__(self):
        from mrseat.can import frames

        self.frames, self.k, self.ctr = frames, 0, {"SENSOR": 0, "FORCE": 0}
        self.values = {"SENSOR": {"X_rel": 0.0, "V_rel": 0.0, "A_floor": 0.0, "A_seat": 0.0},
                       "FORCE": {"Force": 0.0, "I_meas": 0.0, "W_setting": 80}}

    def send(self, emu, name):
        data, self.ctr[name] = self.frames.encode(name, self.values[name], self.ctr[name])
        emu.receive(self.frames.message(name).frame_id, data)

    def run(self, emu, periods):
        """``periods`` periods; the frames the image sent in each."""
        sent = []
        for _ in range(periods):
            if self.k % 20 == 1:
                self.send(emu, "FORCE")
            self.send(emu, "SENSOR")
            sent.append(emu.period())
            self.k += 1
        return sent


def test_stuck_tick_ends_in_a_watchdog_reset_at_0_A(image):
    """The timer stops (no interrupt): the watchdog, started with the periods and kicked only by completed
    ones, resets the part within its 2 ms (4 periods); the image starts again with the coil at 0 A and
    records the cause (RCC_CSR.IWDGRSTF)."""
    from mrseat.fw.pil import Stm32g4

    emu, plant = Stm32g4(image), Rest()
    plant.run(emu, 50)
    assert emu.stall(3) == 0
    assert emu.stall(2) == 1  # the 4th period without a kick: reset
    assert emu.current_code == 0 and emu.resets == 2
    assert emu.read_u32("mrs_board_watchdog_reset") != 0
    assert all(plant.run(emu, 5))  # serving periods again


def test_a_hang_in_the_period_is_caught_by_the_watchdog(image):
    """The control step's code in CCM SRAM corrupted into a loop (b .): that period never ends, the next
    ones do not run, the watchdog resets the part within 4 periods, the reset copies the code from flash
    again and the ECU serves periods, from 0 A."""
    from mrseat.fw.pil import Stm32g4

    emu, plant = Stm32g4(image), Rest()
    plant.run(emu, 20)
    emu.patch("TIM6_DAC_IRQHandler", b"\xfe\xe7")  # the period's code, the whole step inlined into it
    sent = plant.run(emu, 1)
    assert emu.hung and emu.hangs == 1 and sent == [[]]  # nothing sent: the hang came before CURRENT
    plant.run(emu, 4)
    assert emu.watchdog_resets == 1 and not emu.hung and emu.current_code == 0
    assert all(plant.run(emu, 3))


def test_bus_off_is_reported_and_recovered(image):
    """Bus-off: the controller leaves the bus (CCCR.INIT), the port starts the recovery in the next period
    and STATUS reports MRS_FAULT_BUS_OFF; meanwhile no CURRENT goes out and no SENSOR comes in, so the
    supervisor falls to its fail-safe (the driver's own timeout meanwhile holds its safe current); after the
    recovery both run again."""
    from mrseat.can import frames
    from mrseat.fw.pil import Stm32g4

    emu, plant = Stm32g4(image), Rest()
    plant.run(emu, 300)
    ids = {frames.message(n).frame_id: n for n in ("CURRENT", "STATUS")}
    emu.can.go_bus_off()
    during = plant.run(emu, 3)
    assert during == [[], [], []]  # the TX FIFO holds: nothing reaches the bus
    assert emu.output()[4] != 1  # no SENSOR for 3 periods: the supervisor's fail-safe
    assert emu.can.rejected >= 3 and emu.read_u32("mrs_board_service", 12) >= 3  # tx_refused
    after = plant.run(emu, 500)
    statuses = [frames.decode("STATUS", d) for s in after for i, d in s if ids[i] == "STATUS"]
    assert statuses[0]["Faults"] & 0x0200  # MRS_FAULT_BUS_OFF, latched until this STATUS
    assert all(any(ids[i] == "CURRENT" for i, _ in s) for s in after[3:])
    assert statuses[-1]["State"] == 1 and not statuses[-1]["Faults"] & 0x0200  # running again


def test_a_full_rx_fifo_loses_the_frame_as_the_part_does(image):
    """Four frames before a period: RX FIFO 0 holds three, the fourth is lost (IR.RF0L), the ECU takes three."""
    from mrseat.fw.pil import Stm32g4

    emu, plant = Stm32g4(image), Rest()
    plant.run(emu, 30)
    taken = emu.read_u32("mrs_board_service", 8)
    for _ in range(4):
        plant.send(emu, "SENSOR")
    assert emu.can.lost == 1 and emu.can.ir & (1 << 2)
    emu.period()
    assert emu.read_u32("mrs_board_service", 8) - taken == 3


def test_the_template_board_links(tmp_path):
    """The port kit's skeleton (-DMRS_BOARD=template) builds an image with the firmware flags."""
    need("arm-none-eabi-gcc", "cmake")
    import subprocess

    b = tmp_path / "tpl"
    for cmd in (["cmake", "-S", str(REPO), "-B", str(b), f"-DCMAKE_TOOLCHAIN_FILE={REPO}/firmware/cmake/arm-none-eabi.cmake",
                 "-DMRS_CPU=cortex-m4", "-DMRS_BOARD=template", "-DMRS_BUILD_TESTS=OFF", "-DCMAKE_BUILD_TYPE=Release"],
                ["cmake", "--build", str(b), "-j2"]):
        r = subprocess.run(cmd, capture_output=True, text=True)
        assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert (b / "firmware" / "mrseat_template.elf").stat().st_size > 0


def test_unknown_board_is_one_line(tmp_path):
    need("arm-none-eabi-gcc", "cmake")
    import subprocess

    r = subprocess.run(["cmake", "-S", str(REPO), "-B", str(tmp_path / "b"),
                        f"-DCMAKE_TOOLCHAIN_FILE={REPO}/firmware/cmake/arm-none-eabi.cmake", "-DMRS_BOARD=nosuch"],
                       capture_output=True, text=True)
    assert r.returncode != 0 and "unknown MRS_BOARD 'nosuch'" in r.stderr


def test_bad_image_is_one_line(tmp_path):
    need(modules=("unicorn",))
    from mrseat.fw.pil import PilError, Stm32g4

    with pytest.raises(PilError, match="no image"):
        Stm32g4(tmp_path / "none.elf")
    bad = tmp_path / "bad.elf"
    bad.write_bytes(b"not an elf at all")
    with pytest.raises(PilError, match="not a 32-bit little-endian ARM ELF"):
        Stm32g4(bad)


def test_bounds_of_the_image(image):
    """The safety review's figures: the worst stack from the image's call graph fits the linker script's
    2 KiB and agrees with the compiler's -fstack-usage where both exist (the code's figure is never below
    it); the period's time bound is computed over the whole vector sequence."""
    from tools import stm32_bounds

    st = stm32_bounds.stack(image)
    assert st["stack"] == 2048 and 0 < st["worst"] <= st["stack"]
    assert st["isr_chain"][0] == "TIM6_DAC_IRQHandler"
    covered, above = stm32_bounds.compared_with_compiler(stm32_bounds.stack_usage_files(image.parent), st["graph"])
    assert covered >= 4 and "TIM6_DAC_IRQHandler" in st["graph"] and above == []
    tm = stm32_bounds.timing(image)
    # issue 30's goal, a bound computed from the emulated instructions (exact, so asserted): <= 10 us at 170 MHz
    assert tm["periods"] == 1200 and tm["median"] < tm["worst"] <= 170e6 * 10e-6, tm

    table = stm32_bounds.render(stm32_bounds.memory(image), st, tm, stm32_bounds.modules(Path(str(image) + ".map")))
    doc = (REPO / "docs" / "target.md").read_text()
    assert table in doc, "docs/target.md's STM32G474 tables are stale: python -m tools.stm32_bounds --doc docs/target.md"


def test_stack_analysis_refuses_recursion_and_indirect_calls():
    from tools import stm32_bounds

    g = {"a": {"own": 8, "calls": {"b"}, "indirect": False}, "b": {"own": 4, "calls": {"a"}, "indirect": False}}
    with pytest.raises(stm32_bounds.BoundsError, match="recursion: a -> b -> a"):
        stm32_bounds.worst_chain(g, "a")
    g = {"a": {"own": 8, "calls": {"b"}, "indirect": False}, "b": {"own": 4, "calls": set(), "indirect": "an indirect call"}}
    with pytest.raises(stm32_bounds.BoundsError, match="indirect call, unbounded"):
        stm32_bounds.worst_chain(g, "a")
    g["b"]["indirect"] = False
    assert stm32_bounds.worst_chain(g, "a") == (12, ["a", "b"])
