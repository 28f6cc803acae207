"""Regenerate every generated file of the checkout, or check them all: ``python -m tools.regenerate [--check]``.

The firmware's files come from the package's generators (:mod:`mrseat.gen`, which a wheel ships too); the
checkout adds the test vectors and the frame tables of docs/hil.md. One contract for all
(:mod:`mrseat.gen.contract`): each renders its files as text with a banner naming the generator, its version,
the command and a hash of its input; no timestamps, so regeneration is byte-identical.

=====================  ===========================================  ====================================
generator              writes                                       from
=====================  ===========================================  ====================================
mrseat.gen (5)         firmware/generated/ (see :mod:`mrseat.gen`)  the package's data and the twins
vectors                tests/vectors/*.csv                          the bit-exact twins (mrseat.fw.twins)
dbc_docs               docs/hil.md (its frames block)               mrseat/data/mrseat.dbc
=====================  ===========================================  ====================================

``--check`` writes nothing and exits 1 naming every stale file; ``tests/house/test_generated.py`` runs it.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mrseat.gen import firmware_generators
from mrseat.gen.contract import run_all

from tools import dbc_docs, vectors

REPO = Path(__file__).resolve().parents[1]
GENERATED = REPO / "firmware" / "generated"


def generators() -> tuple:
    """``(name, render, folder)`` of every generator, in the order they are written (the vectors come last
    but one: they run the C through cffi, built from the files before them)."""
    return (tuple((name, render, GENERATED) for name, render in firmware_generators())
            + (("vectors", lambda: {name: fn() for name, fn in vectors.all_files().items()}, vectors.default_dir()),
               ("dbc_docs", dbc_docs.render, dbc_docs.DOC.parent)))


def run(check: bool = False, only: list[str] | None = None) -> list[str]:
    """Write every generator's files; returns the stale paths when checking.

    Parameters
    ----------
    check : bool
        compare only: write nothing
    only : list of str, optional
        the generators to run (a name, or its first part before ``-``: ``anfis`` runs both ANFIS forms)
    """
    chosen = (g for g in generators() if not only or g[0] in only or g[0].split("-")[0] in only)
    return run_all(chosen, check, where=lambda folder: folder.relative_to(REPO))


def main(argv=None) -> int:
    """The command line (module docstring).

    Parameters
    ----------
    argv : list of str, optional
        the arguments (default: the command line's)
    """
    ap = argparse.ArgumentParser(prog="python -m tools.regenerate", description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="write nothing; exit 1 if a file differs")
    ap.add_argument("--only", action="append", default=None,
                    help="one generator (repeatable): tables, dbc, anfis, config, vectors, dbc_docs")
    a = ap.parse_args(argv)
    stale = run(a.check, a.only)
    if stale:
        print("stale generated files; regenerate with: python -m tools.regenerate", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
