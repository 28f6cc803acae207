"""The public API has docstrings, and their numpydoc sections render: every public function, class and
method of the package (the CLI, the tools and the HIL runner are commands, not API) says what it does,
and no ``name : type  description`` entry is squeezed onto one line (numpydoc would read the
description as part of the type). Every parameter of a public callable with two or more is named in its
docstring (as a word: ``x`` or a numpydoc entry), except those listed in ``undocumented_parameters.txt``, a
list that may only shrink."""
import importlib
import inspect
import pkgutil
import re
from pathlib import Path

import mrseat

SKIP = ("mrseat.cli", "mrseat.hil", "mrseat._", "mrseat.gen.__main__")
SQUEEZED = re.compile(r"^\s+[a-z_][a-z_0-9, ]* : \S.*?\S {2,}\S", re.M)


def _public():
    names = ["mrseat"] + [m.name for m in pkgutil.walk_packages(mrseat.__path__, "mrseat.") if not m.name.startswith(SKIP)]
    for name in names:
        mod = importlib.import_module(name)
        yield name, mod
        for an, obj in vars(mod).items():
            if an.startswith("_") or getattr(obj, "__module__", None) != name:
                continue
            if inspect.isfunction(obj) or inspect.isclass(obj):
                yield f"{name}.{an}", obj
            if inspect.isclass(obj):
                for mn, mo in vars(obj).items():
                    if mn.startswith("_"):
                        continue
                    f = mo.fget if isinstance(mo, property) else getattr(mo, "__func__", mo)
                    if inspect.isfunction(f):
                        yield f"{name}.{an}.{mn}", f


def test_every_public_definition_has_a_docstring():
    missing = [q for q, o in _public() if not inspect.getdoc(o)]
    assert not missing, "no docstring: " + ", ".join(missing)


def test_no_numpydoc_entry_is_squeezed_onto_one_line():
    bad = [f"{q}: {m.group(0).strip()}" for q, o in _public() for m in SQUEEZED.finditer(inspect.getdoc(o) or "")]
    assert not bad, "\n".join(bad)


def test_the_squeeze_check_is_not_vacuous():
    assert SQUEEZED.search("    mass : float  operator mass [kg]")
    assert not SQUEEZED.search("    mass : float\n        operator mass [kg]")


ALLOWED = Path(__file__).with_name("undocumented_parameters.txt")


def _undocumented() -> set[str]:
    """``qualname: parameter`` for each parameter a public callable (two parameters or more, self, cls, *args
    and **kwargs not counted) does not name in its docstring."""
    out = set()
    for q, o in _public():
        if not inspect.isfunction(o):
            continue
        ps = [p for p in inspect.signature(o).parameters.values()
              if p.name not in ("self", "cls") and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
        doc = inspect.getdoc(o) or ""
        if len(ps) >= 2:
            out |= {f"{q}: {p.name}" for p in ps
                    if not re.search(rf"(?<![A-Za-z0-9_]){re.escape(p.name)}(?![A-Za-z0-9_])", doc)}
    return out


def test_every_parameter_is_named_in_its_docstring_and_the_allow_list_only_shrinks():
    allowed = {ln.strip() for ln in ALLOWED.read_text().splitlines() if ln.strip() and not ln.startswith("#")}
    now = _undocumented()
    new = sorted(now - allowed)
    assert not new, "parameters no docstring names (name them): " + ", ".join(new)
    fixed = sorted(allowed - now)
    assert not fixed, f"named now: remove from {ALLOWED.name}: " + ", ".join(fixed)
