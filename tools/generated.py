"""Writing generated files, or checking that the committed ones are fresh (STYLE.md sections 5-6).

Every generator in ``tools/`` renders its files as text and hands them here:
``sync(files, folder)`` writes them; ``sync(files, folder, check=True)``
writes nothing and returns the paths whose content differs (or that are
missing), so a CI run fails on a stale committed file.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


def sync(files: dict[str, str], folder: Path, check: bool = False) -> list[str]:
    """Write ``{name: text}`` into ``folder``; with ``check``, return the stale paths instead."""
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


def generator_main(module: str, doc: str, render, default_dir: Path, argv=None) -> int:
    """The command line every generator shares: ``[--out DIR] [--check]``.

    ``render()`` gives ``{name: text}``; without ``--check`` the files are written into DIR (default
    ``default_dir``), with it nothing is written and a stale or missing file exits 1 with the
    regeneration command.
    """

    ap = argparse.ArgumentParser(prog=f"python -m {module}", description=doc.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None, help=f"output folder (default: {default_dir})")
    ap.add_argument("--check", action="store_true", help="fail if a file differs from what would be generated")
    a = ap.parse_args(argv)
    folder = a.out or default_dir
    files = render()
    stale = sync(files, folder, check=a.check)
    if stale:
        print(f"error: stale generated files (regenerate with: python -m {module}): " + ", ".join(stale),
              file=sys.stderr)
        return 1
    print(f"{folder}: up to date" if a.check else f"wrote {', '.join(files)} to {folder}")
    return 0
