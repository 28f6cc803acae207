"""On target: the QEMU board port (Cortex-M4 on mps2-an386, the M0+ build on microbit), cost, MISRA.

Needs arm-none-eabi-gcc, qemu-system-arm and cppcheck. CI sets MRS_REQUIRE=1 (conftest.need), which turns a
missing tool into a failure; elsewhere these tests skip and say how to install it.
"""
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import need
from tools import misra_check, qemu_run, target_cost, vectors

REPO = Path(__file__).resolve().parents[2]
VEC = REPO / "tests" / "vectors"


def _need(*tools):
    need(*tools)


def test_ecu_vectors_through_cffi():
    """The complete period in C (mrs_ecu_period, the image's ECU configuration) on the host equals the
    recorded sequence, frames of the wrong form included."""
    from mrseat.fw.binding import ffi, lib

    assert (VEC / "ecu_frames.csv").read_text().startswith("# Generated")
    rows = vectors.read_ecu(VEC / "ecu_frames.csv")
    e = ffi.new("mrs_ecu_t *")
    assert lib.mrs_ecu_init(e, ffi.addressof(lib.mrs_ecu_config_default)) == lib.MRS_OK
    tx = ffi.new("mrs_ecu_tx_t *")
    fr = ffi.new("mrs_can_frame_t *")
    states, outcomes = [], set()
    for k, row in enumerate(rows):
        for fid, data, ext, rtr in row["frames"]:  # the FORCE frame came after the previous period's CURRENT
            fr.id = fid | (lib.MRS_CAN_EFF_FLAG if ext else 0) | (lib.MRS_CAN_RTR_FLAG if rtr else 0)
            fr.dlc = len(data)
            ffi.memmove(fr.data, data.ljust(8, b"\0"), 8)
            outcomes.add(lib.mrs_ecu_rx(e, fr))
        assert lib.mrs_ecu_period(e, tx) == lib.MRS_OK
        assert bytes(tx.current) == row["current"], k
        assert bool(tx.status_due) == (row["status"] is not None)
        if row["status"] is not None:
            status = ffi.new("uint8_t[8]")
            assert lib.mrs_ecu_status(e, status) == lib.MRS_OK
            assert bytes(status) == row["status"], k
        assert (e.out.state, e.out.faults) == (row["state"], row["faults"]), k
        states.append(row["state"])
    assert len(rows) == 1200 and 1 in states and 2 in states  # runs, goes to fail-safe and recovers
    assert {lib.MRS_RX_WRONG_DLC, lib.MRS_RX_EXTENDED, lib.MRS_RX_REMOTE, lib.MRS_RX_UNKNOWN_ID,
            lib.MRS_E2E_INITIAL, lib.MRS_E2E_WRONG_SEQUENCE} <= outcomes
    assert e.io.form_errors == 5  # short SENSOR, remote, extended, the stranger, short FORCE


def test_ecu_rejects_bad_arguments():
    from mrseat.fw.binding import ffi, lib

    e = ffi.new("mrs_ecu_t *")
    cfg = ffi.new("mrs_ecu_cfg_t *")
    cfg[0] = lib.mrs_ecu_config_default
    cfg.status_every = 0
    assert lib.mrs_ecu_init(e, cfg) == lib.MRS_ERR_CONFIG
    cfg[0] = lib.mrs_ecu_config_default
    cfg.can.sm.window = 17
    assert lib.mrs_ecu_init(e, cfg) == lib.MRS_ERR_CONFIG
    cfg[0] = lib.mrs_ecu_config_default
    cfg.can.rx.max_delta_init = 0
    assert lib.mrs_ecu_init(e, cfg) == lib.MRS_ERR_CONFIG
    assert lib.mrs_ecu_init(ffi.NULL, ffi.addressof(lib.mrs_ecu_config_default)) == lib.MRS_ERR_NULL
    assert lib.mrs_ecu_init(e, ffi.NULL) == lib.MRS_ERR_NULL
    assert lib.mrs_ecu_period(e, ffi.NULL) == lib.MRS_ERR_NULL
    assert lib.mrs_ecu_status(e, ffi.NULL) == lib.MRS_ERR_NULL
    assert lib.mrs_ecu_rx(e, ffi.NULL) == lib.MRS_E2E_NO_NEW_DATA


