"""The package's import graph by layer: ``python -m tools.import_graph [--inner]``.

Every module of the package (``src/mrseat``: the folder is the import path) and of the checkout's
development tools (``tools/``, imported as ``tools``, not in the wheel) gets a layer; an import of a module in a higher layer is an upward import. Prints the edges between
layers (``--inner``: also the imports inside functions, with their count), the upward ones, and the
imports inside functions that do not say why they are not at the top (a comment on the line or above
the block); exits 1 when there is either. The test ``tests/house/test_layers.py`` runs the same check.

Layers, bottom to top (a module may import its own layer and those below); a folder is one layer, and a
module's layer is its longest listed prefix:

0. the base: errors, presets, staged outputs, records, Ctrl-C, the scenario fields' ranges, presets and
   words, where runs run (workers), numba's switch (jit); the CAN side (``can/``: frames of the DBC, E2E)
1. the physics (``models/``), the firmware from Python (``fw/``: fixed point, tables, coefficients, the
   binding, the twins, the image in the loop), the comfort measures (metrics), the ANFIS network
2. the actuator path (``actuator/``), the compiled loop (``kernel/``), the controllers (``controllers/``),
   the ANFIS inverse the controllers use
3. the studies: scenario, simulation, study, tune, design, seat test, identification, the preview limit,
   report, the ANFIS training (``training/``)
4. the HIL (``hil/``)
5. the firmware generators (``gen/``) and the CLI (``cli/``)
6. the checkout's development tools (``tools``: vectors, cost, results, benches, the guest)
"""
from __future__ import annotations

import argparse
import ast
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
ROOTS = {"mrseat": REPO / "src" / "mrseat", "tools": REPO / "tools"}

LAYERS = {
    0: ["mrseat", "mrseat.checkout", "mrseat.errors", "mrseat.presets", "mrseat.outputs", "mrseat.records", "mrseat.interrupts",
        "mrseat.ranges", "mrseat.scenario_presets", "mrseat.workers", "mrseat.jit", "mrseat._ffi_build", "mrseat.can"],
    1: ["mrseat.models", "mrseat.fw", "mrseat.metrics", "mrseat.anfis.model"],
    2: ["mrseat.actuator", "mrseat.kernel", "mrseat.controllers", "mrseat.anfis"],
    3: ["mrseat.scenario", "mrseat.simulate", "mrseat.study", "mrseat.tune", "mrseat.design", "mrseat.seat_test",
        "mrseat.identify", "mrseat.preview", "mrseat.report", "mrseat.training"],
    4: ["mrseat.hil"],
    5: ["mrseat.gen", "mrseat.cli", "mrseat.__main__"],
    6: ["tools"],
}


def layer_of(mod: str) -> int:
    """The layer of a module: the longest prefix listed in :data:`LAYERS`."""
    best, depth = None, -1
    for lay, names in LAYERS.items():
        for n in names:
            if (mod == n or mod.startswith(n + ".")) and n.count(".") > depth:
                best, depth = lay, n.count(".")
    if best is None:
        raise KeyError(mod)
    return best


def modules() -> dict[str, Path]:
    out = {}
    for pkg, root in ROOTS.items():
        for f in root.rglob("*.py"):
            if "bench" in f.parts or "__pycache__" in f.parts:
                continue
            rel = f.relative_to(root).with_suffix("")
            parts = [p for p in rel.parts if p != "__init__"]
            out[".".join([pkg, *parts])] = f
    return out


def imports(mod: str, path: Path):
    """(imported module, inside a function?) for every mrseat import of ``mod``."""
    tree = ast.parse(path.read_text(), str(path))
    pkg = mod if path.name == "__init__.py" else mod.rsplit(".", 1)[0]
    inner_nodes = set()
    for fn in ast.walk(tree):
        if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
            for n in ast.walk(fn):
                inner_nodes.add(id(n))
    for n in ast.walk(tree):
        if isinstance(n, ast.ImportFrom):
            if n.level:
                base = pkg.split(".")
                base = base[: len(base) - (n.level - 1)]
                target = ".".join(base + ([n.module] if n.module else []))
            else:
                target = n.module or ""
            if not target.startswith(("mrseat", "tools")):
                continue
            names = [target + "." + a.name for a in n.names]
            yield from ((t, id(n) in inner_nodes) for t in names)
        elif isinstance(n, ast.Import):
            for a in n.names:
                if a.name.startswith(("mrseat", "tools")):
                    yield a.name, id(n) in inner_nodes


