"""Checked numeric options for every command: a number out of range, not finite or not a number is one
clear line from argparse (``mrseat CMD: error: argument --x: ...``) and exit status 2.

``real(lo, hi)`` takes a finite float in [lo, hi] (``lo_open``/``hi_open`` exclude the ends, ``nonzero``
refuses 0); ``count(lo, hi)`` an integer in [lo, hi]. Each range says in its message what it is for.
"""
from __future__ import annotations

import argparse
import math
import sys
import warnings

from ..ranges import SCENARIO_RANGES


def real(lo: float | None = None, hi: float | None = None, lo_open: bool = False, hi_open: bool = False,
         nonzero: bool = False, unit: str = ""):
    """An argparse type: a finite float within the range."""
    u = f" {unit}" if unit else ""

    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"{text} is not a finite number")
        if nonzero and v == 0.0:
            raise argparse.ArgumentTypeError("must not be 0")
        if lo is not None and (v < lo or (lo_open and v == lo)):
            raise argparse.ArgumentTypeError(f"{v:g}{u} is below the range {_range(lo, hi, lo_open, hi_open)}{u}")
        if hi is not None and (v > hi or (hi_open and v == hi)):
            raise argparse.ArgumentTypeError(f"{v:g}{u} is above the range {_range(lo, hi, lo_open, hi_open)}{u}")
        return v

    parse.__name__ = "number"
    return parse


def count(lo: int = 0, hi: int = 2**31 - 1):
    """An argparse type: an integer in [lo, hi]."""

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"{v} is outside {lo}..{hi}")
        return v

    parse.__name__ = "whole number"
    return parse


def _range(lo, hi, lo_open, hi_open) -> str:
    a = "(" if lo_open else "["
    b = ")" if hi_open else "]"
    return f"{a}{'-inf' if lo is None else f'{lo:g}'}, {'inf' if hi is None else f'{hi:g}'}{b}"


def ranged(field: str):
    """An argparse type for a scenario field, from the one table of ranges (:data:`mrseat.ranges.SCENARIO_RANGES`,
    which :meth:`mrseat.scenario.Scenario.validate` applies to a study file's values too)."""
    lo, hi, unit, whole = SCENARIO_RANGES[field]
    return count(int(lo), int(hi)) if whole else real(lo, hi, unit=unit)


SEED = count(0, 2**32 - 1)
JOBS = count(1, 256)


def jobs_or_auto(text: str) -> int:
    """An argparse type for ``--jobs``: ``auto`` (0: the command decides from the work, mrseat.workers.auto_jobs)
    or a number of workers in 1..256."""
    if text.strip().lower() == "auto":
        return 0
    return JOBS(text)


jobs_or_auto.__name__ = "number of workers or auto"


def window(text: str) -> tuple[float, float]:
    """An argparse type for ``--window T0:T1``: seconds after a record's first sample, 0 <= T0 < T1, finite."""
    try:
        t0, t1 = (float(x) for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not T0:T1 in seconds (e.g. 0:30.5)") from None
    if not (math.isfinite(t0) and math.isfinite(t1) and 0 <= t0 < t1):
        raise argparse.ArgumentTypeError(f"{text!r}: need 0 <= T0 < T1, both finite")
    return t0, t1


def one_line_record_warnings(prog: str) -> None:
    """A record's findings (:class:`mrseat.records.RecordWarning`) as one line each on stderr, ``prog: warning: ...``."""
    # lazy, as in every subcommand: `mrseat --help` and a bad option load no numerical code
    from ..records import RecordWarning

    def show(message, category, filename, lineno, file=None, line=None):
        sys.stderr.write(f"{prog}: warning: {message}\n")

    warnings.simplefilter("always", RecordWarning)
    warnings.showwarning = show
