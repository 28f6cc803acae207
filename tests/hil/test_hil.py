"""Lock-step CAN HIL over python-can's in-process bus."""
import json
import socket
import subprocess
import sys

import can
import numpy as np
import pytest
from mrseat.can import frames
from mrseat.controllers import SHIPPED, make
from mrseat.hil.bus import tx_delay
from mrseat.hil.runner import run_lockstep
from mrseat.simulate import Scenario, run_closed_loop


@pytest.mark.parametrize("controller, bitrate", [("fw-lqg", 1e6), ("fw-adrc", 1e6), ("fw-pid", 2e6)])
def test_lockstep_equals_offline_bit_for_bit(controller, bitrate):
    sc = Scenario(duration=1.5, seed=3).validate()
    hil = run_lockstep(sc, controller, bus="virtual", bitrate=bitrate)
    off = run_closed_loop(Scenario(duration=1.5, seed=3, frames=True, delay=tx_delay(bitrate)).validate(),
                          make(controller), 3)
    for k in ("x_rel", "v_rel", "a1", "a_seat", "a_floor", "force", "current", "z0"):
        assert np.array_equal(hil.history[k], off[k]), k
    assert hil.stats["e2e_ecu"]["SENSOR"] == {"INITIAL": 1, "OK": len(off["t"]) - 1}


@pytest.mark.parametrize("fmt", ["blf", "asc", "log"])
def test_frame_log_decodes_and_replays(tmp_path, fmt):
    path = tmp_path / f"frames.{fmt}"
    res = run_lockstep(Scenario(duration=0.5).validate(), "fw-adrc", bus="virtual", logs=[path])
    msgs = list(can.LogReader(str(path)))
    # SENSOR and CURRENT each of the 1000 periods, FORCE every 20th (100 Hz), STATUS at 10 Hz
    assert len(msgs) == res.stats["frames_total"] == 2 * 1000 + 1000 // 20 + 5
    assert res.stats["frames_sent"]["FORCE"] == 50 and res.stats["e2e_ecu"]["FORCE"] == {"INITIAL": 1, "OK": 49}
    db = frames.database()
    names = {}
    for m in msgs:
        name = db.get_message_by_frame_id(m.arbitration_id).name
        db.decode_message(m.arbitration_id, m.data)
        names[name] = names.get(name, 0) + 1
    assert names == res.stats["frames_sent"]
    # python-can's player paces the log by its timestamps (simulated time here)
    played = sum(1 for _ in can.MessageSync(can.LogReader(str(path)), timestamps=False))
    assert played == len(msgs)


def _kernel_has_can() -> bool:
    try:
        socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW).close()
        return True
    except (OSError, AttributeError):
        return False


@pytest.mark.skipif(_kernel_has_can(), reason="this kernel has CAN: the no-CAN message cannot be shown here")
def test_socketcan_without_kernel_support_gives_one_clear_line(tmp_path):
    r = subprocess.run([sys.executable, "-m", "mrseat", "hil", "run", "--bus", "socketcan", "--duration", "0.2",
                        "--out", str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "no CAN support" in lines[0] and "ip link add dev vcan0 type vcan" in lines[0]


def test_schedule_that_does_not_fit_is_refused(tmp_path):
    r = subprocess.run([sys.executable, "-m", "mrseat", "hil", "run", "--bus", "virtual", "--bitrate", "500000",
                        "--duration", "0.2", "--out", str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 2 and "111.0 % of a 500 kbit/s bus" in r.stderr


def test_cli_run_writes_the_simulate_report(tmp_path):
    r = subprocess.run([sys.executable, "-m", "mrseat", "hil", "run", "--bus", "virtual", "--duration", "1",
                        "--out", str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    doc = json.loads((tmp_path / "results.json").read_text())
    case = doc["cases"][0]
    assert "aw_operator" in case["results"][SHIPPED] and case["scenario"]["frames"] is True
    assert case["scenario"]["preset"] == "tractor" and not case["scenario"]["ideal"]  # real sensors in the frames
    st = json.loads((tmp_path / "hil.json").read_text())
    assert st["frames_total"] == len(list(can.LogReader(str(tmp_path / "frames.blf"))))
    assert st["bus_load_scheduled"] == pytest.approx(0.55485)  # 2 kHz, 1 Mbit/s: SENSOR, CURRENT, FORCE 100 Hz


def test_cli_hil_numbers_equal_simulate_numbers(tmp_path):
    common = ["--duration", "1", "--seed", "2"]
    r1 = subprocess.run([sys.executable, "-m", "mrseat", "hil", "run", "--bus", "virtual", *common,
                         "--out", str(tmp_path / "hil")], capture_output=True, text=True)
    r2 = subprocess.run([sys.executable, "-m", "mrseat", "simulate", "--controllers", SHIPPED, "--frames",
                         "--delay", "0.00027", "--no-references", "--no-plots", "--jobs", "1", *common, "--out", str(tmp_path / "sim")],
                        capture_output=True, text=True)
    assert r1.returncode == 0 and r2.returncode == 0, r1.stderr + r2.stderr
    a = json.loads((tmp_path / "hil" / "results.json").read_text())["cases"][0]["results"][SHIPPED]
    b = json.loads((tmp_path / "sim" / "results.json").read_text())["cases"][0]["results"][SHIPPED]
    assert {k: v["mean"] for k, v in a.items()} == {k: v["mean"] for k, v in b.items()}


def test_realtime_mode_reports_timing(tmp_path):
    r = subprocess.run([sys.executable, "-m", "mrseat", "hil", "run", "--bus", "virtual", "--realtime",
                        "--fs", "1000", "--duration", "0.5", "--out", str(tmp_path)], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0, r.stderr
    st = json.loads((tmp_path / "hil.json").read_text())
    lat = st["latency_us"]
    assert 0 < lat["p50"] <= lat["p99"] <= lat["max"]  # figures depend on the machine; only their sanity is tested
    # a SENSOR frame every period whatever the load; what is answered depends on the machine
    assert st["periods"] == 500 and 0 <= st["missed_deadlines"] < 500 and st["frames_total"] >= 500 + (500 - st["missed_deadlines"])
    assert "command latency p50" in r.stdout
    # the verdict against the documented goal, with the machine's steal and load, in every run
    v = st["verdict"]
    assert v["goal"] == {"missed_share": 0.001, "latency_p99_us": 500.0} and 0 <= st["steal_share"] <= 1
    assert v["met"] == (st["missed_share"] <= 0.001 and lat["p99"] <= 500.0)
    first = r.stdout.lstrip().splitlines()[0]
    assert first.startswith("WARNING: this real-time run") != v["met"], first
    if not v["met"]:
        assert "not valid for comfort figures" in first and v["why"] in first


def test_the_hil_runs_the_shipped_chain_by_default():
    from mrseat.cli import build_parser
    from mrseat.controllers import SHIPPED
    from mrseat.gen.config import DEFAULT_LAW

    p = build_parser()
    assert p.parse_args(["hil", "run"]).controller == SHIPPED == DEFAULT_LAW
    assert p.parse_args(["hil", "ecu"]).controller == SHIPPED
