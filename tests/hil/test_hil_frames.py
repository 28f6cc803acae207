"""CAN frames, E2E protection (Python, C and the autosar-e2e package agree), the C receiver and state machine
through cffi, bus load."""
import numpy as np
import pytest
from e2e import p01
from hypothesis import given, settings
from hypothesis import strategies as st
from mrseat.can import e2e, frames
from mrseat.fw import binding
from mrseat.hil import busload

ffi, lib = binding.ffi, binding.lib


def c_crc(frame: bytes, data_id: int) -> int:
    return lib.mrs_e2e_p01_crc(ffi.from_buffer(frame), len(frame), data_id)


def test_crc8_check_values():
    assert e2e.crc8_j1850(b"123456789") == 0x4B
    assert lib.mrs_crc8_j1850(b"123456789", 9, 0xFF, 0xFF) == 0x4B


@given(payload=st.binary(min_size=7, max_size=7), data_id=st.integers(0, 0xFFFF), counter=st.integers(0, 14))
def test_profile1_crc_matches_autosar_e2e_and_c(payload, data_id, counter):
    frame = bytearray(b"\x00" + payload)
    e2e.protect(frame, data_id, counter)
    ref = bytearray(frame)
    p01.e2e_p01_protect(ref, data_id, increment_counter=False)  # default: Data ID both bytes
    assert bytes(ref) == bytes(frame)
    assert c_crc(bytes(frame), data_id) == frame[0]
    assert p01.e2e_p01_check(bytearray(frame), data_id)
    bad = bytearray(frame)
    bad[3] ^= 0x10
    assert not p01.e2e_p01_check(bad, data_id)


def test_generated_seeds_are_the_data_ids_crc():
    """MRS_FRAME_<F>_E2E_SEED (mrseat.gen.dbc) is the CRC of the Data ID's two bytes, in C and in Python."""
    import re

    from mrseat.gen import dbc as dbc_gen

    hdr = dbc_gen.render()["mrs_frames.h"]  # the committed file is this (its staleness test)
    seeds = {m.group(1): int(m.group(2), 16) for m in re.finditer(r"#define MRS_FRAME_(\w+)_E2E_SEED 0x([0-9A-F]+)u", hdr)}
    db = frames.database()
    assert set(seeds) == {m.name.upper() for m in db.messages}
    for m in db.messages:
        assert seeds[m.name.upper()] == e2e.p01_seed(m.frame_id) == lib.mrs_e2e_p01_seed(m.frame_id)


@given(payload=st.binary(min_size=7, max_size=7), data_id=st.integers(0, 0xFFFF), counter=st.integers(0, 14))
def test_seeded_calls_equal_the_data_id_calls(payload, data_id, counter):
    seed = lib.mrs_e2e_p01_seed(data_id)
    a, b = bytearray(b"\x00" + payload), bytearray(b"\x00" + payload)
    ca, cb = ffi.new("uint8_t *", counter), ffi.new("uint8_t *", counter)
    lib.mrs_e2e_p01_protect(ffi.from_buffer(a), 8, data_id, ca)
    lib.mrs_e2e_p01_protect_seeded(ffi.from_buffer(b), 8, seed, cb)
    assert a == b and ca[0] == cb[0]
    assert lib.mrs_e2e_p01_crc_seeded(ffi.from_buffer(bytes(a)), 8, seed) == a[0] == c_crc(bytes(a), data_id)
    (s1, c1), (s2, _) = _c_receiver(), _c_receiver()
    assert lib.mrs_e2e_p01_check(s1, c1, ffi.from_buffer(bytes(a)), 8, data_id, True) == \
        lib.mrs_e2e_p01_check_seeded(s2, c1, ffi.from_buffer(bytes(a)), 8, seed, True) == lib.MRS_E2E_INITIAL


def _c_receiver(max_delta=1, sync=2):
    c = ffi.new("mrs_e2e_rx_cfg_t *", {"max_delta_init": max_delta, "sync_frames": sync})
    s = ffi.new("mrs_e2e_rx_t *")
    lib.mrs_e2e_rx_init(s, c)
    return s, c


