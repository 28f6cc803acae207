"""Regenerate every generated file, or check them all: ``python -m mrseat.tools.regenerate [--check]``.

One contract for every generator (``mrseat.tools.generated``): each renders its files as text with a
banner naming the generator, its version, the command and a hash of its input, and a format guard the
C checks at compile time with an ``#error`` (``MRS_TABLES_FORMAT``, ``MRS_ANFIS_MODEL_FORMAT``,
``MRS_ANFIS_LOOKUP_FORMAT``, ``MRS_FRAMES_API``, ``MRS_CONFIG_LAYOUT``; tests/house checks each has one); no timestamps, so regeneration is byte-identical.

=====================  ===========================================  ====================================
generator              writes                                       from
=====================  ===========================================  ====================================
gen_tables             firmware/generated/mrs_tables.[ch]           :mod:`mrseat.fxtables`
dbc_codegen            firmware/generated/mrs_frames.[ch]           mrseat/data/mrseat.dbc
anfis (rules)          firmware/generated/mrs_anfis_model.[ch]      mrseat/data/anfis_paper.npz
anfis (lookup)         firmware/generated/mrs_anfis_lookup.[ch]     mrseat/data/anfis_loop.npz
config_codegen         firmware/generated/mrs_config_default.[ch]   the shipped chain (fw-sky-adapt), presets
vectors                tests/vectors/*.csv                          the bit-exact twins (mrseat.fxcontrol)
dbc_docs               docs/hil.md (its frames block)               mrseat/data/mrseat.dbc
=====================  ===========================================  ====================================

``--check`` writes nothing and exits 1 naming every stale file; ``tests/house/test_generated.py`` runs it.
"""
from __future__ import annotations

import argparse
import sys
from importlib import resources
from pathlib import Path

from mrseat.anfis.model import load
from mrseat.bouc_wen import BoucWenParams
from mrseat.tools import anfis_codegen, config_codegen, dbc_codegen, dbc_docs, gen_tables, vectors
from mrseat.tools.generated import sync

REPO = Path(__file__).resolve().parents[1]
GENERATED = REPO / "firmware" / "generated"


def _anfis_rules():
    path = resources.files("mrseat") / "data" / "anfis_paper.npz"
    return anfis_codegen.compile_model(load(path), BoucWenParams.preset("table2").z_sat, "anfis_paper.npz")


def _anfis_lookup():
    path = resources.files("mrseat") / "data" / "anfis_loop.npz"
    return anfis_codegen.compile_lookup(load(path), BoucWenParams.preset("table2").current_max, "anfis_loop.npz")


#: (name, render, folder): in the order they are written (the vectors come last: they run the C
#: through cffi, built from the files before them)
GENERATORS = (
    ("gen_tables", gen_tables.render, GENERATED),
    ("dbc_codegen", dbc_codegen.render, GENERATED),
    ("anfis rules", _anfis_rules, GENERATED),
    ("anfis lookup", _anfis_lookup, GENERATED),
    ("config_codegen", config_codegen.render, GENERATED),
    ("vectors", lambda: {name: fn() for name, fn in vectors.all_files().items()}, vectors.default_dir()),
    ("dbc_docs", dbc_docs.render, dbc_docs.DOC.parent),
)


def run(check: bool = False, only: list[str] | None = None) -> list[str]:
    """Write every generator's files (``check``: compare only); returns the stale paths when checking."""
    stale = []
    for name, render, folder in GENERATORS:
        if only and name.split()[0] not in only:
            continue
        files = render()
        bad = sync(files, folder, check=check)
        stale += bad
        state = ("stale: " + ", ".join(Path(b).name for b in bad)) if bad else ("up to date" if check else "written")
        print(f"{name:15s} {len(files):3d} file(s) in {folder.relative_to(REPO)}: {state}")
    return stale


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m mrseat.tools.regenerate", description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="write nothing; exit 1 if a file differs")
    ap.add_argument("--only", action="append", default=None,
                    help="one generator (repeatable): gen_tables, dbc_codegen, anfis, config_codegen, vectors, dbc_docs")
    a = ap.parse_args(argv)
    stale = run(a.check, a.only)
    if stale:
        print("stale generated files; regenerate with: python -m mrseat.tools.regenerate", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
