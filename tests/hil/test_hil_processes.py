"""The plant and ECU nodes as two separate processes, over a bus that crosses processes without kernel CAN:
a python-can-remote server bound to 127.0.0.1 (an in-process virtual bus in the server)."""
import socket
import subprocess
import sys
import time

import numpy as np
import pytest
from conftest import need
from mrseat.controllers import SHIPPED
from mrseat.hil.runner import run_lockstep
from mrseat.simulate import Scenario


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def remote_server():
    need(modules=["can_remote"])
    port = _free_port()
    srv = subprocess.Popen([sys.executable, "-m", "can_remote", "-i", "virtual", "-c", "hil", "-H", "127.0.0.1",
                            "-p", str(port)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 15
    while time.monotonic() < deadline:
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.2):
                break
        except OSError:
            time.sleep(0.1)
    else:
        srv.kill()
        pytest.fail("python-can-remote server did not start")
    yield f"ws://127.0.0.1:{port}/"
    srv.kill()
    srv.wait(timeout=10)


def test_two_processes_equal_the_in_process_run(remote_server, tmp_path):
    bus = ["--interface", "remote", "--channel", remote_server]
    ecu = subprocess.Popen([sys.executable, "-m", "mrseat", "hil", "ecu", *bus, "--idle-timeout", "2"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert "listening" in ecu.stdout.readline()  # the ECU is on the bus: now the plant may start
        plant = subprocess.run([sys.executable, "-m", "mrseat", "hil", "plant", *bus, "--duration", "0.5",
                                "--seed", "1", "--out", str(tmp_path)], capture_output=True, text=True, timeout=120)
        assert plant.returncode == 0, plant.stderr
        out, err = ecu.communicate(timeout=60)
    finally:
        ecu.kill()
    assert ecu.returncode == 0, err
    assert "1000 periods answered" in out
    # the plant's trace: its own frames (Tx) and the ECU's (Rx), all stamped in wall-clock time of this run
    import can

    msgs = list(can.LogReader(str(tmp_path / "frames.blf")))
    stamps = [m.timestamp for m in msgs]
    assert msgs and time.time() - 300 < min(stamps) and max(stamps) < time.time() + 1
    assert {m.is_rx for m in msgs} == {True, False}
    h = np.load(tmp_path / "history.npz")
    ref = run_lockstep(Scenario.from_preset("tractor", duration=0.5, seed=1).validate(), SHIPPED, bus="virtual").history
    for k in ("x_rel", "a1", "a_seat", "a_floor", "force", "current"):
        assert np.array_equal(h[k], ref[k]), k


def test_a_node_alone_refuses_the_in_process_bus(tmp_path):
    r = subprocess.run([sys.executable, "-m", "mrseat", "hil", "plant", "--bus", "virtual", "--duration", "0.1",
                        "--out", str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 2 and "crosses processes" in r.stderr and len(r.stderr.strip().splitlines()) == 1


class Rows:
    """A feed that keeps its rows (the live view's side: mrseat.hil.feed.Feed.put)."""

    every = 10

    def __init__(self):
        self.rows = []

    def put(self, row):
        self.rows.append(row)


def test_a_node_alone_feeds_its_live_view(remote_server):
    """`hil plant --view` and `hil ecu --view` feed the view what each node knows: the plant its sample, the
    applied and commanded current and the ECU's state from its STATUS frames; the ECU the SENSOR frame's
    readings, its command and state, NaN for what only the plant knows."""
    import threading

    from mrseat.hil.feed import FIELDS
    from mrseat.hil.runner import run_ecu, run_plant

    sc = Scenario.from_preset("tractor", duration=0.25, seed=1).validate()
    plant_rows, ecu_rows = Rows(), Rows()
    done = {}
    t = threading.Thread(target=lambda: done.update(run_ecu(sc, SHIPPED, "remote", remote_server, idle_timeout=1.0,
                                                            feed=ecu_rows)))
    t.start()
    time.sleep(1.0)
    res = run_plant(sc, "remote", remote_server, feed=plant_rows)
    t.join(timeout=60)
    assert done["periods"] == res.stats["periods"] == 500
    assert len(plant_rows.rows) == len(ecu_rows.rows) == 50
    p, e = (dict(zip(FIELDS, r)) for r in (plant_rows.rows[-1], ecu_rows.rows[-1]))
    assert p["ecu_state"] == 1 and e["ecu_state"] == 1 and p["periods"] == 491 and e["periods"] == 491
    assert p["i_cmd"] == e["i_cmd"]  # the CURRENT frame of that period, as the ECU sent it and the driver took it
    assert abs(e["x_rel"] - p["x_rel"]) < 0.005  # the ECU's reading of the travel, a period or so behind
    assert np.isnan(e["i_applied"]) and np.isnan(e["plant_safe"]) and not np.isnan(p["i_applied"])
