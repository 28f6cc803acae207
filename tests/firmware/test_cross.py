"""Cross-compile gate: the firmware core builds for Cortex-M4 and M0+ with -Werror and no floating point.

Needs arm-none-eabi-gcc. CI sets MRS_REQUIRE=1 (conftest.need), which turns a missing
toolchain into a failure; elsewhere these tests skip and say how to install it.
"""
import shutil
import subprocess
from pathlib import Path

import pytest
from conftest import need
from tools import firmware_size

REPO = Path(__file__).resolve().parents[2]
ARM = shutil.which("arm-none-eabi-gcc")


def _need_arm():
    need("arm-none-eabi-gcc")


@pytest.mark.parametrize("cpu", ["cortex-m4", "cortex-m0plus"])
def test_cross_build_has_no_soft_float(cpu, tmp_path, capsys):
    _need_arm()
    b = tmp_path / cpu
    subprocess.run(["cmake", "-S", str(REPO), "-B", str(b), f"-DCMAKE_TOOLCHAIN_FILE={REPO}/firmware/cmake/arm-none-eabi.cmake",
                    f"-DMRS_CPU={cpu}", "-DCMAKE_BUILD_TYPE=MinSizeRel"], check=True, capture_output=True)
    r = subprocess.run(["cmake", "--build", str(b)], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr  # -Werror: any warning fails here
    assert firmware_size.main([str(b)]) == 0
    out = capsys.readouterr().out
    assert "controller" in out and "no soft-float" in out


def test_soft_float_check_catches_a_float(tmp_path):
    _need_arm()
    src = tmp_path / "f.c"
    src.write_text("float half(float x) { return x / 3.0f; }\ndouble twice(double y) { return y * 2.5; }\n")
    obj = tmp_path / "f.o"
    subprocess.run([ARM, "-mcpu=cortex-m0plus", "-mthumb", "-O2", "-c", str(src), "-o", str(obj)], check=True)
    syms = firmware_size.undefined_symbols("arm-none-eabi-nm", obj)
    assert any(firmware_size.SOFT_FLOAT.match(s) for s in syms), syms
