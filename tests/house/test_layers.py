"""The package's layers point one way (tools/import_graph.py: data at the bottom, the CLI on top): no
module imports one of a higher layer, at the top or inside a function, and nothing below the tools
imports a generator at run time."""
from tools import import_graph


def test_every_module_has_a_layer():
    for mod in import_graph.modules():
        import_graph.layer_of(mod)  # KeyError names a module nobody placed


def test_no_import_runs_upward():
    up = import_graph.upward()
    assert not up, "\n".join(f"{a} (layer {import_graph.layer_of(a)}) imports {b} (layer {import_graph.layer_of(b)})"
                             for a, b, _ in up)


def test_the_check_catches_an_upward_import(tmp_path, monkeypatch):
    """The check is not vacuous: a data-layer module importing the simulation is reported."""
    real = import_graph.imports

    def fake(mod, path):
        yield from real(mod, path)
        if mod == "mrseat.errors":
            yield "mrseat.simulate", True

    monkeypatch.setattr(import_graph, "imports", fake)
    assert ("mrseat.errors", "mrseat.simulate", True) in import_graph.upward()


def test_every_import_inside_a_function_says_why():
    """Imports sit at the top of their module unless a comment says why (a cycle, a heavy library on
    first use, the CLI's fast start)."""
    bare = import_graph.unexplained_inner_imports()
    assert not bare, "\n".join(f"{f}:{ln}: {name}" for f, ln, name in bare)


def test_the_reason_check_is_not_vacuous():
    lines = ["def f():", "    import os", "", "def g():", "    # numpy on first use", "    import numpy",
             "    from math import pi", "    x = 1", "    import sys  # a cycle"]
    assert not import_graph._explained(lines, 1)
    assert import_graph._explained(lines, 5) and import_graph._explained(lines, 6)
    assert import_graph._explained(lines, 8)


def test_no_module_takes_a_private_name_of_another():
    private = import_graph.private_uses()
    assert not private, "\n".join(f"{f}:{ln}: {name}" for f, ln, name in private)


def test_the_private_check_is_not_vacuous(tmp_path, monkeypatch):
    """A module that imports another's private function, or reads one off a module it imported, is reported."""
    (tmp_path / "x.py").write_text("from .models.plant import _hidden\nfrom .models import bouc_wen\nbouc_wen._inner(1)\n"
                                   "from .models.seat import SeatParams\nbouc_wen.__doc__\n")
    real = import_graph.modules()
    monkeypatch.setattr(import_graph, "modules", lambda: {**real, "mrseat.x": tmp_path / "x.py"})
    monkeypatch.setattr(import_graph, "REPO", tmp_path)
    found = {name for f, _, name in import_graph.private_uses() if f == "x.py"}
    assert found == {"mrseat.models.plant._hidden", "mrseat.models.bouc_wen._inner"}, found
