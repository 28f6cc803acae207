"""Faults on the HIL bus: what the receiver reports, the fail-safe reactions, recovery, no hang."""
import numpy as np
import pytest
from mrseat.fw import coefficients
from mrseat.hil.faults import Fault
from mrseat.hil.runner import run_lockstep
from mrseat.scenario import Scenario

FS = 2000.0
SUP = coefficients.SUPERVISOR_DEFAULTS
RUN, FAILSAFE = 1, 2


def run(*faults, duration=1.0, seed=0):
    # a floor whose signals fit the SENSOR frame (the paper's white base input saturates it: always fail-safe);
    # no driver lag, so the current applied is the current commanded
    sc = Scenario.from_preset("iso5007-1", duration=duration, seed=seed, ideal=("lag",)).validate()
    return run_lockstep(sc, "fw-adrc", bus="virtual", faults=list(faults), fault_seed=seed)


@pytest.mark.parametrize("kind, frame, expect", [
    ("drop", "SENSOR", "NO_NEW_DATA"),
    ("duplicate", "SENSOR", "REPEATED"),
    ("corrupt", "FORCE", "WRONG_CRC"),
    ("stuck", "SENSOR", "REPEATED"),
    ("wrong_id", "FORCE", "WRONG_CRC"),
    ("delay", "SENSOR", "NO_NEW_DATA"),
    ("silence", "FORCE", "WRONG_SEQUENCE"),  # FORCE (100 Hz) has no per-period timeout: the counter jumps
])
def test_receiver_reports_each_fault(kind, frame, expect):
    r = run(Fault(kind, (frame,), 0.3, 0.35))
    seen = r.stats["e2e_ecu"][frame]
    assert seen.get(expect, 0) >= 1, seen
    assert r.stats["faults"][0]["injected"] > 0
    other = "FORCE" if frame == "SENSOR" else "SENSOR"
    assert set(r.stats["e2e_ecu"][other]) == {"INITIAL", "OK"}  # the other frame is untouched


def test_ecu_fails_safe_when_sensor_frames_stop_and_recovers():
    t0, t1 = 0.40, 0.50
    r = run(Fault("silence", ("SENSOR",), t0, t1))
    h = r.history
    k0, k1 = int(t0 * FS), int(t1 * FS)
    assert np.all(h["ecu_state"][k0 - 50:k0] == RUN)
    first = k0 + int(np.argmax(h["ecu_state"][k0:] == FAILSAFE))
    # stale after stale_limit periods without a usable sample: fail-safe on the next one
    assert first - k0 <= SUP["stale_limit"] + 1
    assert np.allclose(h["ecu_current"][first:k1], SUP["i_failsafe"])
    back = k1 + int(np.argmax(h["ecu_state"][k1:] == RUN))
    assert back - k1 <= SUP["recover_count"] + 2
    assert np.all(h["ecu_state"][back:] == RUN)


def test_ecu_fails_safe_when_force_frames_stop_and_recovers():
    """The FORCE frame (100 Hz) carries only plausibility readings: without it for monitor_limit periods
    the supervisor has nothing to check, and the ECU goes to fail-safe until it is back."""
    t0, t1 = 0.40, 0.60
    r = run(Fault("silence", ("FORCE",), t0, t1))
    h = r.history
    k0, k1 = int(t0 * FS), int(t1 * FS)
    lim = int(round(SUP["monitor_timeout"] * FS))
    # the first SENSOR frame is INITIAL (its counter taken, its values not): control from the second
    assert np.all(h["ecu_state"][1:k0 + lim - 20] == RUN)  # the last FORCE before t0 came at most 20 periods early
    first = k0 + int(np.argmax(h["ecu_state"][k0:] == FAILSAFE))
    assert first - k0 <= lim + 1 and h["ecu_faults"][first] & 0x80  # MRS_FAULT_MONITOR_STALE
    assert np.allclose(h["ecu_current"][first:k1], SUP["i_failsafe"])
    back = k1 + int(np.argmax(h["ecu_state"][k1:] == RUN))
    # the first two FORCE frames after the silence resynchronise the counter (WRONG_SEQUENCE, SYNC: a
    # replayed old frame could not do that), the third is used
    assert back - k1 <= 3 * 20 + SUP["recover_count"] + 2
    assert np.all(h["ecu_state"][back:] == RUN)


