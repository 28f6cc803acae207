"""No function of the package or of the checkout's tools runs over 80 lines without a comment saying why
(``# long: ...`` in its body): a long function is a choice written down, not an accident (issue 27)."""
import ast
from pathlib import Path

from conftest import REPO

LIMIT = 80  # lines, from the def to the function's last line
MARK = "# long:"


def long_functions(root: Path) -> list[str]:
    """The functions under ``root`` over :data:`LIMIT` lines whose body says nowhere why (:data:`MARK`)."""
    out = []
    for f in sorted(root.rglob("*.py")):
        text = f.read_text()
        lines = text.splitlines()
        for n in ast.walk(ast.parse(text)):
            if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)):
                size = n.end_lineno - n.lineno + 1
                if size > LIMIT and not any(MARK in ln for ln in lines[n.lineno - 1:n.end_lineno]):
                    out.append(f"{f.relative_to(root.parent)}:{n.lineno} {n.name} ({size} lines)")
    return out


def test_every_long_function_says_why():
    bad = long_functions(REPO / "src") + long_functions(REPO / "tools")
    assert not bad, "over 80 lines without a '# long:' comment saying why (split it, or say why not):\n" + "\n".join(bad)


def test_the_length_check_is_not_vacuous(tmp_path):
    body = "\n".join(f"    x{i} = {i}" for i in range(LIMIT))
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "m.py").write_text(f"def long_one():\n{body}\n\n\ndef short():\n    return 1\n\n\n"
                                           f"def said():\n    # long: a table\n{body}\n")
    assert long_functions(tmp_path / "pkg") == ["pkg/m.py:1 long_one (81 lines)"]