def _stream(did, n):
    tx, ctr = [], 0
    for k in range(n):
        f = bytearray(8)
        f[2] = k & 0xFF
        ctr = e2e.protect(f, did, ctr)
        tx.append(bytes(f))
    return tx


def test_receiver_outcomes():
    """The receiver of DOMAIN.md section 9 through cffi: INITIAL, the allowed jump growing with each check
    without new data, replays refused while the genuine stream stays valid, resynchronisation; the state
    machine deciding usability."""
    from mrseat.fw.binding import E2EReceiver
    from mrseat.fw.coefficients import E2E_DEFAULTS

    did = 0x110
    tx = _stream(did, 20)
    S = e2e.E2EStatus
    r = E2EReceiver(did, E2E_DEFAULTS)
    out = [r.check(f) for f in (tx[0], tx[1], tx[1], tx[3])]
    assert [(S(st), ok) for st, ok in out] == [(S.INITIAL, False), (S.OK, True), (S.REPEATED, False),
                                               (S.OK_SOME_LOST, True)]
    assert r.lost == 1
    for _ in range(3):  # three periods without data: the next may jump four further than allowed before
        assert r.check(None) == (S.NO_NEW_DATA, False)
    assert r.check(tx[8]) == (S.OK_SOME_LOST, True) and r.lost == 5
    for genuine, replay in ((9, 7), (10, 8), (11, 9)):  # an old frame replayed after each genuine one
        assert r.check(tx[genuine]) == (S.OK, True)
        assert r.check(tx[replay]) == (S.WRONG_SEQUENCE, False)
    corrupt = bytearray(tx[12])
    corrupt[5] ^= 0xFF
    assert r.check(bytes(corrupt)) == (S.WRONG_CRC, False)
    other = bytearray(tx[12])
    e2e.protect(other, 0x111, other[1] & 0x0F)  # valid CRC for another Data ID: masquerading
    assert r.check(bytes(other)) == (S.WRONG_CRC, False)
    assert r.check(tx[12]) == (S.OK, True)  # two errors in the window: still VALID
    assert r.check(tx[13], form_error=True) == (S.WRONG_CRC, False)  # a third: INVALID
    assert r.state == lib.MRS_E2E_SM_INVALID
    assert r.check(tx[14]) == (S.OK_SOME_LOST, False)  # valid, the state machine not: not used
    restart = _stream(did, 8)  # the sender restarted its counter: two frames in sequence resynchronise
    assert S(r.check(restart[5])[0]) is S.WRONG_SEQUENCE and S(r.check(restart[6])[0]) is S.SYNC
    assert S(r.check(restart[7])[0]) is S.OK
    assert [s.usable for s in S] == [True, True] + [False] * 10


@given(events=st.lists(st.sampled_from(["ok", "drop", "replay", "crc", "none"]), min_size=1, max_size=80))
def test_genuine_frames_survive_gaps_and_replays(events):
    """Whatever mix of dropped frames (short gaps), corrupted ones and replays of older frames: after the
    first frame every genuine frame that follows a gap of at most 12 is taken (OK or OK_SOME_LOST)."""
    did = 0x111
    s, c = _c_receiver()
    tx = _stream(did, len(events) + 3)
    k, gap, first = 2, 0, True
    for ev in events:
        k += 1
        if ev == "none":
            lib.mrs_e2e_rx_no_data(s)
            k -= 1
            gap += 1
            continue
        if ev == "drop":
            lib.mrs_e2e_rx_no_data(s)
            gap += 1
            continue
        frame = tx[k]
        if ev == "crc":
            frame = bytes([frame[0] ^ 1]) + frame[1:]
        st_ = lib.mrs_e2e_p01_check(s, c, ffi.from_buffer(frame), 8, did, True)
        if ev == "crc":
            assert st_ == lib.MRS_E2E_WRONG_CRC  # its own check widened the allowed jump
            gap += 1
            continue
        if first:
            assert st_ == lib.MRS_E2E_INITIAL
            first = False
        elif gap <= 12:
            assert st_ in (lib.MRS_E2E_OK, lib.MRS_E2E_OK_SOME_LOST), (events, ev, st_)
        gap = 0
        if ev == "replay":
            old = tx[k - 2]
            assert lib.mrs_e2e_p01_check(s, c, ffi.from_buffer(old), 8, did, True) == lib.MRS_E2E_WRONG_SEQUENCE


