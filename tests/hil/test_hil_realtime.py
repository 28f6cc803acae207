"""The real-time loop's stage timing and its choices (mrseat.hil.realtime): the breakdown from known time stamps,
both loops end to end, the frames the nodes send copied as python-can copies them."""
import copy
import json
import os
import subprocess
import sys

import can
import numpy as np
import pytest
from mrseat.errors import InputError
from mrseat.hil import realtime
from mrseat.hil.nodes import _msg
from mrseat.hil.realtime import LOOPS, run_realtime, stage_timing
from mrseat.simulate import Scenario


def _stamps(n, **stage_us):
    """Time stamps [ns] of n periods of 1 ms whose stages last what is given [us] (default 10 us each)."""
    d = {"pace": 1, "send": 10, "handover": 10, "ecu": 10, "receive": 10, "step": 10, **stage_us}
    ts = np.zeros((n, 7), np.int64)
    for k in range(n):
        due = k * 1_000_000
        at = [due]
        for name in ("pace", "send", "handover", "ecu", "receive", "step"):
            at.append(at[-1] + int(np.atleast_1d(d[name])[k % len(np.atleast_1d(d[name]))] * 1000))
        ts[k] = at
    return ts


def test_stage_timing_measures_each_stage_and_puts_late_periods_down_to_their_stage():
    n = 200
    ecu = np.full(n, 40.0)
    ecu[7] = 900.0      # one period whose ECU stage ran long: off the CPU (22 x its median)
    recv = np.full(n, 20.0)
    recv[50] = 600.0    # one that waited long for CURRENT, ...
    recv[51] = 35.0     # ... and one barely slower than usual
    ts = _stamps(n, ecu=ecu, receive=recv)
    lat = (ts[:, realtime._RECEIVED] - ts[:, realtime._WOKE]) * 1e-3
    answered = np.ones(n, bool)
    answered[50] = False  # that one missed its deadline
    out = stage_timing(ts, answered, ~answered | (lat > 500), two_threads=True)
    st = out["stages_us"]
    assert st["ecu"]["p50"] == pytest.approx(40) and st["ecu"]["max"] == pytest.approx(900)
    assert st["handover"]["p50"] == pytest.approx(10) and st["send"]["p50"] == pytest.approx(10)
    assert st["work"]["p50"] == pytest.approx(10 + 10 + 40 + 20 + 10)
    # the missed period is not in the stage figures (answered periods only); the late ones are attributed
    assert st["receive"]["max"] == pytest.approx(35)
    assert out["late"] == {**out["late"], "periods": 2, "missed": 1, "off_cpu": 2,
                           "by_stage": {"pace": 0, "send": 0, "handover": 0, "ecu": 1, "receive": 1}}


def test_stage_timing_of_one_thread_has_no_handover_and_a_slow_loop_is_not_off_the_cpu():
    n = 100
    ts = _stamps(n, handover=0, ecu=[200, 320], receive=[250, 260])  # every period slow: the loop's own work
    lat = (ts[:, realtime._RECEIVED] - ts[:, realtime._WOKE]) * 1e-3
    out = stage_timing(ts, np.ones(n, bool), lat > 500, two_threads=False)
    assert "handover" not in out["stages_us"] and out["stages_us"]["ecu"]["p50"] == pytest.approx(260, abs=60)
    assert out["late"]["periods"] == n // 2 and out["late"]["off_cpu"] == 0


def test_late_periods_are_counted_in_the_second_they_came():
    n = 2500  # 2.5 s of 1 ms periods
    ts = _stamps(n)
    late = np.zeros(n, bool)
    late[[7, 1500, 1501, 2499]] = True
    out = stage_timing(ts, np.ones(n, bool), late, two_threads=True)
    assert out["late"]["per_second"] == [1, 2, 1] and out["late"]["periods"] == 4


