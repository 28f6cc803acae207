"""The compiled closed loop against the Python reference: equal results, not trust (issue 25).

Every law family with a compiled form, on every kind of scenario (a tractor floor, the paper's road, a
measured CSV record, an ISO 5007 floor, end stops hit, an actuation delay of whole periods and of a
fraction), gives the same history to the last bit on both paths: the firmware rows' currents and the float
rows' states alike (stronger than the issue's 1e-9). The paper preset reproduces the landed code's
histories (hashes made by it, tests/vectors/paper_golden.json).
"""
import hashlib
import json

import numpy as np
import pytest
import scipy
from conftest import VECTORS
from mrseat import kernel
from mrseat.controllers import RENAMED, make
from mrseat.kernel.laws import compiled_form
from mrseat.kernel.plant import CompiledPlant
from mrseat.models.bouc_wen import BoucWenParams
from mrseat.models.plant import Plant
from mrseat.models.road import bump, iso5007
from mrseat.models.seat import SeatParams
from mrseat.scenario import Scenario
from mrseat.simulate import run_closed_loop

pytestmark = pytest.mark.skipif(not kernel.COMPILED, reason="numba's JIT is off: both paths are the reference")

#: one row per law family and inverse the compiled loop has (the float ANFIS inverses have none)
FAMILIES = ["passive", "passive-0.5", "fw-lqg", "fw-lqg-anfis", "fw-adrc-anfis", "fw-pid", "fw-adrc-sky", "fw-hybrid",
            "lqg", "lqg-exact", "hybrid-lc", "skyhook-lc", "adrc-sky", "skyhook", "skyhook-exact", "groundhook",
            "hybrid", "pid", "pid-exact", "adrc", "adrc-tuned-exact", "onoff-skyhook", "active-skyhook", "clipped-lqr",
            "active-lqr", "sky-adapt", "fw-sky-adapt"]
#: the adaptive skyhook with all it adapts in use: severity bands, the end zone, the mass scale
ADAPTIVE = dict(c_sky=200.0, c_sky_2=800.0, c_sky_3=1500.0, sev_1=0.004, sev_2=0.008, t_sev=0.5, x_stop=0.02,
                a_end=1.0, g_end=2000.0, mass_ref=70.0)


def _csv_floor(tmp_path):
    t = np.arange(0, 4.0, 1 / 500.0)
    rng = np.random.default_rng(5)
    a = np.sin(2 * np.pi * 2.3 * t) * 1.5 + 0.3 * rng.standard_normal(len(t))
    path = tmp_path / "floor.csv"
    path.write_text("t [s],a_floor [m/s^2]\n" + "\n".join(f"{x:.6f},{y:.6f}" for x, y in zip(t, a)) + "\n")
    return path


SCENARIOS = {
    "tractor floor": dict(preset="tractor"),
    "paper road": dict(preset="paper"),
    "iso5007": dict(preset="iso5007-2"),
    "end stops hit": dict(preset="iso5007-3", floor_class=3, mass=98.0),
    "delay: whole periods and a fraction": dict(preset="tractor-heavy", delay=0.00127),
    "accelerometers at their full scale": dict(preset="tractor", sensors={"accel_range": 4.0}),
    "the seat as built, the person as measured": dict(preset="tractor", seat="air", person="seated"),
}


def _scenario(kind: str, tmp_path, duration: float = 2.0) -> Scenario:
    if kind == "measured csv":
        return Scenario.from_preset("tractor", input="csv", floor_file=str(_csv_floor(tmp_path)), duration=None)
    ov = dict(SCENARIOS[kind])
    preset = ov.pop("preset")
    sc = Scenario.from_preset(preset, duration=duration, **ov)
    if kind == "end stops hit":  # a narrow stroke: the stops are met
        sc = sc.replace(seat=str(_narrow_seat(tmp_path)))
    return sc


def _narrow_seat(tmp_path):
    doc = json.loads((VECTORS.parents[1] / "src" / "mrseat" / "data" / "seat_table4.json").read_text())
    doc["end_stops"] = {"enabled": True, "travel_limit": {"value": 0.004, "unit": "m"},
                        "stiffness": {"value": 2.0e5, "unit": "N/m"}}
    path = tmp_path / "narrow.json"
    path.write_text(json.dumps(doc))
    return path


