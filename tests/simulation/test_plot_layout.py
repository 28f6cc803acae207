"""Every figure a run writes is laid out inside its canvas: no title, label, tick or legend text cut off at the
edge (the checker draws each figure as it is saved and measures what each axes draws and the figure's own
texts)."""
import matplotlib

matplotlib.use("Agg")

import pytest  # noqa: E402 (the backend first)
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from mrseat import report  # noqa: E402
from mrseat.hil.plots import write_hil_plots  # noqa: E402
from mrseat.hil.runner import run_lockstep  # noqa: E402
from mrseat.simulate import Scenario, compare  # noqa: E402


@pytest.fixture
def layouts(monkeypatch):
    """Each figure saved: the texts (and their figure's size) that reach outside the canvas, by file name."""
    found = {}
    save = Figure.savefig

    def checked(fig, fname, *args, **kwargs):
        fig.canvas.draw()
        r = fig.canvas.get_renderer()
        box = fig.bbox
        out = []
        # what each axes draws (its title, labels, the tick labels inside its view, its legend), then the
        # figure's own texts
        boxes = [(ax.get_title() or ax.get_ylabel() or "an axes", ax.get_tightbbox(r)) for ax in fig.axes]
        boxes += [(t.get_text(), t.get_window_extent(r)) for t in fig.texts if t.get_visible() and t.get_text()]
        boxes += [("a figure legend", lg.get_window_extent(r)) for lg in fig.legends]
        for what, e in boxes:
            if e is not None and (e.x0 < box.x0 - 1 or e.y0 < box.y0 - 1 or e.x1 > box.x1 + 1 or e.y1 > box.y1 + 1):
                out.append(f"{what[:40]}: {e.x0:.0f}..{e.x1:.0f} x {e.y0:.0f}..{e.y1:.0f} in {box.x1:.0f} x {box.y1:.0f}")
        found[str(fname).rsplit("/", 1)[-1]] = out
        return save(fig, fname, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", checked)
    return found


def test_the_comparison_and_hil_figures_keep_their_text_inside(tmp_path, layouts):
    sc = Scenario(duration=6.0, seeds=1, fs=1000).validate()
    results, histories, _ = compare(sc, ["passive", "passive-ref", "fw-sky-adapt", "clipped-lqr"], jobs=1,
                                    progress=False)
    paths = report.write_plots(tmp_path / "c", histories, sc.fs, results=results, title="a case with a long name")
    res = run_lockstep(Scenario(duration=2.0, fs=1000).validate(), "fw-sky-adapt", bus="virtual")
    paths += write_hil_plots(tmp_path / "h", res.history, res.stats, 1000.0, title="fw-sky-adapt")
    assert len(layouts) == len(paths) >= 7
    for p in paths:
        assert p.stat().st_size > 20_000 and p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", p
    cut = {name: texts for name, texts in layouts.items() if texts}
    assert not cut, cut


def test_the_checker_sees_a_title_cut_off(tmp_path, layouts):
    fig = Figure(figsize=(4, 3))
    FigureCanvasAgg(fig)  # as pyplot's Agg backend gives every figure
    ax = fig.add_subplot()
    ax.set_title("a title far too long for its figure " * 4)
    fig.savefig(tmp_path / "cut.png")
    assert layouts["cut.png"] and "a title far too long" in layouts["cut.png"][0]
