"""Output folders that never hold a half-written run.

A command writes every file of a run into a staging folder beside the results (``OUT/.partial-<pid>``)
and moves each into place with :func:`os.replace` when the run has ended (:meth:`Staged.commit`). A run
that fails leaves the previous results as they were (:meth:`Staged.abort`); one the user interrupts
commits what it has, marked as partial by the command, so nothing written before is lost half-way and
nothing asked for is silently dropped. Each move is atomic on one file system; the set of moves takes
milliseconds.

**A folder holds one run.** Each commit records the files it moved in ``OUT/.mrseat-run`` (one path a line)
and removes the files the previous run recorded that this run did not write: an interrupted run that wrote
only hil.json and its frame log does not leave the previous run's results.json beside them. Files the user put
in the folder are never touched (they are in no run's list). **Leftovers**: a staging folder
``.partial-<pid>`` whose process no longer runs (killed with SIGKILL, or the machine stopped) is removed by
the next run into the folder. **A commit cut short** (the process killed during its moves, which take
milliseconds) is finished by the next run: before the first move the commit writes what it will move and
from where (``OUT/.mrseat-run.next``), so the next :class:`Staged` on the folder moves the rest, removes the
files of the run before, and only then cleans up; the folder never holds two runs' files.

    with Staged(out) as st:            # creates OUT (and checks it is writable) before the run
        st.path("results.json").write_text(...)
        st.commit()                    # or leave the block with an exception: nothing of the run stays
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path

from . import interrupts
from .errors import OutputError

#: the list of the files the folder's last run wrote (relative paths, one a line)
MANIFEST = ".mrseat-run"
#: a commit in progress: its stage's name on the first line, then the files it moves (a commit cut short is
#: finished from it by the next run, :func:`finish_commit`)
PENDING = ".mrseat-run.next"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process: alive
        return True
    return True


def remove_stale_stages(folder: Path) -> list[str]:
    """Remove the staging folders and files (``.partial-<pid>...``) in ``folder`` whose process is gone; returns
    their names."""
    gone = []
    for p in Path(folder).glob(".partial-*"):
        pid = p.name[len(".partial-"):].split("-", 1)[0]
        if not pid.isdigit() or int(pid) == os.getpid() or _alive(int(pid)):
            continue
        if p.is_dir():
            shutil.rmtree(p, ignore_errors=True)
        else:
            p.unlink(missing_ok=True)
        gone.append(p.name)
    return gone


def finish_commit(folder: Path) -> list[str]:
    """Finish a commit into ``folder`` that was cut short (:data:`PENDING` there): move what its stage still
    holds, remove the previous run's files it did not write, write its manifest. Returns the files of the run
    (none when there was no commit to finish)."""
    folder = Path(folder)
    try:
        lines = (folder / PENDING).read_text().splitlines()
    except (OSError, UnicodeDecodeError):
        return []
    if not lines or not lines[0].startswith(".partial-") or "/" in lines[0]:
        (folder / PENDING).unlink(missing_ok=True)
        return []
    pid = lines[0][len(".partial-"):]
    if pid.isdigit() and int(pid) != os.getpid() and _alive(int(pid)):
        return []  # its run is still committing
    stage, files = folder / lines[0], [ln for ln in lines[1:] if ln and ".." not in Path(ln).parts]
    for rel in files:
        src = stage / rel
        if src.is_file():
            (folder / rel).parent.mkdir(parents=True, exist_ok=True)
            os.replace(src, folder / rel)
    _replace_manifest(folder, files)
    shutil.rmtree(stage, ignore_errors=True)
    (folder / PENDING).unlink(missing_ok=True)
    return files


def _previous_run(folder: Path) -> set[str]:
    try:
        text = (folder / MANIFEST).read_text()
    except (OSError, UnicodeDecodeError):
        return set()
    return {ln for ln in text.splitlines() if ln and ".." not in Path(ln).parts and not Path(ln).is_absolute()}


def _replace_manifest(folder: Path, files: list[str]) -> None:
    """The previous run's files that are not in ``files`` removed, then ``files`` the folder's manifest."""
    for rel in sorted(_previous_run(folder) - set(files)):
        (folder / rel).unlink(missing_ok=True)
    man = folder / f"{MANIFEST}.part"
    man.write_text("".join(f"{m}\n" for m in files))
    os.replace(man, folder / MANIFEST)


class Staged:
    """A run's files, staged beside ``folder`` and moved into it together."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            finish_commit(self.folder)  # a commit that was cut short first: its stage is one of the stale ones
            remove_stale_stages(self.folder)
            self.stage = self.folder / f".partial-{os.getpid()}"
            if self.stage.exists():
                shutil.rmtree(self.stage)
            self.stage.mkdir()
        except OSError as exc:
            raise OutputError(f"cannot write to output folder {self.folder}: {exc.strerror or exc}") from None
        self.written: list[str] = []
        self.outside: dict[Path, Path] = {}  # a file asked for outside the folder -> its staged twin
        self.done = False

    @property
    def root(self) -> Path:
        """The staging folder: write the run's files in it as if it were the output folder."""
        return self.stage

    def file(self, target: str | Path) -> Path:
        """Where to write ``target``, a file anywhere (a log the user named): staged beside it as
        ``.partial-<pid>-NAME`` and moved onto it by :meth:`commit`."""
        target = Path(target)
        try:
            if target.resolve().is_relative_to(self.folder.resolve()):
                return self.path(target.resolve().relative_to(self.folder.resolve()))
            if target.is_dir():
                raise OutputError(f"{target} is a folder, not a file")
            target.parent.mkdir(parents=True, exist_ok=True)
            tmp = target.parent / f".partial-{os.getpid()}-{target.name}"
            tmp.write_bytes(b"")
        except OutputError:
            raise
        except OSError as exc:
            raise OutputError(f"cannot write {target}: {exc.strerror or exc}") from None
        self.outside[target] = tmp
        return tmp

    def path(self, rel: str | Path) -> Path:
        """Where to write ``rel`` (a path inside the output folder) during the run."""
        p = self.stage / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        return p

    def commit(self) -> list[str]:
        """Move every staged file into place, remove the previous run's files this run did not write (module
        docstring); returns the moved files' paths relative to the folder. After Ctrl-C, even one a callback
        dropped, it raises :class:`KeyboardInterrupt` instead (:mod:`mrseat.interrupts`): nothing moves."""
        interrupts.check()
        files = sorted(p.relative_to(self.stage).as_posix() for p in self.stage.rglob("*") if p.is_file())
        pending = self.folder / PENDING
        part = self.folder / f"{PENDING}.part"
        part.write_text("".join(f"{m}\n" for m in [self.stage.name, *files]))
        os.replace(part, pending)  # from here on a kill leaves a commit the next run finishes
        for rel in files:
            dst = self.folder / rel
            dst.parent.mkdir(parents=True, exist_ok=True)
            os.replace(self.stage / rel, dst)
        _replace_manifest(self.folder, files)
        pending.unlink(missing_ok=True)
        moved = list(files)
        for dst, tmp in self.outside.items():
            if tmp.exists():
                os.replace(tmp, dst)
                moved.append(str(dst))
        shutil.rmtree(self.stage, ignore_errors=True)
        self.written, self.done = moved, True
        return moved

    def abort(self) -> None:
        """Drop the staged files: the folder keeps what it had."""
        shutil.rmtree(self.stage, ignore_errors=True)
        for tmp in self.outside.values():
            tmp.unlink(missing_ok=True)
        self.done = True

    def __enter__(self) -> "Staged":
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        if not self.done:
            self.abort()
        return False


#: the resolution every figure a command writes is saved at [dots per inch]
FIGURE_DPI = 110


def save_figure(fig, path: Path | str) -> None:
    """Lay the matplotlib figure ``fig`` out, write it to ``path`` at :data:`FIGURE_DPI` and close it: how every
    command's figure ends."""
    # pyplot is loaded already by whoever drew fig: this import only names it
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=FIGURE_DPI)
    plt.close(fig)
