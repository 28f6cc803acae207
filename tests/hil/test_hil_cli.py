"""mrseat hil as a bench engineer runs it: python-can's bus options, logs by extension with real start
times, what a run leaves, options checked before anything is written, staged outputs, Ctrl-C."""
import json
import shutil
import signal
import subprocess
import sys
import time

import can
import pytest
from test_hil_processes import remote_server  # noqa: F401  (the python-can-remote fixture)

HIL = [sys.executable, "-m", "mrseat", "hil"]


def _run(*args, timeout=120):
    return subprocess.run([*HIL, *args], capture_output=True, text=True, timeout=timeout)


def _one_line(r, text):
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and text in lines[0], r.stderr
    assert "Traceback" not in r.stderr


def test_run_leaves_what_simulate_leaves_and_logs_by_extension(tmp_path):
    out = tmp_path / "o"
    asc = tmp_path / "elsewhere" / "bus.asc"
    t_start = time.time()
    r = _run("run", "-i", "virtual", "--duration", "2", "--out", str(out), "--log", str(out / "frames.blf"),
             "--log", str(asc), "--log", str(out / "frames.csv"))
    assert r.returncode == 0, r.stderr
    for f in ("results.json", "summary.csv", "table.txt", "hil.json", "timeseries.csv", "transmissibility.csv",
              "frames.blf", "frames.csv", "plots/time_histories.png"):
        assert (out / f).is_file(), f
    assert not list(out.glob(".partial-*")) and not list(asc.parent.glob(".partial-*"))
    st = json.loads((out / "hil.json").read_text())
    blf = list(can.LogReader(str(out / "frames.blf")))
    assert len(blf) == st["frames_total"] == len(list(can.LogReader(str(asc))))
    # the log's time stamps are the run's wall-clock time, not seconds since 1970
    assert t_start - 5 < blf[0].timestamp < time.time() and blf[-1].timestamp - blf[0].timestamp == pytest.approx(2.0, abs=0.01)


@pytest.fixture(scope="module")
def previous_run(tmp_path_factory):
    """A finished run's folder, made once for the rejected runs below (each gets a copy)."""
    out = tmp_path_factory.mktemp("hil") / "prev"
    assert _run("run", "-i", "virtual", "--duration", "1.5", "--no-plots", "--out", str(out)).returncode == 0
    return out


@pytest.mark.parametrize("args, text", [
    (["--bitrate", "nan"], "argument -b/--bitrate: nan is not a finite number"),
    (["--status-rate", "0"], "argument --status-rate: 0 Hz is below the range"),
    (["--status-rate", "-10"], "argument --status-rate: -10 Hz is below the range"),
    (["--log", "x.bin"], "unknown extension '.bin'"),
    (["--bus-kwargs", "nonsense"], "--bus-kwargs takes KEY=VALUE"),
    (["-i", "warp"], "unknown python-can interface 'warp'"),
    (["--controller", "skyhook"], "the HIL ECU runs a firmware controller"),
    (["-b", "500000"], "of a 500 kbit/s bus"),
    (["--image", "x.elf"], "--image is the emulated ECU's"),
    (["--ecu", "stm32g4-emu", "--realtime"], "runs in lock-step"),
    (["--ecu", "stm32g4-emu", "--image", "/nonexistent.elf"], "no image at /nonexistent.elf"),
])
def test_a_rejected_run_leaves_the_previous_results_whole(tmp_path, previous_run, args, text):
    out = tmp_path / "prev"
    shutil.copytree(previous_run, out)
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    r = _run("run", "-i", "virtual", "--duration", "1.5", "--out", str(out), *args)
    _one_line(r, text)
    after = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    assert after == before and not list(out.glob(".partial-*"))


def test_ctrl_c_keeps_the_partial_run_and_says_so(tmp_path):
    out = tmp_path / "o"
    p = subprocess.Popen([*HIL, "run", "-i", "virtual", "--duration", "120", "--no-plots", "--out", str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(8)  # start-up and a few seconds of simulated time
    t = time.monotonic()
    p.send_signal(signal.SIGINT)
    so, se = p.communicate(timeout=30)
    assert time.monotonic() - t < 3.0  # ends within a second or so, writing included
    assert p.returncode == 130, se
    lines = se.strip().splitlines()
    assert len(lines) == 1 and "interrupted after" in lines[0] and "partial run" in lines[0]
    st = json.loads((out / "hil.json").read_text())
    assert st["interrupted"] and 0 < st["periods"] < 240000
    assert len(list(can.LogReader(str(out / "frames.blf")))) == st["frames_total"]
    assert json.loads((out / "results.json").read_text())["study"]["partial"] is True
    assert "PARTIAL" in (out / "table.txt").read_text()


def test_a_plant_alone_without_an_ecu_stops_with_one_line(remote_server, tmp_path):  # noqa: F811
    t = time.monotonic()
    r = _run("plant", "-i", "remote", "-c", remote_server, "--duration", "5", "--reply-timeout", "0.5",
             "--out", str(tmp_path / "p"))
    _one_line(r, "no ECU answered on remote")
    assert time.monotonic() - t < 20 and not (tmp_path / "p" / "results.json").exists()


def test_a_node_alone_without_a_cross_process_bus_says_how(tmp_path):
    r = _run("ecu", "--duration", "1")
    _one_line(r, "no vcan0 here")


@pytest.mark.parametrize("after", [3.0, 6.0])
def test_ctrl_c_early_leaves_one_run_in_the_folder(tmp_path, after):
    """Interrupted before (or just after) the settling time, into a folder that holds an earlier run: the folder
    then holds one run, the earlier one untouched or the interrupted one alone, never a mix."""
    out = tmp_path / "o"
    assert _run("run", "-i", "virtual", "--duration", "0.3", "--out", str(out)).returncode == 0
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    t0 = time.time()
    p = subprocess.Popen([*HIL, "run", "-i", "virtual", "--duration", "120", "--out", str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(after)
    p.send_signal(signal.SIGINT)
    p.communicate(timeout=60)
    assert p.returncode == 130
    now = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    if now != before:  # the interrupted run was kept: nothing of the earlier one beside it
        old = [str(k) for k in now if (out / k).stat().st_mtime < t0]
        assert not old, old
        assert (out / "hil.json").is_file() and json.loads((out / "hil.json").read_text())["interrupted"]
    assert not list(out.glob(".partial-*"))