class P01Model:
    """E2E_P01Check as AUTOSAR's E2E library specifies it (Profile 1): at every call MaxDeltaCounter first
    grows by one up to 14; no new data is NONEWDATA; a CRC that does not match (Data ID and bytes 1..7) is
    WRONGCRC; the first frame is INITIAL; DeltaCounter = (received - last valid) mod 15: 0 REPEATED, 1 OK,
    up to MaxDeltaCounter OKSOMELOST, beyond WRONGSEQUENCE; a valid frame takes its counter and sets
    MaxDeltaCounter back to MaxDeltaCounterInit. Plus DOMAIN.md section 9's resynchronisation: after a wrong
    sequence, sync_frames frames in sequence with each other (and no valid frame between) are taken (SYNC).
    Written from that text, not from the C."""

    def __init__(self, did, init=1, sync=2):
        self.did, self.init, self.sync = did, init, sync
        self.max_delta, self.last, self.cand, self.cand_n, self.lost = init, None, None, 0, 0

    def _take(self, ctr):
        self.last, self.max_delta, self.cand_n = ctr, self.init, 0

    def check(self, frame):
        S = e2e.E2EStatus
        self.max_delta = min(14, self.max_delta + 1)
        if frame is None:
            return S.NO_NEW_DATA
        if len(frame) < 2 or frame[0] != e2e.p01_crc(frame, self.did):
            return S.WRONG_CRC
        ctr = frame[1] & 0x0F
        if ctr > 14:
            return S.WRONG_SEQUENCE
        if self.last is None:
            self._take(ctr)
            return S.INITIAL
        delta = (ctr - self.last) % 15
        if delta == 0:
            return S.REPEATED
        if delta <= self.max_delta:
            self.lost += delta - 1
            self._take(ctr)
            return S.OK if delta == 1 else S.OK_SOME_LOST
        self.cand_n = self.cand_n + 1 if self.cand_n > 0 and ctr == (self.cand + 1) % 15 else 1
        self.cand = ctr
        if self.cand_n >= self.sync:
            self._take(ctr)
            return S.SYNC
        return S.WRONG_SEQUENCE


EVENTS = ["next", "next", "next", "none", "crc", "skip", "repeat", "old", "jump", "restart", "short", "ctr15"]


@settings(max_examples=300, deadline=None)
@given(events=st.lists(st.sampled_from(EVENTS), min_size=1, max_size=120),
       init=st.integers(1, 14), sync=st.integers(1, 4))
def test_the_c_receiver_is_the_specification(events, init, sync):
    """Every outcome of the C check (and its lost-frame count) equals the model of the specification's text
    over random streams of good, missing, corrupted, repeated, old, jumping, restarted and short frames."""
    did = 0x112
    s, c = _c_receiver(init, sync)
    model = P01Model(did, init, sync)
    ctr, sent = 0, []

    def make(counter, byte=0):
        f = bytearray(8)
        f[2] = byte & 0xFF
        e2e.protect(f, did, counter)
        return bytes(f)

    for k, ev in enumerate(events):
        frame = None
        if ev in ("next", "crc", "skip"):
            if ev == "skip":
                ctr = (ctr + 1) % 15
            frame = make(ctr, k)
            sent.append(frame)
            ctr = (ctr + 1) % 15
            if ev == "crc":
                frame = bytes([frame[0] ^ 0x5A]) + frame[1:]
        elif ev == "repeat" and sent:
            frame = sent[-1]
        elif ev == "old" and len(sent) > 3:
            frame = sent[-4]
        elif ev == "jump":
            ctr = (ctr + 7) % 15
        elif ev == "restart":
            ctr = 0
        elif ev == "short":
            frame = make(ctr)[:1]
        elif ev == "ctr15":
            f = bytearray(make(ctr))
            f[1] |= 0x0F
            f[0] = e2e.p01_crc(bytes(f), did)
            frame = bytes(f)
        want = model.check(frame)
        if frame is None:
            got = lib.mrs_e2e_rx_no_data(s)
        else:
            got = lib.mrs_e2e_p01_check(s, c, ffi.from_buffer(frame), len(frame), did, True)
        assert e2e.E2EStatus(int(got)) is want, (events[: k + 1], init, sync)
        assert s.lost == min(model.lost, 0xFFFF)


