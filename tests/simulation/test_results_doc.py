"""The results documents are written from results.json by one command."""
import json

from mrseat.scenario import Scenario
from tools import results


def _doc(tmp_path):
    sc = Scenario.paper(duration=1.0).validate()
    m = {"aw_operator": 1.0, "vdv_operator": 2.0, "seat_factor": 0.5, "seat_factor_surface": 0.4, "travel_rms": 0.01,
         "stop_hits": 0.0, "damper_power": 10.0, "current_mean": 0.1}
    res = {n: {k: {"mean": v * f, "sd": 0.0, "values": [v * f]} for k, v in m.items()}
           | {"aw_floor": {"mean": 2.0, "sd": 0.0, "values": [2.0]}}
           for n, f in (("passive", 1.0), ("passive-ref", 0.8), ("preview-limit", 0.5), ("clipped-lqr", 0.6),
                        ("skyhook", 0.75), ("fw-sky-adapt", 0.7))}
    doc = {"schema": "mrseat-results/2", "mrseat_version": "x", "study": {"study": {"name": "test study"}},
           "cases": [{"name": "paper", "scenario": sc.to_dict(), "notes": sc.notes(), "results": res,
                      "controllers": {"clipped-lqr": {"tuning": {"r": 1e-6, "q_travel": 0.0, "floor_hz": 0.0,
                                                           "tuning_seeds": [1000, 1001], "constraint_met": True}}}}]}
    p = tmp_path / "results" / "paper" / "results.json"
    p.parent.mkdir(parents=True)
    p.write_text(json.dumps(doc))
    return doc


def test_tables_and_readme_block_are_written(tmp_path):
    _doc(tmp_path)
    (tmp_path / "README.md").write_text("intro\n<!-- results:begin -->\nold\n<!-- results:end -->\nafter\n")
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "seat.md").write_text("a\n<!-- damper-spec:begin -->\nold\n<!-- damper-spec:end -->\nb\n")
    written = results.write_docs(tmp_path, names=("paper",))
    assert written == ["docs/results.md", "docs/seat.md", "README.md"]
    md = (tmp_path / "docs" / "results.md").read_text()
    # a_w against passive, passive-ref; the share of the preview limit's gain
    assert "| `skyhook` | 0.750 ± 0.000 |" in md and "| -25.0 % | -6.2 % | 50 % |" in md
    assert "`fw-sky-adapt` against `passive-ref`: a_w × 0.87, SEAT × 0.87" in md and "the MR seat wins" in md
    assert "Best seat on a_w with no more end-stop hits than `passive-ref`: `fw-sky-adapt`" in md  # no limit, no LQR
    spec = (tmp_path / "docs" / "seat.md").read_text()
    assert "old" not in spec and "| stroke velocity [m/s] |" in spec
    assert "mrseat simulate --config paper" in md and "r = 1e-06" in md
    readme = (tmp_path / "README.md").read_text()
    assert "old" not in readme and readme.startswith("intro") and readme.rstrip().endswith("after")
    assert "not a cab floor" in readme