def test_qemu_run_command_line():
    cmd = qemu_run.command("mps2-an386", "a.elf", ["ecu", "/x/y,z.csv"])
    assert cmd[:3] == ["qemu-system-arm", "-M", "mps2-an386"] and "-nic" in cmd and cmd[cmd.index("-nic") + 1] == "none"
    assert "arg=/x/y,,z.csv" in cmd[cmd.index("-semihosting-config") + 1]
    with pytest.raises(ValueError, match="space"):
        qemu_run.command("mps2-an386", "a.elf", ["a b"])
    with pytest.raises(ValueError, match="unknown machine"):
        qemu_run.command("virt", "a.elf", [])


def test_map_parser(tmp_path):
    m = tmp_path / "x.map"
    m.write_text("Discarded input sections\n .text.gone\n                0x0 0x40 libmrs_firmware.a(adrc.c.obj)\n"
                 "Linker script and memory map\n"
                 " .text.mrs_adrc_update\n                0x00000100      0x120 ../../libmrs_firmware.a(adrc.c.obj)\n"
                 " .rodata        0x00000300       0x10 ../../libmrs_firmware.a(adrc.c.obj)\n"
                 " .bss.g_ecu     0x20000000      0x200 CMakeFiles/mrseat_mps2.dir/main.c.obj\n"
                 " .data          0x20000200        0x8 CMakeFiles/mrseat_mps2.dir/main.c.obj\n")
    assert target_cost.map_sizes(m) == {"adrc": (0x130, 0), "main": (8, 0x208)}


def test_map_parser_splits_the_unity_object(tmp_path):
    """The cross build's core is one object (CMake unity build): its sections go back to their modules."""
    m = tmp_path / "u.map"
    obj = "../../libmrs_firmware.a(unity_0_c.c.obj)"
    m.write_text("Linker script and memory map\n"
                 f" .text.mrs_adrc_update\n                0x00000100      0x120 {obj}\n"
                 f" .text.mrs_hyst_update.part.0\n                0x00000220       0x80 {obj}\n"
                 f" .text.mrs_damper_range\n                0x000002a0       0x40 {obj}\n"
                 f" .rodata.mrs_tab_crc8_j1850\n                0x00000300      0x100 {obj}\n"
                 f" .rodata.str1.1  0x00000400        0x6 {obj}\n"
                 f" .bss.g_nothing  0x20000000        0x4 {obj}\n")
    assert target_cost.map_sizes(m) == {"adrc": (0x120, 0), "hysteresis": (0x80, 0), "damper": (0x40, 0),
                                         "mrs_tables": (0x100, 0), "unity (shared)": (6, 4)}


