"""Studies as files (``mrseat simulate --config study.toml``) and parameters on the command line."""
import json
import subprocess
import sys

import pytest
from mrseat import study
from mrseat.study import StudyError

STUDY = """
name = "two floors, two operators"
compare = ["sky8k", "passive"]
operators = [55, 98]
references = false

[scenario]
preset = "tractor"
duration = 1.5
seeds = 2
[scenario.sensors]
accel_noise = 0.004

[scenarios.track]
road = "C"
speed = 4.0
[scenarios.bench]
preset = "iso5007-2"

[controllers.sky8k]
law = "skyhook"
c_sky = 8000
inverse = "exact"
"""


def test_study_builds_cases_times_operators():
    st = study.build(study.tomllib.loads(STUDY), "s.toml")
    assert [c.name for c in st.cases] == ["track-55kg", "track-98kg", "bench-55kg", "bench-98kg"]
    tr, bench = st.cases[0].scenario, st.cases[2].scenario
    assert tr.input == "tractor" and tr.road == "C" and tr.speed == 4.0 and tr.mass == 55.0 and tr.seeds == 2
    assert bench.input == "iso5007" and bench.floor_class == 2 and bench.duration == 1.5
    assert tr.sensor_params().accel_noise == 0.004
    assert st.controllers == ["sky8k", "passive"]
    assert st.specs["sky8k"].law == "skyhook" and st.specs["sky8k"].params == {"c_sky": 8000, "inverse": "exact"}


def test_references_are_added_unless_turned_off():
    st = study.build({"compare": ["skyhook"]}, "s")
    assert st.controllers == list(study.REFERENCES) + ["skyhook"]
    assert study.build({"compare": ["skyhook"]}, "s", references=False).controllers == ["skyhook"]


def test_command_line_overrides_and_params():
    st = study.build(study.tomllib.loads(STUDY), "s.toml", overrides={"duration": 0.5, "mass": 80.0},
                     params=["sky8k.c_sky=4000", "sky2.law=skyhook-exact"], controllers=["sky8k", "sky2"])
    assert [c.name for c in st.cases] == ["track", "bench"]  # --mass replaces the operators
    assert all(c.scenario.duration == 0.5 for c in st.cases)
    assert st.specs["sky8k"].params["c_sky"] == 4000.0 and st.specs["sky2"].law == "skyhook-exact"


@pytest.mark.parametrize("text, msg", [
    ('duraton = 3', "unknown key 'duraton'"),
    ('[scenario]\nduraton = 3', "unknown scenario key 'duraton'"),
    ('[scenario]\npreset = "moon"', "unknown preset 'moon'"),
    ('[scenario]\nspeed = -2', "speed must be positive"),
    ('[controllers.x]\nc_sky = 3', 'controllers.x needs law'),
    ('operators = [0]', "operators must be a list of masses"),
    ('compare = ["a", "a"]\nreferences = false', "named twice"),
    ('compare = ["passive"]\nreferences = false\n[controllers.x]\nlaw = "skyhook"', "is not run"),
    ('x = [', "not valid TOML"),
])
def test_bad_studies_name_the_problem(text, msg):
    with pytest.raises(StudyError, match=msg.replace("[", r"\[")):
        study.build(study.tomllib.loads(text) if "x = [" not in text else study.load_text(text, "s.toml"), "s.toml")


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "mrseat", "simulate", *args], capture_output=True, text=True)


def test_cli_runs_a_study_file_and_records_it(tmp_path):
    f = tmp_path / "study.toml"
    f.write_text(STUDY.replace("operators = [55, 98]", "operators = [55]"))
    out = tmp_path / "out"
    r = _cli("--config", str(f), "--no-plots", "--jobs", "1", "--out", str(out))
    assert r.returncode == 0, r.stderr
    doc = json.loads((out / "results.json").read_text())
    assert [c["name"] for c in doc["cases"]] == ["track-55kg", "bench-55kg"]
    assert doc["study"]["file"] == str(f) and doc["study"]["study"]["controllers"]["sky8k"]["c_sky"] == 8000
    assert doc["cases"][0]["controllers"]["sky8k"]["c_sky"] == 8000
    assert (out / "cases" / "track-55kg" / "timeseries.csv").is_file()
    rows = (out / "summary.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * 2 and rows[1].startswith("track-55kg,tractor,tractor,55,2,sky8k")


def test_cli_param_defines_a_controller(tmp_path):
    r = _cli("--duration", "0.5", "--controllers", "passive,sky8k", "--param", "sky8k.law=skyhook",
             "--param", "sky8k.c_sky=8000", "--no-references", "--no-plots", "--jobs", "1", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    doc = json.loads((tmp_path / "results.json").read_text())
    assert doc["cases"][0]["controllers"]["sky8k"]["c_sky"] == 8000.0


@pytest.mark.parametrize("args, msg", [
    (["--config", "missing.toml"], "study file not found"),
    (["--param", "skyhook.c_sky"], "use NAME.KEY=VALUE"),
    (["--param", "skyhook.c_sky=fast", "--controllers", "skyhook"], "c_sky must be a number"),
    (["--param", "skyhook.warp=1", "--controllers", "skyhook"], "unknown parameter 'warp'"),
    (["--param", "skyhook.c_sky=1", "--controllers", "passive"], "is not run"),
    (["--controllers", "adrc-perfect"], "now the physical '-exact'"),
    (["--preset", "mars"], "unknown scenario preset 'mars'"),
    (["--ideal", "gyro"], "unknown ideal part 'gyro'"),
    (["--tau", "nan"], "argument --tau: nan is not a finite number"),
    (["--fs", "1e9"], "1e+09 Hz is above the range"),
    (["--seeds", "0"], "argument --seeds: 0 is outside 1..1000"),
])
def test_cli_bad_input_gives_one_line(tmp_path, args, msg):
    r = _cli(*args, "--no-references", "--duration", "0.2", "--out", str(tmp_path))
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and msg in lines[0] and "Traceback" not in r.stderr, r.stderr


def test_cli_bad_toml_gives_one_line(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text("[scenario\nx=1")
    r = _cli("--config", str(f), "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and "not valid TOML" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_a_study_files_relative_paths_are_its_folders(tmp_path, monkeypatch):
    """A study that names its own seat file and floor record beside it runs from any working directory;
    a preset's name stays a name."""
    import shutil
    from importlib import resources

    folder = tmp_path / "bench"
    folder.mkdir()
    shutil.copy(str(resources.files("mrseat") / "data" / "seat_table4.json"), folder / "my_seat.json")
    t = [i / 500.0 for i in range(2000)]
    (folder / "floor.csv").write_text("t [s],a_floor [m/s^2]\n" + "".join(f"{x:.4f},{0.5 * (i % 7 - 3):.3f}\n"
                                                                         for i, x in enumerate(t)))
    (folder / "s.toml").write_text('[scenario]\nseat = "my_seat.json"\ndamper = "table2"\n'
                                   '[scenarios.rec]\ninput = "floor.csv"\n')
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    st = study.build(study.load("../bench/s.toml"), "../bench/s.toml", controllers=["passive"], references=False)
    sc = st.cases[0].scenario
    assert sc.seat == str((folder / "my_seat.json").resolve()) and sc.damper == "table2"
    assert sc.floor_file == str((folder / "floor.csv").resolve())