def test_plant_applies_safe_current_when_commands_stop():
    t0 = 0.5
    r = run(Fault("silence", ("CURRENT",), t0), duration=0.8)
    h = r.history
    k0 = int(t0 * FS)
    first = k0 + int(np.argmax(h["plant_safe"][k0:] == 1))
    assert first - k0 <= 3  # two periods holding the last command, then the safe current
    # the applied coil current (sample k shows the command held over period k)
    assert np.allclose(h["current"][first + 1:], 0.3)
    assert not np.any(h["plant_safe"][:k0])


def test_recovery_after_a_window_of_corrupt_commands():
    """20 corrupted commands: the driver's E2E state machine goes INVALID and returns to VALID once the
    errors have left its window (8 checks, then 3 OK), so the safe current ends within 8 + 3 periods."""
    from mrseat.fw.coefficients import E2E_DEFAULTS

    r = run(Fault("corrupt", ("CURRENT",), 0.3, 0.31), duration=0.6)
    h = r.history
    assert r.stats["e2e_plant"].get("WRONG_CRC", 0) >= 10
    k = int(0.31 * FS) + E2E_DEFAULTS["sm"]["window"] + 3
    assert np.any(h["plant_safe"][int(0.3 * FS):k]) and not np.any(h["plant_safe"][k:])


def test_random_faults_everywhere_no_crash_no_hang():
    faults = [Fault(k, ("SENSOR", "FORCE"), 0.1, 1.4, 0.05) for k in ("drop", "duplicate", "corrupt", "delay")]
    faults += [Fault(k, ("CURRENT", "STATUS"), 0.1, 1.4, 0.05) for k in ("drop", "duplicate", "corrupt", "wrong_id")]
    r = run(*faults, duration=1.5, seed=7)
    h = r.history
    assert np.all(np.isfinite(h["a1"])) and np.all((h["current"] >= 0) & (h["current"] <= 1.5))
    assert sum(f["injected"] for f in r.stats["faults"]) > 100
    assert np.all(h["ecu_state"][-20:] == RUN)  # back to control after the faults end


def test_fault_parsing():
    f = Fault.parse("silence:SENSOR+FORCE:2.0")
    assert f.kind == "silence" and f.frames == ("SENSOR", "FORCE") and f.t_from == 2.0 and f.t_to == float("inf")
    with pytest.raises(ValueError, match="unknown fault"):
        Fault.parse("melt:SENSOR:1")
    with pytest.raises(ValueError, match="no frame"):
        Fault.parse("drop:BRAKE:1")
    with pytest.raises(ValueError, match="numbers"):
        Fault.parse("drop:SENSOR:soon")


@pytest.mark.parametrize("kind, periods, expect", [
    ("short", 0, "WRONG_DLC"), ("short", 1, "WRONG_DLC"), ("short", 7, "WRONG_DLC"),
    ("remote", 1, "REMOTE"), ("extended", 1, "EXTENDED"),
])
@pytest.mark.parametrize("frame", ["SENSOR", "CURRENT"])
def test_frames_of_the_wrong_form_are_refused_never_a_crash(kind, periods, expect, frame):
    """A frame of the wrong form (DLC 0, 1 or 7; a remote frame; a 29-bit identifier) at the ECU (SENSOR)
    or at the damper driver (CURRENT): counted with its own outcome, never padded, never decoded; the
    run goes on and fails safe as for a lost frame."""
    f = Fault(kind, (frame,), 0.3, 0.302)
    f.periods = periods
    r = run(f, duration=0.5)
    if frame == "SENSOR":  # a 29-bit identifier is not SENSOR's: the ECU node counts it under "other"
        seen = r.stats["e2e_ecu"]["other" if expect == "EXTENDED" else "SENSOR"]
    else:
        seen = r.stats["e2e_plant"]
    assert seen.get(expect, 0) == r.stats["faults"][0]["injected"] > 0, seen
    h = r.history
    assert np.all(np.isfinite(h["a1"])) and np.all(h["ecu_state"][-20:] == RUN)