def _both(sc: Scenario, name: str, seed: int = 0, **params):
    sc.validate()
    mk = lambda: make(name, sensing=sc.sensing, current_max=sc.damper_params().current_max, **params)  # noqa: E731
    return run_closed_loop(sc, mk(), seed, path="reference"), run_closed_loop(sc, mk(), seed)


def _equal(a: dict, b: dict) -> list[str]:
    return [k for k in a if not np.array_equal(a[k], b[k], equal_nan=True)]


@pytest.mark.parametrize("kind", list(SCENARIOS) + ["measured csv"])
@pytest.mark.parametrize("name", FAMILIES)
def test_compiled_equals_reference_bit_for_bit(name, kind, tmp_path):
    sc = _scenario(kind, tmp_path)
    a, b = _both(sc, name)
    assert not _equal(a, b), f"{name} on {kind}: channels differ: {_equal(a, b)}"
    if kind == "end stops hit" and name == "passive":
        assert b["x_rel"].max() > 0.004 or -b["x_rel"].min() > 0.004  # the case does what it says
    if kind == "accelerometers at their full scale" and name == "passive":
        assert np.count_nonzero(b["clipped"]) > 100


@pytest.mark.parametrize("kind", ["tractor floor", "end stops hit", "the seat as built, the person as measured"])
@pytest.mark.parametrize("name", ["sky-adapt", "fw-sky-adapt"])
def test_the_adaptive_law_is_bit_for_bit_with_all_it_adapts(name, kind, tmp_path):
    sc = _scenario(kind, tmp_path, duration=4.0)
    a, b = _both(sc, name, **ADAPTIVE)
    assert not _equal(a, b), f"{name} on {kind}: channels differ: {_equal(a, b)}"


@pytest.mark.parametrize("kind", ["tractor floor", "iso5007", "end stops hit"])
@pytest.mark.parametrize("name", ["lqg", "lqg-exact", "hybrid-lc", "fw-lqg"])
def test_the_idle_rule_is_bit_for_bit(name, kind, tmp_path):
    """The idle rule (mrseat.controllers.chain) on laws that ship without it, the exact inverse's path among them;
    the shipped adaptive skyhook runs with it in every test above."""
    sc = _scenario(kind, tmp_path)
    a, b = _both(sc, name, idle=True)
    assert not _equal(a, b), f"{name} with the idle rule on {kind}: channels differ: {_equal(a, b)}"
    if kind == "iso5007":  # a smooth floor, the demands often below what 0 A gives: the rule changes what the law does
        c = run_closed_loop(sc, make(name, sensing=sc.sensing, current_max=sc.damper_params().current_max), 0)
        assert not np.array_equal(b["current"], c["current"])


@pytest.mark.parametrize("name", ["sky-adapt", "fw-sky-adapt"])
def test_with_nothing_to_do_the_idle_law_is_the_seat_at_0_A(name, tmp_path):
    """Every gain zero: with the idle rule the law commands 0 A throughout and the seat rides as the passive seat at
    0 A to the bit; without it the limiter's 0 N asks for current after reversals, where the hysteresis opposes
    the motion (the chain then cancels force with current)."""
    sc = _scenario("iso5007", tmp_path, duration=4.0)
    mk = lambda **p: make(name, sensing=sc.sensing, current_max=sc.damper_params().current_max,  # noqa: E731
                          c_sky=0.0, c_sky_2=0.0, c_sky_3=0.0, g_end=0.0, **p)
    idle, off = run_closed_loop(sc, mk(idle=True), 0), run_closed_loop(sc, mk(idle=False), 0)
    zero = run_closed_loop(sc, make("passive", sensing=sc.sensing), 0)
    assert not np.any(idle["current"]) and np.array_equal(idle["x_rel"], zero["x_rel"])
    assert np.count_nonzero(off["current"]) > 0


@pytest.mark.slow
@pytest.mark.parametrize("name", ["passive", "fw-lqg", "lqg", "clipped-lqr"])
def test_a_60_s_run_is_bit_for_bit(name):
    a, b = _both(Scenario.from_preset("tractor", duration=60.0), name, seed=2)
    assert not _equal(a, b)


