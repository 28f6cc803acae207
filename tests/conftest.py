"""Shared test set-up: the hypothesis profiles, the repository root, and :func:`need`, the one place
that decides what a test does when a tool it needs is missing.

``need("qemu-system-arm", modules=["can_remote"])`` skips the test with the command that installs what
is missing; with ``MRS_REQUIRE=1`` (what ``.ci/run`` sets) it fails instead, so CI can never pass by
skipping. Tests import it: ``from conftest import need``.

A test that needs an external tool is also marked for it (:data:`TOOL_MARKERS`, from the tools its ``need``
calls name), so ``pytest -m qemu`` (or ``-m "not guest"``) selects by tool.
"""
import importlib.util
import inspect
import json
import os
import re
import shutil
from pathlib import Path

import pytest
from hypothesis import settings

settings.register_profile("ci", max_examples=200, deadline=None)
settings.register_profile("dev", max_examples=60, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))

REPO = Path(__file__).resolve().parents[1]
VECTORS = REPO / "tests" / "vectors"

#: how to install each external tool or module a test may need (Debian/Ubuntu)
INSTALL = {
    "arm-none-eabi-gcc": "apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi",
    "qemu-system-arm": "apt-get install qemu-system-arm",
    "qemu-system-x86_64": "apt-get install qemu-system-x86",
    "cppcheck": "apt-get install cppcheck",
    "chromium": "apt-get install chromium chromium-driver",
    "chromedriver": "apt-get install chromium-driver",
    "selenium": "pip install -e '.[test]'",
    "bokeh": "pip install -e '.[view]'",
    "clang": "apt-get install clang libclang-rt-14-dev",
    "libclang_rt": "apt-get install libclang-rt-14-dev",
    "apt-get": "a Debian or Ubuntu machine (apt-get download fetches the guest's kernel)",
    "can_remote": "pip install -e '.[test]' (python-can-remote)",
    "optuna": "pip install -e '.[tune]'",
    "distributed": "pip install -e '.[tune]'",
}


#: the marker of each external tool (registered in pyproject.toml): a test whose ``need`` names the tool gets it
TOOL_MARKERS = {"arm-none-eabi-gcc": "cross", "qemu-system-arm": "qemu", "qemu-system-x86_64": "guest",
                "cppcheck": "misra", "clang": "clang", "chromium": "browser"}
_NEED = re.compile(r"\b_?need\(([^)]*)\)")


def _tools_named(src: str) -> set[str]:
    return {t for args in _NEED.findall(src) for t in re.findall(r"[\"']([^\"']+)[\"']", args)}


def pytest_collection_modifyitems(items):
    """Mark each test with the tools its ``need`` calls name (:data:`TOOL_MARKERS`)."""
    for item in items:
        fn = getattr(item, "function", None)
        try:
            src = inspect.getsource(fn) if fn is not None else ""
        except (OSError, TypeError):
            continue
        named = _tools_named(src)
        for hname, helper in vars(inspect.getmodule(fn)).items():  # the module's own _need_* helpers it calls
            if hname.startswith("_need") and callable(helper) and re.search(rf"\b{hname}\(", src):
                named |= _tools_named(inspect.getsource(helper))
        for tool in sorted(named & set(TOOL_MARKERS)):
            item.add_marker(TOOL_MARKERS[tool])
    if os.environ.get("MRS_MARKERS_OUT"):  # tests/house/test_markers.py reads what was marked
        Path(os.environ["MRS_MARKERS_OUT"]).write_text(json.dumps(
            {i.nodeid: sorted({m.name for m in i.iter_markers()} & set(TOOL_MARKERS.values())) for i in items}))


def required() -> bool:
    """True when a missing tool must fail the test (``MRS_REQUIRE=1``: CI)."""
    return os.environ.get("MRS_REQUIRE") == "1"


def missing(what: str, why: str = "") -> None:
    """Skip (or, with MRS_REQUIRE=1, fail) because ``what`` is not there."""
    how = INSTALL.get(what, "")
    msg = f"{what} is not available{(' (' + why + ')') if why else ''}" + (f": {how}" if how else "")
    if required():
        pytest.fail(f"MRS_REQUIRE=1 but {msg}")
    pytest.skip(msg)


def need(*tools: str, modules=()) -> None:
    """Every program in ``tools`` on the PATH and every module in ``modules`` importable, or skip/fail."""
    for t in tools:
        if shutil.which(t) is None:
            missing(t)
    for m in modules:
        if importlib.util.find_spec(m) is None:
            missing(m)


@pytest.fixture(scope="session")
def repo_root():
    return str(REPO)
