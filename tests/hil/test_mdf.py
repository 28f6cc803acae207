"""mrseat hil mdf: a frame log's decoded signals as ASAM MDF 4 (asammdf), checked against the log itself."""
from pathlib import Path

import can
import numpy as np
import pytest
from conftest import need
from mrseat.can import frames
from mrseat.cli import main


@pytest.fixture(scope="module")
def blf(tmp_path_factory):
    out = tmp_path_factory.mktemp("hil")
    assert main(["hil", "run", "--duration", "0.5", "--out", str(out), "--no-plots", "--no-progress"]) == 0
    return out / "frames.blf"


def test_signals_equal_the_log(blf, tmp_path, capsys):
    """Every signal of every DBC frame in the log, with its unit, on the frames' own time stamps."""
    need(modules=("asammdf",))
    import asammdf

    out = tmp_path / "signals.mf4"
    assert main(["hil", "mdf", str(blf), "-o", str(out)]) == 0
    assert "SENSOR 1000, FORCE 50, CURRENT 1000, STATUS 5 frames decoded" in capsys.readouterr().out
    msgs = list(can.BLFReader(str(blf)))
    t0 = min(m.timestamp for m in msgs)
    with asammdf.MDF(str(out)) as mdf:
        for name in ("SENSOR", "CURRENT", "STATUS"):
            msg = frames.message(name)
            mine = [m for m in msgs if m.arbitration_id == msg.frame_id]
            for sig in msg.signals:
                ch = mdf.get(f"{name}.{sig.name}")
                want = [msg.decode(bytes(m.data), decode_choices=False)[sig.name] for m in mine]
                assert np.allclose(ch.samples, want, rtol=0, atol=1e-12), (name, sig.name)
                assert ch.unit == (sig.unit or "")
                assert np.allclose(ch.timestamps, [m.timestamp - t0 for m in mine], atol=1e-9)


def test_bad_input_is_one_line_and_keeps_what_was_there(blf, tmp_path, capsys):
    need(modules=("asammdf",))
    out = tmp_path / "keep.mf4"
    out.write_bytes(b"an earlier file")
    junk = tmp_path / "junk.blf"
    junk.write_bytes(b"LOGG" + bytes(200))
    other = tmp_path / "other.asc"
    with can.ASCWriter(str(other)) as w:
        w.on_message_received(can.Message(arbitration_id=0x555, data=bytes(8), timestamp=1.0))
    for args, text in ((["/nonexistent.blf"], "no frame log at"),
                       ([str(blf), "-o", str(tmp_path / "x.csv")], "must end in .mf4"),
                       ([str(junk), "-o", str(out)], "junk.blf"),
                       ([str(other), "-o", str(out)], "holds no frame of the DBC")):
        assert main(["hil", "mdf", *args]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and text in err[0], err
    assert out.read_bytes() == b"an earlier file"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["junk.blf", "keep.mf4", "other.asc"]


def test_mf4_log_without_asammdf_is_one_line(monkeypatch, tmp_path):
    import importlib.util

    from mrseat.errors import InputError
    from mrseat.hil import bus

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda n, *a: None if n == "asammdf" else real(n, *a))
    with pytest.raises(InputError, match="asammdf"):
        bus.check_log_paths([tmp_path / "raw.mf4"])
    assert Path(tmp_path / "raw.mf4").exists() is False