def test_two_corrupted_frames_cost_what_two_lost_frames_cost():
    """At the damper driver (the plant's CURRENT receiver) as at the ECU: after two corrupted CURRENT frames
    the next genuine one is usable, as after two lost ones; the driver never applies its safe current."""
    from mrseat.actuator.driver import DamperDriver

    cid = frames.message("CURRENT").frame_id
    tx = _stream(cid, 10)
    applied = {}
    for fault in ("lost", "corrupt"):
        d = DamperDriver()
        out = []
        for k, f in enumerate(tx):
            if k in (4, 5):
                if fault == "corrupt":
                    d.take(cid, bytes([f[0] ^ 1]) + f[1:])
            else:
                d.take(cid, f)
            out.append((d.period(), d.applied_safe))
        applied[fault] = out
        assert not any(safe for _, safe in out), (fault, d.outcomes)
        assert d.outcomes.get("OK_SOME_LOST") == 1 and "WRONG_SEQUENCE" not in d.outcomes, d.outcomes
    assert applied["lost"] == applied["corrupt"]


def test_a_frame_too_short_for_its_header_is_refused_unread():
    s, c = _c_receiver()
    for n in (0, 1):
        buf = ffi.new("uint8_t[8]", [0xAA] * 8)
        assert lib.mrs_e2e_p01_check(s, c, buf, n, 0x110, True) == lib.MRS_E2E_WRONG_CRC


@pytest.mark.parametrize("name, values", [
    ("SENSOR", {"X_rel": 0.0123, "V_rel": -1.234, "A_floor": 15.0, "A_seat": -9.81}),
    ("FORCE", {"Force": -812.5, "I_meas": 0.75, "W_setting": 98}),
    ("CURRENT", {"I_cmd": 1.2345, "Mode": 1}),
    ("STATUS", {"State": 2, "Faults": 0x21, "E2E_Sensor": 5, "E2E_Force": 0, "Lost_frames": 17, "SM_Sensor": 2,
                "SM_Force": 3, "Rx_errors": 9}),
])
def test_frames_round_trip(name, values):
    data, nxt = frames.encode(name, values, 14)
    assert len(data) == 8 and nxt == 0
    assert data[0] == c_crc(data, frames.message(name).frame_id)
    out = frames.decode(name, data)
    for k, v in values.items():
        sig = frames.message(name).get_signal_by_name(k)
        assert out[k] == pytest.approx(v, abs=sig.scale / 2 + 1e-12)


def test_frames_saturate_count_what_they_clip_and_refuse_missing_signals():
    clipped = {}
    data, _ = frames.encode("SENSOR", {"X_rel": 1.0, "V_rel": -99.0, "A_floor": 0.0, "A_seat": 200.0}, 0, clipped)
    out = frames.decode("SENSOR", data)
    assert out["X_rel"] == pytest.approx(0.0625 - 2**-16) and out["V_rel"] == pytest.approx(-2.0)
    assert out["A_seat"] == pytest.approx(128.0 - 2**-5)  # the field's end of scale, beyond an 8 g sensor's
    assert clipped == {"SENSOR.X_rel": 1, "SENSOR.V_rel": 1, "SENSOR.A_seat": 1}  # A_floor fitted
    frames.encode("SENSOR", {"X_rel": 0.0625 - 2**-16, "V_rel": 0.0, "A_floor": -128.0, "A_seat": 0.0}, 0, clipped)
    assert clipped == {"SENSOR.X_rel": 1, "SENSOR.V_rel": 1, "SENSOR.A_seat": 1}  # at the ends, not beyond
    with pytest.raises(ValueError, match="V_rel missing"):
        frames.encode("SENSOR", {"X_rel": 0.0, "A_floor": 0.0, "A_seat": 0.0}, 0)
    with pytest.raises(ValueError, match="no frame"):
        frames.message("NOPE")


