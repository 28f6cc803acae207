"""HIL over real SocketCAN vcan0. Needs a kernel with CAN: run it in the QEMU guest,

    python -m tools.guest --out guest-out -- .venv/bin/python -m pytest tests/hil/test_hil_socketcan.py

(tests/hil/test_guest.py does so in CI). Outside such a kernel these tests skip and say so.
"""
import numpy as np
import pytest
from mrseat.hil.bus import vcan0_up
from mrseat.hil.runner import run_lockstep
from mrseat.simulate import Scenario

GUEST_CMD = ("needs SocketCAN vcan0 (this kernel has none): run python -m tools.guest --out guest-out -- "
             ".venv/bin/python -m pytest tests/hil/test_hil_socketcan.py")
pytestmark = pytest.mark.skipif(not vcan0_up(), reason=GUEST_CMD)


def test_lockstep_over_vcan0_equals_the_in_process_bus():
    sc = Scenario(duration=0.3, seed=2).validate()
    a = run_lockstep(sc, "fw-adrc", bus="socketcan").history
    b = run_lockstep(sc, "fw-adrc", bus="virtual").history
    for k in ("x_rel", "a1", "current", "force"):
        assert np.array_equal(a[k], b[k]), k


def test_auto_bus_takes_vcan0():
    r = run_lockstep(Scenario(duration=0.1).validate(), "fw-adrc", bus="auto")
    assert r.stats["bus"] == {"interface": "socketcan", "channel": "vcan0", "bitrate": 1e6}
