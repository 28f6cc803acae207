"""The public API has docstrings, and their numpydoc sections render: every public function, class and
method of the package (the CLI, the tools and the HIL runner are commands, not API) says what it does,
and no ``name : type  description`` entry is squeezed onto one line (numpydoc would read the
description as part of the type)."""
import importlib
import inspect
import pkgutil
import re

import mrseat

SKIP = ("mrseat.cli", "mrseat.tools", "mrseat.hil", "mrseat._")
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