def test_paper_preset_is_bit_for_bit_the_landed_code():
    doc = json.loads((VECTORS / "paper_golden.json").read_text())
    same_lapack = doc["made_with"] == {"numpy": np.__version__, "scipy": scipy.__version__}
    sc = Scenario.paper(duration=5.0).validate()
    for landed, want in doc["hashes"].items():
        name = RENAMED.get(landed, landed)  # the landed code's 'bound' is 'clipped-lqr'
        h = run_closed_loop(sc, make(name, sensing=sc.sensing, current_max=sc.damper_params().current_max), 0)
        if not same_lapack:
            # another numpy or scipy: the floor's synthesis and the LAPACK-designed gains differ in their last bits
            # (amplified by the loop), so the history is held to its rms, not its bits (paper_golden.json rms_what)
            got = {c: float(np.sqrt(np.mean(np.square(h[c])))) for c in doc["rms"][landed]}
            assert got == pytest.approx(doc["rms"][landed], rel=2e-2, abs=1e-12), \
                f"{landed}: the paper preset's history changed"
            continue
        got = {c: hashlib.sha256(np.ascontiguousarray(h[c], dtype="<f8").tobytes()).hexdigest()[:16] for c in want}
        assert got == want, f"{landed}: the paper preset's history changed"


@pytest.mark.parametrize("seat", [SeatParams(), SeatParams(end_stops=True, travel_limit=0.004),
                                  SeatParams(m0=8.0, kc=6e4, cc=800.0, cushion_mass=1.0, friction=40.0, end_stops=True,
                                             travel_limit=0.006, stop_progression=300.0)],
                         ids=["table4", "stops", "as built: cushion, friction, progressive stops"])
@pytest.mark.parametrize("damper", [BoucWenParams.preset().with_(tau=0.01), BoucWenParams.preset().with_(n=1.4)],
                         ids=["n=1, lag", "n=1.4"])
def test_compiled_plant_steps_as_the_reference(seat, damper):
    exc = iso5007(3, 2.0, 2000, seed=1)
    exc.moving_start = True
    a, b = Plant(exc, seat, damper), CompiledPlant(exc, seat, damper)
    assert a.state_output() == b.state_output()
    rng = np.random.default_rng(0)
    for k in range(3000):
        i = float(rng.uniform(0, 1.5))
        dt = 5e-4
        if k % 7 == 3:  # a command change inside a period, no sample
            assert a.step(i, 1.3e-4, None, False) == b.step(i, 1.3e-4, None, False)
            dt -= 1.3e-4
        force = 100.0 if k % 11 == 0 else None
        assert a.step(i, dt, force, True, k % 5 == 0) == b.step(i, dt, force, True, k % 5 == 0), k
    assert b.t == pytest.approx(a.t)


def test_what_has_no_compiled_form_runs_the_reference():
    sc = Scenario.from_preset("tractor", duration=1.0).validate()
    ctx = sc.context()
    assert compiled_form(make("lqg-anfis"), ctx) is None  # the float ANFIS: numpy's reductions
    a, b = _both(sc, "skyhook-anfis")
    assert not _equal(a, b)


def test_a_plant_already_stepped_runs_the_reference():
    sc = Scenario.from_preset("tractor", duration=1.0).validate()
    ctx = sc.context()
    p = Plant(sc.excitation(0), ctx.seat, ctx.damper)
    p.step(0.0, 0.1)
    h = run_closed_loop(sc.replace(duration=0.5), make("passive"), 0, plant=p)
    assert h["t"][0] == pytest.approx(0.1 + 1 / sc.fs)


def test_bump_through_the_stops_counts_the_same_hits():
    e = bump(0.15, 0.3, 3.0, 2.0, 2000, t_start=0.2)
    s = SeatParams().with_(end_stops=True, travel_limit=0.02)
    a, b = Plant(e, seat=s), CompiledPlant(e, seat=s)
    for _ in range(4000):
        oa, ob = a.step(0.0, 5e-4), b.step(0.0, 5e-4)
    assert oa == ob and oa.stop_hits >= 1


#: every firmware chain over the HIL's frames (the frames twin in C, twin.c)
FW_FAMILIES = [n for n in FAMILIES if n.startswith("fw-")]


@pytest.mark.parametrize("kind", ["tractor floor", "end stops hit", "delay: whole periods and a fraction",
                                  "accelerometers at their full scale",
                                  "the seat as built, the person as measured"])
