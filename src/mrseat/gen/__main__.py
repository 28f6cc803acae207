"""``python -m mrseat.gen [--out DIR] [--check] [--only NAME]``: every firmware generator (:mod:`mrseat.gen`)."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mrseat.errors import MrseatError
from mrseat.gen import firmware_generators
from mrseat.gen.contract import firmware_dir, run_all


def main(argv=None) -> int:
    """Write (or with ``--check`` compare) the firmware's generated files; exit 1 on a stale file, 2 on an error.

    Parameters
    ----------
    argv : list of str, optional
        the arguments (default: the command line's)
    """
    ap = argparse.ArgumentParser(prog="python -m mrseat.gen", description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None, help="output folder (default: the checkout's firmware/generated)")
    ap.add_argument("--check", action="store_true", help="write nothing; exit 1 if a file differs")
    ap.add_argument("--only", action="append", default=None, metavar="NAME",
                    help="one generator (repeatable): tables, dbc, anfis-rules, anfis-lookup, config")
    a = ap.parse_args(argv)
    gens = firmware_generators()
    unknown = sorted(set(a.only or ()) - {n for n, _ in gens})
    if unknown:
        ap.error(f"--only {', '.join(unknown)}: not a generator (tables, dbc, anfis-rules, anfis-lookup, config)")
    try:
        folder = a.out or firmware_dir()
        stale = run_all(((n, r, folder) for n, r in gens if not a.only or n in a.only), a.check)
    except (MrseatError, OSError) as e:
        print(f"{ap.prog}: error: {e}", file=sys.stderr)
        return 2
    if stale:
        print("stale generated files; regenerate with: python -m mrseat.gen", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