def test_controller_rejects_coefficients_without_their_shared_shift():
    """The paired products (damper terms, estimator, ADRC law) need one shift per group: init refuses others
    (the ADRC's coefficients are checked when the ADRC is the law)."""
    from mrseat.fw.binding import ffi, lib

    for field in ("damper.alpha_z", "est.g_v", "adrc.f_xi2"):
        cfg = ffi.new("mrs_controller_cfg_t *")
        cfg[0] = lib.mrs_config_default
        if field.startswith("adrc"):
            cfg.law = lib.MRS_LAW_ADRC
        c = ffi.new("mrs_controller_t *")
        assert lib.mrs_controller_init(c, cfg) == lib.MRS_OK
        grp, name = field.split(".")
        coef = getattr(getattr(cfg, grp), name)
        coef = coef[1] if name == "alpha_z" else coef
        coef.sh += 1
        assert lib.mrs_controller_init(c, cfg) == lib.MRS_ERR_CONFIG, field
    cfg = ffi.new("mrs_controller_cfg_t *")
    cfg[0] = lib.mrs_config_default
    cfg.law = lib.MRS_LAW_ADRC
    cfg.adrc.f_ep.m = 1 << 30  # the law's mantissas stay below 2^30 so that the three products cannot wrap
    assert lib.mrs_controller_init(ffi.new("mrs_controller_t *"), cfg) == lib.MRS_ERR_CONFIG
    cfg = ffi.new("mrs_controller_cfg_t *")
    cfg[0] = lib.mrs_config_default
    cfg.sup.v_max = -1  # the range checks need non-negative limits
    assert lib.mrs_controller_init(ffi.new("mrs_controller_t *"), cfg) == lib.MRS_ERR_CONFIG
    cfg = ffi.new("mrs_controller_cfg_t *")
    cfg[0] = lib.mrs_config_default
    cfg.damper.alpha_z[0].m = -(2**31)  # a pair's sum of products could wrap
    assert lib.mrs_controller_init(ffi.new("mrs_controller_t *"), cfg) == lib.MRS_ERR_CONFIG


def test_trace_counter(tmp_path):
    log = tmp_path / "t.log"
    lines = ["Trace 0: 0x7f [00800408/00000100/00000110/ff000201] mrs_mark_begin"]
    lines += [f"Trace 0: 0x7f [00800408/{0x200 + 2 * i:08x}/00000110/ff000201] f" for i in range(7)]
    lines += ["Trace 0: 0x7f [00800408/00000102/00000110/ff000201] mrs_mark_end"]
    lines += ["Trace 0: 0x7f [00800408/00000300/00000110/ff000201] g"]  # outside the marks
    log.write_text("\n".join(lines * 2) + "\n")
    counts, per_fn, worst = target_cost.count_between_marks(log, 0x100, 0x102)
    assert counts == [7, 7] and per_fn == {"f": 14} and worst == {"f": 7}
    # the costliest step's own breakdown
    extra = ["Trace 0: 0x7f [00800408/00000100/00000110/ff000201] mrs_mark_begin"]
    extra += [f"Trace 0: 0x7f [00800408/{0x200 + 2 * i:08x}/00000110/ff000201] {'f' if i < 3 else 'h'}"
              for i in range(9)]
    extra += ["Trace 0: 0x7f [00800408/00000102/00000110/ff000201] mrs_mark_end"]
    log.write_text("\n".join(lines + extra + lines) + "\n")
    counts, per_fn, worst = target_cost.count_between_marks(log, 0x100, 0x102)
    assert counts == [7, 9, 7] and per_fn == {"f": 17, "h": 6} and worst == {"f": 3, "h": 6}


def test_misra_deviations_are_enforced(tmp_path):
    devs = misra_check.load_deviations(REPO / "firmware" / "misra-deviations.txt")
    assert devs and all(d.reason for d in devs)
    new = misra_check.Finding("firmware/src/adrc.c", 1, "14.4", "misra violation")
    covered = misra_check.Finding("firmware/src/adrc.c", 2, "15.5", "misra violation")
    assert misra_check.check([new, covered], devs) == [new]
    bad = tmp_path / "d.txt"
    bad.write_text("15.5 firmware/*\n")
    with pytest.raises(misra_check.MisraError, match="REASON"):
        misra_check.load_deviations(bad)


def test_misra_no_new_findings(capsys):
    _need("cppcheck")
    assert misra_check.main([]) == 0, capsys.readouterr()
    assert " 0 new" in capsys.readouterr().out


