"""mrseat demo: one report that links both runs, shows the HIL equal to the offline loop on its seed and duration,
and defines every row name; --quick runs it short."""
import re
import subprocess
import sys

from mrseat.cli.demo import DEMO_CONTROLLERS
from mrseat.controllers import FW_CONTROLLERS, OTHER_NAMES
from mrseat.controllers.glossary import describe

FALLBACK = describe("a-name-nobody-made")


def test_every_row_a_report_shows_is_defined():
    names = [*DEMO_CONTROLLERS.split(","), *OTHER_NAMES, *FW_CONTROLLERS, "skyhook-anfis", "passive-0.5"]
    undefined = [n for n in names if describe(n) == FALLBACK]
    assert not undefined, undefined
    assert describe("passive-0.5") == "constant current 0.5 A" and "sky-adapt" in describe("fw-sky-adapt")
    assert ":mod:" not in describe("clipped-lqr") and "``" not in describe("active-lqr")  # plain text


def test_quick_demo_writes_one_report(tmp_path):
    out = tmp_path / "demo"
    r = subprocess.run([sys.executable, "-m", "mrseat", "demo", "--quick", "--jobs", "1", "--out", str(out)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    rep = (out / "report.md").read_text()
    m = re.search(r"All (\d+) figures of results.json are equal bit for bit", rep)
    assert m and int(m.group(1)) > 10, rep[:3000]
    assert "**no**" not in rep and "--quick` runs are too short" in rep
    for link in re.findall(r"\]\(([^)]+)\)", rep):  # every link points at what the runs wrote
        assert (out / link).exists(), link
    rows = re.findall(r"^\| `([^`]+)` \|", rep, re.M)
    defined = re.findall(r"^- `([^`]+)`: ", rep, re.M)
    assert rows and set(rows) <= set(defined), set(rows) - set(defined)
    assert not list(out.glob(".partial-*"))
