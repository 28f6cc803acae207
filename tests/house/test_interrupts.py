"""Every long command stopped at a random point, by Ctrl-C (SIGINT) and by kill -9 (SIGKILL), into a folder that
holds an earlier run: the folder then holds one run, never a mix (mrseat.outputs), and the next run cleans up.

After SIGKILL the earlier run is there byte for byte (a killed run commits nothing); after SIGINT the command
ends with one line and exit 130, and the folder holds either the earlier run byte for byte or the interrupted run
alone (every file its manifest lists written after it started, nothing of the earlier run beside it). Then a
complete run into the same folder leaves exactly what its manifest lists and no staging folder. The points are
drawn from a seeded generator: a failure names its command, signal and delay, so it can be repeated.
"""
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from mrseat.outputs import MANIFEST

#: command: (a short complete run, a long one to interrupt); OUT is the output folder
COMMANDS = {
    # the short simulate without reference rows and plots: 2.6 s, not 8.5 (the long one keeps them: a signal
    # may land in their tuning)
    "simulate": (["simulate", "--controllers", "passive", "--seeds", "1", "--duration", "3", "--jobs", "1",
                  "--no-references", "--no-plots"],
                 ["simulate", "--controllers", "passive,fw-sky-adapt", "--seeds", "4", "--duration", "600",
                  "--jobs", "1"]),
    "hil run": (["hil", "run", "--bus", "virtual", "--duration", "0.5", "--no-plots"],
                ["hil", "run", "--bus", "virtual", "--duration", "300"]),
    "seat-test": (["seat-test", "--class", "2", "--runs", "1", "--duration", "3", "--freqs", "1,2", "--jobs", "1"],
                  ["seat-test", "--class", "2", "--runs", "8", "--duration", "120", "--jobs", "1"]),
    "design": (["design", "--config", "realistic", "--off", "1", "--spring", "1", "--trials", "0",
                "--design-duration", "3", "--design-seeds", "1", "--jobs", "1"],
               ["design", "--config", "floors", "--trials", "0", "--design-duration", "60", "--jobs", "1"]),
}
SIGNALS = {"SIGINT": signal.SIGINT, "SIGKILL": signal.SIGKILL}


def _run(args, out: Path, timeout=300):
    return subprocess.run([sys.executable, "-m", "mrseat", *args, "--no-progress", "--out", str(out)],
                          capture_output=True, text=True, timeout=timeout)


def _files(out: Path) -> dict:
    return {p.relative_to(out).as_posix(): p.read_bytes() for p in out.rglob("*")
            if p.is_file() and not p.relative_to(out).as_posix().startswith(".partial-")}


def _one_run(out: Path, t0: float | None = None) -> list[str]:
    """The folder holds exactly the files of its manifest (and the manifest); those written after ``t0`` when
    given. Returns the manifest's files."""
    listed = [ln for ln in (out / MANIFEST).read_text().splitlines() if ln]
    assert sorted(_files(out)) == sorted([*listed, MANIFEST]), sorted(set(_files(out)) ^ {*listed, MANIFEST})
    if t0 is not None:
        old = [f for f in listed if (out / f).stat().st_mtime < t0]
        assert not old, f"files of the earlier run beside the interrupted one: {old}"
    return listed


