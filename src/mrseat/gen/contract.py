"""Writing generated files, or checking that the committed ones are fresh (STYLE.md sections 5-6).

Every generator (:mod:`mrseat.gen`, and the checkout's ``tools.vectors`` and ``tools.dbc_docs``) renders
its files as text and hands them here: ``sync(files, folder)`` writes them; ``sync(files, folder,
check=True)`` writes nothing and returns the paths whose content differs (or that are missing), so a CI
run fails on a stale committed file.

Where the files go: the folder the caller gives (``--out DIR``). Without one, the checkout's
``firmware/generated``: the checkout is the folder above the package when it holds ``firmware/`` and
``pyproject.toml`` (:mod:`mrseat.checkout`); an installed wheel has no checkout, and a generator asked to
write there without ``--out`` refuses with one line (:class:`mrseat.checkout.NoCheckout`).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mrseat.checkout import NoCheckout, checkout
from mrseat.errors import MrseatError


def firmware_dir() -> Path:
    """The checkout's ``firmware/generated`` (:func:`checkout`)."""
    return checkout() / "firmware" / "generated"


def sync(files: dict[str, str], folder: Path, check: bool = False) -> list[str]:
    """Write ``{name: text}`` into ``folder``; with ``check``, return the stale paths instead.

    Parameters
    ----------
    files : dict of str to str
        file name -> content
    folder : Path
        where they go (made if missing)
    check : bool
        compare only: write nothing
    """
    folder = Path(folder)
    stale = []
    for name, text in files.items():
        p = folder / name
        if check:
            if not p.exists() or p.read_text() != text:
                stale.append(str(p))
        else:
            folder.mkdir(parents=True, exist_ok=True)
            p.write_text(text)
    return stale


def run_all(generators, check: bool = False, where=str) -> list[str]:
    """Write every generator's files, or with ``check`` compare them, one line each; returns the stale paths.

    Parameters
    ----------
    generators : iterable of (str, callable, Path)
        name, ``render()`` giving ``{name: text}``, and the folder its files go to, in the order to write them
    check : bool
        compare only: write nothing
    where : callable
        how a folder is shown in the line (default: as it is)
    """
    stale = []
    for name, render, folder in generators:
        files = render()
        bad = sync(files, folder, check=check)
        stale += bad
        state = ("stale: " + ", ".join(Path(b).name for b in bad)) if bad else ("up to date" if check else "written")
        print(f"{name:13s} {len(files):3d} file(s) in {where(folder)}: {state}")
    return stale


def generator_main(module: str, doc: str, generators, argv=None, default_dir=firmware_dir) -> int:
    """The command line every generator shares: ``[--out DIR] [--check]`` (and ``--only NAME`` for several).

    Parameters
    ----------
    module : str
        the generator's module, for the program name and the regeneration command
    doc : str
        its docstring: the first line is the help's description
    generators : sequence of (str, callable)
        name and ``render()`` (giving ``{name: text}``) of each generator, in the order they are written
    argv : list of str, optional
        the arguments (default: the command line's)
    default_dir : callable
        the folder without ``--out`` (default: the checkout's ``firmware/generated``; outside a checkout it
        refuses with one line, exit 2)

    Without ``--check`` the files are written into the folder; with it nothing is written and a stale or
    missing file exits 1 with the regeneration command.
    """
    names = [n for n, _ in generators]
    ap = argparse.ArgumentParser(prog=f"python -m {module}", description=doc.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None, help="output folder (default: the checkout's firmware/generated)")
    ap.add_argument("--check", action="store_true", help="write nothing; exit 1 if a file differs")
    if len(names) > 1:
        ap.add_argument("--only", action="append", default=None, metavar="NAME",
                        help=f"one generator (repeatable): {', '.join(names)}")
    a = ap.parse_args(argv)
    only = getattr(a, "only", None)
    unknown = sorted(set(only or ()) - set(names))
    if unknown:
        ap.error(f"--only {', '.join(unknown)}: not a generator ({', '.join(names)})")
    try:
        if a.out is None:
            try:
                folder = default_dir()
            except NoCheckout as e:
                raise NoCheckout(f"{e}: give the output folder with --out DIR") from None
        else:
            folder = a.out
        stale = run_all(((n, r, folder) for n, r in generators if not only or n in only), a.check)
    except (MrseatError, OSError) as e:
        print(f"{ap.prog}: error: {e}", file=sys.stderr)
        return 2
    if stale:
        print(f"stale generated files; regenerate with: python -m {module}", file=sys.stderr)
        return 1
    return 0