@pytest.mark.parametrize("name", FW_FAMILIES)
def test_over_frames_compiled_equals_reference_bit_for_bit(name, kind, tmp_path):
    sc = _scenario(kind, tmp_path).replace(frames=True)
    sc.validate()
    mk = lambda: make(name, sensing=sc.sensing, current_max=sc.damper_params().current_max)  # noqa: E731
    ca, cb = mk(), mk()
    a, b = run_closed_loop(sc, ca, 0, path="reference"), run_closed_loop(sc, cb, 0)
    assert not _equal(a, b), f"{name} over frames on {kind}: channels differ: {_equal(a, b)}"
    assert ca.describe() == cb.describe()  # the clipped-signal counts among them
    da, db = ca._driver, cb._driver
    assert (da.outcomes, da.missing, da.last_valid) == (db.outcomes, db.missing, db.last_valid)
    assert ca.last_status == cb.last_status


def test_the_frames_twin_steps_as_the_python_frames_path():
    """Readings past every frame field's range (each saturation counted), a supervisor that trips: the C
    twin's command, its clipped counts and the driver's outcomes are step_frames' to the last bit."""
    from mrseat.kernel.laws import C_CLIPPED, C_CURRENT, C_DEMAND, C_DESIRED, C_FAULTS, NCMD, control
    from mrseat.kernel.plant import NOUT, O_AFLOOR, O_ASEAT, O_CURRENT, O_FORCE, O_VREL, O_XREL
    from mrseat.models.plant import PlantOutput

    sc = Scenario.from_preset("tractor", duration=1.0).replace(frames=True).validate()
    ctx = sc.context()
    ref, twin = make("fw-sky-adapt"), make("fw-sky-adapt")
    ref.reset(ctx)
    form = compiled_form(twin, ctx)
    rng = np.random.default_rng(3)
    cmd, r = np.zeros(NCMD), np.zeros(NOUT)
    fw, fi, fo, ti, to = laws_fw(form)
    for k in range(3000):
        big = 40.0 if k % 97 == 0 else 1.0  # now and then far past the fields' ends
        x, v = 0.02 * big * rng.standard_normal(), 0.3 * big * rng.standard_normal()
        a_s, a_f = 5.0 * big * rng.standard_normal(), 5.0 * big * rng.standard_normal()
        f, i = 300.0 * big * rng.standard_normal(), abs(rng.standard_normal())
        s = PlantOutput(k * ctx.dt, x, v, a_s, a_f, f, i, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0)
        c = ref.step(s)
        r[O_XREL], r[O_VREL], r[O_ASEAT], r[O_AFLOOR], r[O_FORCE], r[O_CURRENT] = x, v, a_s, a_f, f, i
        assert control(form.cp, form.cs, r, cmd, fw, form.fw_ctrl, fi, fo, ti, to) == 0
        got = (cmd[C_CURRENT], cmd[C_DEMAND], cmd[C_DESIRED], int(cmd[C_FAULTS]), int(cmd[C_CLIPPED]))
        assert got == (c.current, c.demand, c.desired, c.faults, c.clipped), k
    form.after()
    assert ref.clipped == twin.clipped and sum(ref.clipped.values()) > 50
    assert ref._driver.outcomes == twin._driver.outcomes
    assert ref.last_status == twin.last_status


def laws_fw(form):
    from mrseat.kernel.laws import fw_step

    return (fw_step(form.fw_address), np.zeros(8, np.int32), np.zeros(8, np.int32), np.zeros(8), np.zeros(8))


def test_the_cache_stamp_covers_every_compiled_file():
    """mrseat.jit's cache stamp hashes every file the compiled paths compile: each file that uses njit is in it
    (a changed callee in one file then recompiles its callers in the others), and each file in it exists."""
    import re
    from pathlib import Path

    from mrseat import jit

    root = Path(jit.__file__).resolve().parent
    uses = {str(p) for p in root.rglob("*.py") if p.name != "jit.py" and re.search(r"\bnjit\(", p.read_text())}
    stamped = set(jit._kernel_sources())
    assert uses <= stamped, sorted(uses - stamped)
    assert all(Path(f).is_file() for f in stamped)
    assert str(root / "models" / "plant.py") in stamped and str(root / "models" / "bouc_wen.py") in stamped