def _build(cpu, b):
    subprocess.run(["cmake", "-S", str(REPO), "-B", str(b), f"-DCMAKE_TOOLCHAIN_FILE={REPO}/firmware/cmake/arm-none-eabi.cmake",
                    f"-DMRS_CPU={cpu}", "-DCMAKE_BUILD_TYPE=Release", "-DMRS_BOARD=qemu", "-DMRS_BUILD_TESTS=ON"],
                   check=True, capture_output=True)
    r = subprocess.run(["cmake", "--build", str(b), "-j2"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]


@pytest.mark.slow
@pytest.mark.parametrize("cpu", ["cortex-m4", "cortex-m0plus"])
def test_vectors_bit_exact_on_target(cpu, tmp_path):
    """ctest of the cross build: the same C test programs and vector files as the host, run in QEMU."""
    _need("arm-none-eabi-gcc", "qemu-system-arm")
    b = tmp_path / cpu
    _build(cpu, b)
    r = subprocess.run(["ctest", "--test-dir", str(b), "--output-on-failure"], capture_output=True, text=True,
                       timeout=900)
    assert r.returncode == 0, r.stdout[-4000:]
    n = subprocess.run(["ctest", "--test-dir", str(b), "-N"], capture_output=True, text=True).stdout
    total = int(n.rsplit("Total Tests:", 1)[1].split()[0])
    assert total >= 15 and f"100% tests passed, 0 tests failed out of {total}" in r.stdout
    # a corrupted expected value fails on target: the comparison really happens there
    lines = (VEC / "ecu_frames.csv").read_text().splitlines()
    i = next(k for k, ln in enumerate(lines) if not ln.startswith("#")) + 5
    cols = lines[i].split(",")
    cols[2] = ("1" if cols[2][0] != "1" else "2") + cols[2][1:]
    lines[i] = ",".join(cols)
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(lines) + "\n")
    elf = b / "firmware" / "tests" / "test_controllers.elf"
    machine = target_cost.TARGETS[cpu]
    r = subprocess.run(["python3", str(REPO / "tools" / "qemu_run.py"), "--machine", machine, "--", str(elf), "ecu",
                        str(bad)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 1 and "1199 passed, 1 failed" in r.stdout


@pytest.mark.slow
def test_cost_on_cortex_m4_within_memory_budget(tmp_path):
    """The cost tool runs; the step, flash and RAM are within budget (QEMU's counts are exact and repeatable for
    the same compiler: this is not a timing test)."""
    _need("arm-none-eabi-gcc", "qemu-system-arm")
    tc = target_cost.measure("cortex-m4", tmp_path, "Release")
    assert len(tc.counts["ecu"]) == 1200  # every period was caught between the marks
    rows = [ln.split(",") for ln in (VEC / "ecu_frames.csv").read_text().splitlines() if not ln.startswith("#")][1:]
    assert len(tc.counts["ecu-force"]) == sum(r[1] != "-" for r in rows) == 57  # FORCE at 100 Hz, 3 lost
    assert max(tc.counts["ecu-control"]) <= target_cost.BUDGET_INSTR, max(tc.counts["ecu-control"])
    assert max(tc.counts["ecu-lookup-control"]) <= target_cost.BUDGET_INSTR, max(tc.counts["ecu-lookup-control"])
    assert max(tc.per_frame()) <= target_cost.BUDGET_RX_FRAME, max(tc.per_frame())
    # the complete step, in every period of the record (a replayed frame's period receives two)
    assert max(tc.counts["ecu"]) <= target_cost.BUDGET_INSTR, max(tc.counts["ecu"])
    assert max(tc.counts["ecu-lookup"]) <= target_cost.BUDGET_INSTR, max(tc.counts["ecu-lookup"])
    assert len(tc.counts["ecu-lookup"]) == 1200 and max(tc.counts["lookup"]) <= target_cost.BUDGET_LOOKUP
    assert min(tc.counts["ecu"]) > 100 and np.median(tc.counts["anfis"]) > np.median(tc.counts["ecu"]) / 2
    assert tc.flash() <= target_cost.BUDGET_FLASH and tc.ram() <= target_cost.BUDGET_RAM
    assert 0 < tc.stack < 2048
    table = target_cost.render([tc], "Release", "gcc")
    assert "| cortex-m4, typical |" in table and "**total**" in table