def test_replayed_frames_leave_the_genuine_ones_usable():
    """An old SENSOR frame replayed after every genuine one for 0.1 s: each replay is a wrong sequence,
    every genuine frame is still taken: the ECU never leaves RUN."""
    r = run(Fault("replay", ("SENSOR",), 0.3, 0.4))
    seen = r.stats["e2e_ecu"]["SENSOR"]
    assert seen.get("WRONG_SEQUENCE", 0) >= 190 and seen.get("OK", 0) >= len(r.history["t"]) - 2
    assert np.all(r.history["ecu_state"][1:] == RUN)


def test_a_two_frame_gap_is_not_a_wrong_sequence():
    """Two SENSOR frames lost in a row: the allowed counter jump grew with each period without data, so
    the next frame is OK-SOME-LOST, not a wrong sequence (DOMAIN.md section 9)."""
    r = run(Fault("drop", ("SENSOR",), 0.3, 0.301))
    seen = r.stats["e2e_ecu"]["SENSOR"]
    assert seen.get("OK_SOME_LOST", 0) == 1 and "WRONG_SEQUENCE" not in seen, seen


def test_two_corrupted_current_frames_cost_what_two_lost_cost_at_the_plant():
    """The audit's repro (issue 28): two corrupted CURRENT frames force the driver's safe current no longer than
    two lost ones do (none: the timeout is 2 periods), and the next genuine frame is OK-SOME-LOST."""
    lost = run(Fault("drop", ("CURRENT",), 0.3, 0.301))
    bad = run(Fault("corrupt", ("CURRENT",), 0.3, 0.301))
    for r in (lost, bad):
        assert r.stats["e2e_plant"].get("OK_SOME_LOST", 0) == 1 and "WRONG_SEQUENCE" not in r.stats["e2e_plant"]
    assert not np.any(bad.history["plant_safe"]) and not np.any(lost.history["plant_safe"])
    assert np.array_equal(lost.history["current"], bad.history["current"])


def test_the_trace_is_what_went_on_the_bus(tmp_path):
    """Frames are logged after the faults: a dropped SENSOR frame is not in the trace, a corrupted CURRENT frame
    is there with its bad CRC; each frame has its own stamp (CURRENT the SENSOR's plus the transmission time),
    the bus's channel name, and Tx."""
    import can
    from mrseat.can import e2e, frames

    log = tmp_path / "frames.asc"
    sc = Scenario.from_preset("iso5007-1", duration=0.5, ideal=("lag",)).validate()
    r = run_lockstep(sc, "fw-adrc", bus="virtual", logs=[log], faults=[Fault("drop", ("SENSOR",), 0.2, 0.21),
                                                                     Fault("corrupt", ("CURRENT",), 0.3, 0.31)])
    msgs = list(can.LogReader(str(log)))
    sid, cid = frames.message("SENSOR").frame_id, frames.message("CURRENT").frame_id
    sensor = [m for m in msgs if m.arbitration_id == sid]
    current = [m for m in msgs if m.arbitration_id == cid]
    n = len(r.history["t"])
    assert len(sensor) == n - 20 and len(current) == n  # 20 periods of SENSOR dropped (10 ms at 2 kHz)
    bad = [m for m in current if m.data[0] != e2e.p01_crc(bytes(m.data), cid)]
    assert len(bad) == 20 and r.stats["e2e_plant"].get("WRONG_CRC") == 20
    assert len(msgs) == r.stats["frames_total"]
    t_s = {round(m.timestamp - sensor[0].timestamp, 6) for m in sensor[:5]}
    dt = current[0].timestamp - sensor[0].timestamp
    assert dt == pytest.approx(2 * 135e-6, abs=2e-6) and len(t_s) == 5  # the command delay is visible
    assert not any(m.is_rx for m in msgs)  # ASC keeps Tx/Rx