def edges():
    mods = modules()
    known = set(mods)
    for mod, path in sorted(mods.items()):
        for target, inner in imports(mod, path):
            while target not in known and "." in target:  # from pkg import name: the name is not a module
                target = target.rsplit(".", 1)[0]
            if target == mod or target not in known:
                continue
            yield mod, target, inner


def upward():
    return [(a, b, inner) for a, b, inner in edges() if layer_of(b) > layer_of(a)]


def _explained(lines: list[str], k: int) -> bool:
    """Whether the import on line ``k`` (0-based) says why it is inside a function: a comment on its
    line, or on the nearest line above it that is not blank, or that line an import that says why (a
    block of imports under one comment)."""
    if "#" in lines[k]:
        return True
    j = k - 1
    while j >= 0 and not lines[j].strip():
        j -= 1
    if j < 0:
        return False
    above = lines[j].strip()
    if above.startswith("#"):
        return True
    if above.startswith(("import ", "from ")) or above.startswith(")"):  # the block goes on upward
        while j > 0 and not lines[j].strip().startswith(("import ", "from ")):
            j -= 1  # a parenthesised name list: back to its first line
        return _explained(lines, j)
    return False


def unexplained_inner_imports() -> list[tuple[str, int, str]]:
    """``(file, line, imported module)`` of every import inside a function (any module, not only
    mrseat's) that does not say why it is not at the top of its module (:func:`_explained`)."""
    out = []
    for _, path in sorted(modules().items()):
        text = path.read_text()
        lines = text.splitlines()
        for fn in ast.walk(ast.parse(text, str(path))):
            if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for n in ast.walk(fn):
                if isinstance(n, (ast.Import, ast.ImportFrom)) and not _explained(lines, n.lineno - 1):
                    name = n.names[0].name if isinstance(n, ast.Import) else "." * n.level + (n.module or "")
                    out.append((str(path.relative_to(REPO)), n.lineno, name))
    return sorted(set(out))


def private_uses() -> list[tuple[str, int, str]]:
    """``(file, line, module.name)`` of every private name (one leading underscore) that a module takes from
    another mrseat module: ``from .x import _name``, or ``x._name`` on a module it imported."""
    mods = modules()
    out = []
    for mod, path in sorted(mods.items()):
        tree = ast.parse(path.read_text(), str(path))
        pkg = mod if path.name == "__init__.py" else mod.rsplit(".", 1)[0]
        aliases = {}  # a local name bound to an mrseat module -> that module
        for n in ast.walk(tree):
            if isinstance(n, ast.ImportFrom):
                base = pkg.split(".")[: len(pkg.split(".")) - (n.level - 1)] if n.level else []
                target = ".".join(base + ([n.module] if n.module else [])) if n.level else (n.module or "")
                if not target.startswith("mrseat"):
                    continue
                for a in n.names:
                    if f"{target}.{a.name}" in mods:
                        aliases[a.asname or a.name] = f"{target}.{a.name}"
                    elif a.name.startswith("_") and not a.name.startswith("__") and target != mod:
                        out.append((str(path.relative_to(REPO)), n.lineno, f"{target}.{a.name}"))
            elif isinstance(n, ast.Import):
                for a in n.names:
                    if a.name in mods and a.asname:
                        aliases[a.asname] = a.name
        for n in ast.walk(tree):
            if (isinstance(n, ast.Attribute) and isinstance(n.value, ast.Name) and n.value.id in aliases
                    and n.attr.startswith("_") and not n.attr.startswith("__") and aliases[n.value.id] != mod):
                out.append((str(path.relative_to(REPO)), n.lineno, f"{aliases[n.value.id]}.{n.attr}"))
    return sorted(set(out))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--inner", action="store_true", help="count the imports inside functions too")
    a = ap.parse_args(argv)
    es = list(edges())
    inner = [e for e in es if e[2]]
    print(f"{len(modules())} modules, {len(es)} imports of mrseat modules, {len(inner)} of them inside functions")
    if a.inner:
        for m, t, _ in inner:
            print(f"  inner: {m} -> {t}")
    bare = unexplained_inner_imports()
    print(f"{len(bare)} import(s) inside functions without a comment saying why")
    for f, ln, name in bare:
        print(f"  {f}:{ln}: import of {name} inside a function, no reason given")
    private = private_uses()
    for f, ln, name in private:
        print(f"  {f}:{ln}: takes the private {name}")
    print(f"{len(private)} private name(s) taken from another module")
    up = upward()
    for m, t, i in up:
        print(f"UPWARD: {m} (layer {layer_of(m)}) -> {t} (layer {layer_of(t)}){' [inside a function]' if i else ''}")
    print(f"{len(up)} upward import(s)")
    return 1 if up or bare or private else 0


if __name__ == "__main__":
    sys.exit(main())