@pytest.mark.slow
@pytest.mark.parametrize("sig", SIGNALS)
@pytest.mark.parametrize("cmd", COMMANDS)
def test_a_long_command_stopped_anywhere_leaves_one_run(tmp_path, cmd, sig):
    short, long_ = COMMANDS[cmd]
    rng = random.Random(f"{cmd}/{sig}")
    delay = rng.uniform(1.0, 8.0)  # past the imports (about 1.5 s): in the set-up, the run or its first case
    out = tmp_path / "o"
    r = _run(short, out)
    assert r.returncode == 0, r.stderr
    _one_run(out)
    before = _files(out)
    t0 = time.time()
    p = subprocess.Popen([sys.executable, "-m", "mrseat", *long_, "--no-progress", "--out", str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(delay)
    assert p.poll() is None, f"{cmd} ended before {sig} at {delay:.2f} s: make its long run longer"
    p.send_signal(SIGNALS[sig])
    _, err = p.communicate(timeout=120)
    why = f"{cmd}, {sig} after {delay:.2f} s"
    if sig == "SIGKILL":
        assert _files(out) == before, why
    else:
        assert p.returncode == 130, (why, p.returncode, err)
        lines = err.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in err, (why, err)
        if _files(out) != before:
            _one_run(out, t0)
    # the next complete run: one run, no staging folder left (a killed run's is removed)
    r = _run(short, out)
    assert r.returncode == 0, (why, r.stderr)
    _one_run(out)
    assert not list(out.glob(".partial-*")), why


def _dropped_ctrl_c():
    """SIGINT while Python runs inside a callback from C (as numba's cache loader is, through ctypes): the
    KeyboardInterrupt raised there is printed as "Exception ignored" and dropped."""
    import ctypes

    @ctypes.CFUNCTYPE(None)
    def callback():
        signal.raise_signal(signal.SIGINT)

    callback()


def test_a_ctrl_c_a_callback_dropped_still_stops_the_commit(tmp_path):
    from mrseat import interrupts
    from mrseat.outputs import Staged

    out = tmp_path / "o"
    out.mkdir()
    (out / "old.txt").write_text("earlier run")
    before = interrupts.install()
    try:
        with Staged(out) as st:
            (st.root / "new.txt").write_text("this run")
            _dropped_ctrl_c()  # the run goes on, as after the dropped KeyboardInterrupt
            assert interrupts.pressed()
            with pytest.raises(KeyboardInterrupt):
                st.commit()
        assert _files(out) == {"old.txt": b"earlier run"}
    finally:
        interrupts.restore(before)
    assert signal.getsignal(signal.SIGINT) is before[0] and sys.unraisablehook is before[1]
    assert not interrupts.pressed()  # reported: the next command starts clean


def test_a_command_that_ran_on_after_a_dropped_ctrl_c_exits_130(monkeypatch, capsys):
    from mrseat import cli

    def ran_on(args):
        _dropped_ctrl_c()
        return 0

    monkeypatch.setattr(cli, "build_parser", lambda: _OneCommand(ran_on))
    assert cli.main([]) == 130
    err = capsys.readouterr().err
    assert err == "mrseat run-on: interrupted; nothing of this run was written\n", err  # one line, no traceback


class _OneCommand:
    """A parser whose only command is ``func`` (named run-on)."""

    def __init__(self, func):
        self.func = func

    def parse_args(self, argv):
        import argparse

        return argparse.Namespace(command="run-on", func=self.func)


@pytest.mark.parametrize("status", [130, 2])
def test_the_exit_status_survives_a_keyboardinterrupt_cpython_saw_in_an_exec(tmp_path, status):
    """CPython (3.10 to 3.13) ends a ``python -m`` program by SIGINT, whatever status it exits with, once a
    KeyboardInterrupt left code it ran from a string: dataclasses and namedtuple exec strings while modules
    import, so a Ctrl-C that landed in an import made ``mrseat design`` die of SIGINT (-2) instead of exiting
    130, by chance. :func:`mrseat.interrupts.exit_with`, what ``python -m mrseat`` and the ``mrseat`` script end
    with, keeps the status."""
    (tmp_path / "ki_in_exec.py").write_text(  # Ctrl-C inside an exec'd string, caught outside it
        "import sys\nfrom mrseat import interrupts\ninterrupts.install()\ntry:\n"
        "    exec('import signal; signal.raise_signal(signal.SIGINT)')\nexcept KeyboardInterrupt:\n    pass\n"
        "interrupts.exit_with(int(sys.argv[1]))\n")
    r = subprocess.run([sys.executable, "-m", "ki_in_exec", str(status)], cwd=tmp_path, capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == status, r.stderr
