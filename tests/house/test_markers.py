"""Tests that need an external tool carry its marker (conftest.TOOL_MARKERS), so they can be chosen or left out
from the command line: ``pytest -m qemu``, ``pytest -m "not guest"``."""
import json
import os
import subprocess
import sys

from conftest import REPO


def test_tools_select_their_tests(tmp_path):
    out = tmp_path / "markers.json"
    r = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:xdist", "tests"],
                       capture_output=True, text=True, cwd=REPO, timeout=300,
                       env={**os.environ, "MRS_MARKERS_OUT": str(out)})
    assert r.returncode == 0, r.stdout[-2000:]
    marked = json.loads(out.read_text())

    def files(marker):
        return {node.split("::")[0] for node, ms in marked.items() if marker in ms}

    assert files("guest") == {"tests/hil/test_guest.py"}
    assert "tests/firmware/test_target.py" in files("qemu") and "tests/firmware/test_target.py" in files("misra")
    assert {"tests/firmware/test_cross.py", "tests/firmware/test_target.py"} <= files("cross")
    assert files("clang") == {"tests/firmware/test_fuzz.py"}
    assert files("browser") == {"tests/hil/test_hil_view.py"}
    assert not any(ms for node, ms in marked.items() if node.startswith("tests/house/"))
