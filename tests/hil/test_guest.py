"""The SocketCAN path proven in a QEMU guest with a Debian kernel (issue 5), as CI runs it.

One boot: the plant and the ECU as two separate processes over ``--interface socketcan --channel
vcan0``, lock-step, a short run of the paper's scenario; then the SocketCAN tests
(tests/hil/test_hil_socketcan.py) inside the guest. Checks: the results equal the in-process lock-step run
of the same seed bit for bit, the BLF log holds the expected number of frames, and the candump log
from the guest decodes with cantools.

Needs qemu-system-x86_64 and apt-get download (the kernel package). CI sets MRS_REQUIRE=1 (conftest.need),
which turns their absence into a failure; elsewhere this skips with the reason.
"""
import sys
from pathlib import Path

import can
import numpy as np
import pytest
from conftest import need
from mrseat.can import frames
from mrseat.hil.runner import run_lockstep
from mrseat.simulate import Scenario

REPO = Path(__file__).resolve().parents[2]
PERIODS = 600  # 0.3 s at 2 kHz


@pytest.mark.slow
def test_two_processes_over_vcan0_in_the_guest(tmp_path):
    need("qemu-system-x86_64", "apt-get")
    from tools.guest import run

    out = tmp_path / "guest"
    out.mkdir()
    py = sys.executable
    script = out / "cmd.sh"
    script.write_text(f"""set -e
O={out}
{py} -m mrseat hil ecu --controller fw-lqg --interface socketcan --channel vcan0 --idle-timeout 10 > $O/ecu.txt 2>&1 &
ECU=$!
i=0; until grep -q listening $O/ecu.txt 2>/dev/null; do sleep 0.5; i=$((i+1)); [ $i -lt 400 ] || {{ cat $O/ecu.txt; exit 3; }}; done
{py} -m mrseat hil plant --interface socketcan --channel vcan0 --duration {PERIODS / 2000} --seed 1 \\
    --log $O/plant/frames.blf --log $O/plant/frames.log --out $O/plant --no-plots > $O/plant.txt 2>&1 || {{ cat $O/plant.txt; exit 4; }}
wait $ECU || {{ cat $O/ecu.txt; exit 5; }}
{py} -m pytest -q -p no:cacheprovider --basetemp=$O/ptmp tests/hil/test_hil_socketcan.py > $O/pytest.txt 2>&1 || {{ cat $O/pytest.txt; exit 6; }}
""")
    # --no-plots: matplotlib under TCG took 55 s of the guest's 3 minutes, and nothing here reads the figures
    status, console = run(["/bin/sh", str(script)], out, cwd=REPO, timeout=1500)
    assert status == 0, console[-3000:]
    h = np.load(out / "plant" / "history.npz")
    # the plant node alone runs the tractor preset (the seat as built): the reference is the same scenario
    ref = run_lockstep(Scenario.from_preset("tractor", duration=PERIODS / 2000, seed=1).validate(), "fw-lqg",
                       bus="virtual")
    for k in ("x_rel", "a1", "a_seat", "a_floor", "force", "current", "z0"):
        assert np.array_equal(h[k], ref.history[k]), k
    n_status = len(range(0, PERIODS, 200))
    n_force = len(range(0, PERIODS, 20))  # FORCE at 100 Hz
    blf = list(can.LogReader(str(out / "plant" / "frames.blf")))
    assert len(blf) == 2 * PERIODS + n_force + n_status
    db = frames.database()
    names = {}
    for m in can.LogReader(str(out / "plant" / "frames.log")):
        names[db.get_message_by_frame_id(m.arbitration_id).name] = names.get(
            db.get_message_by_frame_id(m.arbitration_id).name, 0) + 1
        db.decode_message(m.arbitration_id, m.data)
    assert names == {"SENSOR": PERIODS, "FORCE": n_force, "CURRENT": PERIODS, "STATUS": n_status}
    assert "2 passed" in (out / "pytest.txt").read_text()