@pytest.mark.skipif(not hasattr(os, "sched_setaffinity"), reason="CPU affinity is Linux's")
def test_the_loop_runs_on_the_cpu_asked_and_gives_the_others_back():
    before = os.sched_getaffinity(0)
    cpu = min(before)
    seen = []

    def progress(k):  # called from the loop's thread, between periods
        seen.append(os.sched_getaffinity(0))

    st = run_realtime(Scenario(duration=0.3, fs=1000, seed=1).validate(), "fw-sky-adapt", bus="virtual", cpu=cpu,
                      progress=progress).stats
    assert seen and all(s == {cpu} for s in seen) and st["process"]["cpu"] == cpu
    assert os.sched_getaffinity(0) == before
    assert realtime.check_cpu(cpu) == before - {cpu} and realtime.check_cpu(None) == before
    with pytest.raises(InputError, match="--cpu 4095"):
        realtime.check_cpu(4095)


@pytest.mark.parametrize("loop", LOOPS)
def test_both_loops_run_and_report_their_stages(loop):
    sc = Scenario(duration=0.3, fs=1000, seed=1).validate()
    st = run_realtime(sc, "fw-sky-adapt", bus="virtual", loop=loop).stats
    stages = {"pace", "send", "ecu", "receive", "step", "work"} | ({"handover"} if loop == "two-threads" else set())
    assert st["loop"] == loop and set(st["stages_us"]) == stages and st["periods"] == 300
    # the figures depend on the machine: only their sanity is tested
    for name, q in st["stages_us"].items():
        assert 0 <= q["p50"] <= q["p99"] <= q["max"], (name, q)
    assert st["stages_us"]["work"]["p50"] >= st["stages_us"]["send"]["p50"]
    assert 0 <= st["late"]["missed"] == st["missed_deadlines"] <= st["late"]["periods"] <= 300
    assert sum(st["late"]["by_stage"].values()) == st["late"]["periods"]


def test_a_bad_loop_is_one_line(tmp_path):
    with pytest.raises(InputError, match="one-thread"):
        run_realtime(Scenario(duration=0.1, fs=1000).validate(), "fw-sky-adapt", bus="virtual", loop="three")
    r = subprocess.run([sys.executable, "-m", "mrseat", "hil", "run", "--bus", "virtual", "--realtime", "--loop",
                        "three", "--duration", "0.1", "--out", str(tmp_path / "o")], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode != 0 and len(r.stderr.strip().splitlines()) == 1 and "--loop" in r.stderr
    assert not (tmp_path / "o").exists()
    r = subprocess.run([sys.executable, "-m", "mrseat", "hil", "run", "--bus", "virtual", "--loop", "two-threads",
                        "--duration", "0.1", "--out", str(tmp_path / "o")], capture_output=True, text=True, timeout=60)
    assert r.returncode != 0 and "--realtime" in r.stderr and "Traceback" not in r.stderr


def test_a_frame_a_node_sends_copies_as_python_can_copies_it():
    m = _msg("CURRENT", bytes(range(8)), 1.25)
    m.channel = "mrseat-1"
    c = copy.deepcopy(m)
    ref = can.Message.__deepcopy__(m, {})
    assert c.equals(ref, timestamp_delta=0.0) and c.equals(m, timestamp_delta=0.0)
    assert c.data is not m.data and c.channel == m.channel
    m.data[0] = 0xFF  # a copy on the bus is not the sender's
    assert c.data[0] == 0


def test_the_cli_header_gives_the_stage_timing(tmp_path):
    r = subprocess.run([sys.executable, "-m", "mrseat", "hil", "run", "--bus", "virtual", "--realtime", "--fs", "1000",
                        "--duration", "0.3", "--loop", "two-threads", "--out", str(tmp_path)], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    st = json.loads((tmp_path / "hil.json").read_text())
    assert st["loop"] == "two-threads" and "handover" in st["stages_us"]
    assert "two-threads: pace" in r.stdout and "late periods" in r.stdout
