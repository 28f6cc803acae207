"""Fuzz the ECU's CAN side and the controller step with libFuzzer under ASan and UBSan, for a bounded time.

Needs clang with its fuzzer runtime (Debian: clang, libclang-rt-14-dev). CI sets MRS_REQUIRE=1 (conftest.need), which
turns a missing toolchain into a failure; elsewhere the test skips and says how to install it.
"""
import os
import subprocess
from pathlib import Path

import pytest
from conftest import missing, need

REPO = Path(__file__).resolve().parents[2]
SECONDS = int(os.environ.get("MRS_FUZZ_SECONDS", "20"))


def _need_clang():
    need("clang")


@pytest.mark.slow
def test_fuzz_canio_and_controller_step(tmp_path):
    _need_clang()
    # app.c and service.c call a port's HAL: not part of what is fuzzed
    srcs = [str(p) for p in sorted((REPO / "firmware" / "src").glob("*.c")) if p.name not in ("app.c", "service.c")]
    srcs += [str(p) for p in sorted((REPO / "firmware" / "generated").glob("*.c"))]
    exe = tmp_path / "fuzz_canio"
    r = subprocess.run(["clang", "-O1", "-g", "-fsanitize=fuzzer,address,undefined", "-fno-sanitize-recover=all",
                        f"-I{REPO}/firmware/include", f"-I{REPO}/firmware/generated", f"-I{REPO}/tests/vectors",
                        *srcs, str(REPO / "firmware" / "tests" / "fuzz_canio.c"), "-o", str(exe)],
                       capture_output=True, text=True)
    if r.returncode != 0 and "libclang_rt" in r.stderr:
        missing("libclang_rt", "clang's fuzzer runtime")
    assert r.returncode == 0, r.stderr
    corpus = tmp_path / "corpus"
    corpus.mkdir()
    r = subprocess.run([str(exe), str(corpus), f"-max_total_time={SECONDS}", "-seed=1", "-rss_limit_mb=1024"],
                       capture_output=True, text=True, timeout=SECONDS + 120, cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "Done" in r.stderr and "runs in" in r.stderr
