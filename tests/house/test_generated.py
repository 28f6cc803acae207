"""Every generated file (firmware tables, frames codec, ANFIS tables, the image's configuration, the vector
files) is what its generator writes today: one command checks them all (python -m tools.regenerate)."""
import re

import pytest
from mrseat import gen
from mrseat.gen import tables
from mrseat.gen.contract import checkout

from tools import regenerate


def test_every_generated_file_is_fresh(capsys):
    assert regenerate.main(["--check"]) == 0, capsys.readouterr().out


def test_a_stale_file_is_named(tmp_path, monkeypatch, capsys):
    """The check compares for real: one changed byte in a copy of the tables is caught and named."""
    gen = tmp_path / "generated"
    gen.mkdir()
    for name, text in tables.render().items():
        (gen / name).write_text(text)
    (gen / "mrs_tables.c").write_text((gen / "mrs_tables.c").read_text().replace("0x", "0X", 1))
    monkeypatch.setattr(regenerate, "generators", lambda: (("tables", tables.render, gen),))
    monkeypatch.setattr(regenerate, "REPO", tmp_path)
    assert regenerate.main(["--check"]) == 1
    assert "mrs_tables.c" in capsys.readouterr().out


@pytest.mark.parametrize("header, guard", [("mrs_tables.h", "MRS_TABLES_FORMAT"),
                                           ("mrs_anfis_model.h", "MRS_ANFIS_MODEL_FORMAT"),
                                           ("mrs_anfis_lookup.h", "MRS_ANFIS_LOOKUP_FORMAT")])
def test_generated_headers_carry_version_hash_and_format(header, guard):
    text = (regenerate.GENERATED / header).read_text()
    assert "version" in text.splitlines()[0] and "hash" in text.lower() and f"#define {guard}" in text


def test_the_configuration_carries_version_hash_and_layout_guard():
    c = (regenerate.GENERATED / "mrs_config_default.c").read_text()
    assert "version" in c.splitlines()[0] and "Content hash" in c
    h = (regenerate.REPO / "firmware" / "include" / "mrs" / "controller.h").read_text()
    layout = re.search(r"#define MRS_CONFIG_LAYOUT (\d+)", h).group(1)  # the header's, which the file must match
    assert f"#if !defined(MRS_CONFIG_LAYOUT) || (MRS_CONFIG_LAYOUT != {layout})" in c and "#error" in c


def test_every_format_guard_has_an_error_in_the_c():
    """Each format guard mrseat.gen's docstring names is tested by an #if ... #error in a C file that
    includes its header: a stale generated file cannot compile, as the docstring says."""
    doc = gen.__doc__.split("format guard", 1)[1].split(";")[0]
    guards = re.findall(r"``(MRS_[A-Z_]+)``", doc)
    assert len(guards) == 5, guards
    c_files = [p for d in ("src", "generated", "include") for p in (regenerate.REPO / "firmware" / d).rglob("*.[ch]")]
    texts = {p: p.read_text() for p in c_files}
    for g in guards:
        checked = [p for p, t in texts.items()
                   if re.search(rf"#if[^\n]*\b{g}\b[^\n]*\n#error ", t)]
        assert checked, f"{g}: no #if ... #error in the firmware's C"