def test_bus_load_figures():
    assert busload.frame_bits(8) == 135
    # DOMAIN.md section 6: three 8-byte frames every 1 ms
    three = [busload.Scheduled(n, 8, 1000.0) for n in ("A", "B", "C")]
    assert busload.load(three, 500e3)[0] == pytest.approx(0.81)
    assert busload.load(three, 1e6)[0] == pytest.approx(0.405)
    with pytest.raises(busload.ScheduleError, match=r"81\.\d % of a 500 kbit/s bus"):
        busload.check(three, 500e3, limit=0.8)
    # the HIL: SENSOR and CURRENT each period, FORCE at 100 Hz, STATUS at 10 Hz
    rates = {s.name: s.rate_hz for s in busload.hil_schedule(2000.0)}
    assert rates == {"SENSOR": 2000.0, "FORCE": 100.0, "CURRENT": 2000.0, "STATUS": 10.0}
    assert busload.load(busload.hil_schedule(2000.0), 1e6)[0] == pytest.approx(0.55485)
    assert busload.load(busload.hil_schedule(1000.0), 500e3)[0] == pytest.approx(0.5697)  # 500 kbit/s fits at 1 kHz
    assert {s.name: s.rate_hz for s in busload.hil_schedule(50.0)}["FORCE"] == 50.0  # at most every period
    with pytest.raises(ValueError, match="monitor rate"):
        busload.hil_schedule(2000.0, monitor_rate_hz=0.0)
    assert np.isclose(busload.frame_bits(0), 47 + 8)  # 0 bytes: 47 bits + 8 stuff bits worst case


@pytest.mark.parametrize("field, value", [("X_rel", 0.0625 - 2**-16), ("X_rel", -0.0625), ("V_rel", 2.0 - 2**-11),
                                          ("V_rel", -2.0), ("A_floor", 128.0 - 2**-5), ("A_seat", -128.0)])
def test_the_ecu_treats_a_field_at_its_end_of_scale_as_implausible(field, value):
    """A SENSOR field at its end of scale (a saturated sensor, or a value the frame clipped) is a range fault: the
    supervisor holds the fail-safe current, as for a stale sample; two steps inside (the check is symmetric, at
    the smaller end less one step), it is a reading like any. Ideal sensors: the frame's limits alone."""
    from mrseat.controllers.c_chain import FirmwareController
    from mrseat.scenario import Scenario

    sc = Scenario.from_preset("iso5007-1", frames=True, ideal=("sensors",)).validate()
    for v, faulted in ((value, True), (value - (1 if value > 0 else -1) * 2 * frames.end_of_scale(field)[1], False)):
        ctrl = FirmwareController("fw-lqg")
        ctrl.reset(sc.context())
        ecu = ctrl.ecu()
        ids = {n: frames.message(n).frame_id for n in ("SENSOR", "FORCE")}
        ctr = 0
        fault = 0
        for k in range(30):  # past the state machine's start and the supervisor's recovery
            vals = {"X_rel": 0.0, "V_rel": 0.0, "A_floor": 0.0, "A_seat": 0.0, field: v if k >= 20 else 0.0}
            data, ctr = frames.encode("SENSOR", vals, ctr)
            if k % 5 == 0:
                f, _ = frames.encode("FORCE", {"Force": 0.0, "I_meas": 0.0, "W_setting": 0}, k // 5)
                ecu.rx(ids["FORCE"], f)
            ecu.rx(ids["SENSOR"], data)
            ecu.period()
            fault |= int(ecu.out.faults) if k >= 20 else 0
        assert bool(fault & 0x0007) is faulted, (field, v, hex(fault))
