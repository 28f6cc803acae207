"""The C arithmetic (through cffi) and its Python twin agree bit for bit."""
import csv
import os
import shutil
import subprocess
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st
from mrseat.fw import fixedpoint as fx
from mrseat.fw.binding import lib

VEC = Path(__file__).resolve().parents[1] / "vectors" / "fixed_ops.csv"
I32 = st.integers(fx.INT32_MIN, fx.INT32_MAX)

C_OPS = {
    "add": lambda a, b, c, d: lib.mrs_add_sat_s32(a, b),
    "sub": lambda a, b, c, d: lib.mrs_sub_sat_s32(a, b),
    "neg": lambda a, b, c, d: lib.mrs_neg_sat_s32(a),
    "mul_shift": lambda a, b, c, d: lib.mrs_mul_shift_s32(a, b, c),
    "mul_coef": lambda a, b, c, d: lib.mrs_mul_coef(a, (b, c)),
    "mul_q31": lambda a, b, c, d: lib.mrs_mul_q31(a, b),
    "mul_q15": lambda a, b, c, d: lib.mrs_mul_q15(a, b),
    "shl": lambda a, b, c, d: lib.mrs_shl_sat_s32(a, b),
    "shr_round": lambda a, b, c, d: lib.mrs_shr_round_s32(a, b),
    "clamp": lambda a, b, c, d: lib.mrs_clamp_s32(a, b, c),
    "mac_shift": lambda a, b, c, d: lib.mrs_mac_shift_s32(a, b, c, d),
    "add_s64": lambda a, b, c, d: lib.mrs_add_sat_s64(a, b),
    "sub_s64": lambda a, b, c, d: lib.mrs_sub_sat_s64(a, b),
    "scale_s64": lambda a, b, c, d: lib.mrs_scale_s64(a, b),
    "hi_s64": lambda a, b, c, d: lib.mrs_hi_s64(a),
    "isqrt_u64": lambda a, b, c, d: lib.mrs_isqrt_u64(a),
    "isqrt_u32": lambda a, b, c, d: lib.mrs_isqrt_u32(a),
    "div_s64": lambda a, b, c, d: lib.mrs_div_s64(a, b),
}


def _rows():
    with VEC.open() as f:
        lines = [ln for ln in f if not ln.startswith("#")]
    return list(csv.DictReader(lines))


def test_vectors_through_cffi():
    rows = _rows()
    assert len(rows) > 20000
    bad = []
    for r in rows:
        a, b, c, d, e = (int(r[k]) for k in ("a", "b", "c", "d", "expected"))
        got = C_OPS[r["op"]](a, b, c, d)
        if got != e:
            bad.append((r, got))
    assert not bad, bad[:5]


@given(a=I32, b=I32, sh=st.integers(0, 62))
def test_products_never_wrap(a, b, sh):
    got = lib.mrs_mul_shift_s32(a, b, sh)
    assert got == fx.mul_shift_s32(a, b, sh)
    exact = (a * b) / 2**sh
    if exact > fx.INT32_MAX:
        assert got == fx.INT32_MAX
    elif exact < fx.INT32_MIN:
        assert got == fx.INT32_MIN
    else:
        assert abs(got - exact) <= 0.5


@given(a=I32, m=I32, sh=st.integers(0, 62))
def test_coefficient_product_is_the_shifted_product(a, m, sh):
    assert lib.mrs_mul_coef(a, (m, sh)) == fx.mul_shift_s32(a, m, sh)


MANT = st.integers(-(2**31) + 1, 2**31 - 1)  # an mrs_coef_t mantissa: |m| < 2^31


@given(x1=I32, m1=MANT, x2=I32, m2=MANT, sh=st.integers(0, 62))
def test_paired_coefficient_products_round_once(x1, m1, x2, m2, sh):
    """mrs_mul2_coef: the exact sum of both products, rounded once and saturated (damper.c's terms); with
    |m| < 2^31 the sum stays below 2^63 - 2^32 (the configurations refuse a mantissa of -2^31)."""
    want = fx.sat_s32(fx.rshift_round_s64(x1 * m1 + x2 * m2, sh)) if sh else fx.sat_s32(x1 * m1 + x2 * m2)
    assert lib.mrs_mul2_coef(x1, (m1, sh), x2, (m2, sh)) == want


@given(a=I32, b=I32)
def test_sums_saturate(a, b):
    assert lib.mrs_add_sat_s32(a, b) == max(fx.INT32_MIN, min(fx.INT32_MAX, a + b))
    assert lib.mrs_sub_sat_s32(a, b) == max(fx.INT32_MIN, min(fx.INT32_MAX, a - b))


def _cmake_build(tmp, *defs):
    repo = Path(__file__).resolve().parents[2]
    build = tmp / "build"
    subprocess.run(["cmake", "-S", str(repo), "-B", str(build), "-DCMAKE_BUILD_TYPE=Debug", *defs],
                   check=True, capture_output=True)
    subprocess.run(["cmake", "--build", str(build), "-j2"], check=True, capture_output=True)
    return build


@pytest.mark.skipif(shutil.which("cmake") is None, reason="cmake is not installed (.ci/run installs it)")
def test_c_test_program_reads_the_same_vectors(tmp_path):
    build = _cmake_build(tmp_path)
    r = subprocess.run(["ctest", "--test-dir", str(build), "--output-on-failure"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    out = subprocess.run([str(build / "firmware" / "tests" / "test_vectors"), str(VEC)],
                         capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == f"{len(_rows())} passed, 0 failed"


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("cmake") is None, reason="cmake is not installed (.ci/run installs it)")
def test_c_tests_under_sanitizers(tmp_path):
    build = _cmake_build(tmp_path, "-DMRS_SANITIZE=ON")
    env = dict(os.environ, UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1", ASAN_OPTIONS="detect_leaks=1")
    r = subprocess.run(["ctest", "--test-dir", str(build), "--output-on-failure"], capture_output=True,
                       text=True, env=env)
    assert r.returncode == 0, r.stdout + r.stderr


@given(st.integers(0, 2**64 - 1))
def test_isqrt_is_exact_over_the_whole_uint64_range(x):
    """mrs_isqrt_u64 (Newton step with a digit-wise 64/32 division) equals math.isqrt everywhere."""
    import math

    assert lib.mrs_isqrt_u64(x) == math.isqrt(x)


@given(st.integers(0, 2**32 - 1))
def test_isqrt_u32_is_exact(x):
    """mrs_isqrt_u32 (table seed, one Newton step) equals math.isqrt; it was also checked on all 2^32 inputs."""
    import math

    assert lib.mrs_isqrt_u32(x) == math.isqrt(x)


@given(st.integers(0, 2**32 - 1), st.sampled_from([-1, 0, 1]))
def test_isqrt_at_perfect_squares(r, d):
    import math

    x = r * r + d
    if 0 <= x < 2**64:
        assert lib.mrs_isqrt_u64(x) == math.isqrt(x)


@given(st.integers(-(2**63) + 1, 2**63 - 1), st.integers(-(2**63) + 1, 2**63 - 1).filter(lambda d: d != 0),
       st.integers(0, 62))
def test_div_s64_is_cs_division(n, d, sh):
    """mrs_div_s64 truncates toward zero like C's `/`, for any divisor size (small ones take the fast path)."""
    d = (d >> sh) or 1
    q = abs(n) // abs(d)
    assert lib.mrs_div_s64(n, d) == (q if (n < 0) == (d < 0) else -q)
