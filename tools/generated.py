"""Writing generated files, or checking that the committed ones are fresh (STYLE.md sections 5-6).

Every generator in ``tools/`` renders its files as text and hands them here:
``sync(files, folder)`` writes them; ``sync(files, folder, check=True)``
writes nothing and returns the paths whose content differs (or that are
missing), so a CI run fails on a stale committed file.
"""
from __future__ import annotations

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
