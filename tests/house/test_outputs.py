"""Output folders (mrseat.outputs.Staged): one run a folder, whatever stopped the last one, and no leftovers."""
import subprocess
import sys

from mrseat.outputs import MANIFEST, PENDING, Staged


def _run(folder, files):
    with Staged(folder) as st:
        for name, text in files.items():
            st.path(name).write_text(text)
        return st.commit()


def test_a_folder_holds_one_run(tmp_path):
    out = tmp_path / "o"
    _run(out, {"results.json": "1", "summary.csv": "1", "plots/a.png": "1"})
    (out / "my-notes.txt").write_text("the user's")
    # a run that wrote less (interrupted before it had results): the previous run's other files go
    assert _run(out, {"hil.json": "2", "frames.blf": "2"}) == ["frames.blf", "hil.json"]
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()) == \
        sorted([MANIFEST, "frames.blf", "hil.json", "my-notes.txt"])
    assert (out / "my-notes.txt").read_text() == "the user's"


def test_a_failed_run_leaves_the_last_one_whole(tmp_path):
    out = tmp_path / "o"
    _run(out, {"results.json": "1"})
    try:
        with Staged(out) as st:
            st.path("results.json").write_text("half")
            raise RuntimeError("the run failed")
    except RuntimeError:
        pass
    assert (out / "results.json").read_text() == "1" and not list(out.glob(".partial-*"))


def test_stages_of_killed_runs_are_removed(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    p = subprocess.Popen(["true"])
    p.wait()  # a process that has ended: its pid names a stage nobody owns
    (out / f".partial-{p.pid}").mkdir()
    (out / f".partial-{p.pid}" / "results.json").write_text("killed")
    (out / f".partial-{p.pid}-frames.blf").write_text("killed")
    _run(out, {"results.json": "new"})
    assert not list(out.glob(".partial-*")) and (out / "results.json").read_text() == "new"


def test_a_commit_killed_half_way_is_finished_by_the_next_run(tmp_path):
    """kill -9 between a commit's moves (here: the process ends itself at its third move): the folder has some
    of the new run's files beside the old run's; the next run into it finishes the commit before its own."""
    out = tmp_path / "o"
    _run(out, {"results.json": "old", "summary.csv": "old", "old-only.csv": "old"})
    script = f"""
import os
from mrseat.outputs import Staged
real, n = os.replace, [0]
def replace(a, b):
    n[0] += 1
    if n[0] == 3:  # the pending list, then one file: killed
        os._exit(9)
    real(a, b)
os.replace = replace
st = Staged({str(out)!r})
for name in ("a.json", "results.json", "summary.csv", "plots/p.png"):
    st.path(name).write_text("new")
st.commit()
"""
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert r.returncode == 9, r.stderr
    mixed = {p.relative_to(out).as_posix(): p.read_text() for p in out.rglob("*") if p.is_file()
             and not p.relative_to(out).as_posix().startswith(".partial-")}
    assert mixed.get("a.json") == "new" and mixed.get("old-only.csv") == "old"  # the mix a kill leaves
    with Staged(out):  # the next run: the cut commit finished before anything of its own
        after = {p.relative_to(out).as_posix(): p.read_text() for p in out.rglob("*") if p.is_file()
                 and not p.relative_to(out).as_posix().startswith(".partial-")}
    assert after == {"a.json": "new", "results.json": "new", "summary.csv": "new", "plots/p.png": "new",
                     MANIFEST: "a.json\nplots/p.png\nresults.json\nsummary.csv\n"}, after
    assert not (out / PENDING).exists() and not list(out.glob(".partial-*"))
