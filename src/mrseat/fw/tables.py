"""The firmware's constant math tables as integers: what ``firmware/generated/mrs_tables.c`` holds
(written by ``python -m mrseat.gen.tables``) and what the bit-exact twins (:mod:`mrseat.fw.twins`)
compute with. Q2.30 values rounded to nearest:

- ``mrs_tab_exp_int_q30[k] = exp(-k)`` for k = 0..EXP_INT_N-1;
- ``mrs_tab_exp_frac_q30[i] = exp(-i / 256)`` and ``mrs_tab_log1p_q30[i] = ln(1 + i / 256)`` for
  i = 0..256 (linear interpolation between entries: error below 1.9e-6 relative);
- ``mrs_tab_isqrt_seed[i] = round(sqrt((i + 64.5) 2^24))`` (at most 65535) for i = 0..191: the seed of
  the integer square root of a normalised 32-bit value, taken at m >> 24 = i + 64;
- ``mrs_tab_crc8_j1850``: CRC-8 SAE J1850 of each byte value (E2E Profile 1, :func:`mrseat.can.e2e.crc8_table`).
"""
from __future__ import annotations

import math
from functools import lru_cache

from ..can.e2e import crc8_table

#: bumped when a table's meaning changes: ``MRS_TABLES_FORMAT`` in the generated header
TABLES_FORMAT = 2
ISQRT_SEED_N = 192
EXP_INT_N = 32
FRAC_N = 256


def _q30(x: float) -> int:
    return int(math.floor(x * 2**30 + 0.5))


@lru_cache(maxsize=1)
def _cached() -> dict[str, tuple[int, ...]]:
    return {
        "mrs_tab_exp_int_q30": tuple(_q30(math.exp(-k)) for k in range(EXP_INT_N)),
        "mrs_tab_exp_frac_q30": tuple(_q30(math.exp(-i / FRAC_N)) for i in range(FRAC_N + 1)),
        "mrs_tab_log1p_q30": tuple(_q30(math.log1p(i / FRAC_N)) for i in range(FRAC_N + 1)),
        "mrs_tab_crc8_j1850": tuple(crc8_table()),
        "mrs_tab_isqrt_seed": tuple(min(65535, round(math.sqrt((i + 64.5) * 2**24))) for i in range(ISQRT_SEED_N)),
    }


def tables() -> dict[str, list[int]]:
    """Every table by its C name, as lists of integers (a fresh copy)."""
    return {k: list(v) for k, v in _cached().items()}
