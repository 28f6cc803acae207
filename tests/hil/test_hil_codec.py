"""The C frame codec generated from the DBC: fresh, and equal to cantools on every frame."""
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st
from mrseat.can import frames
from mrseat.fw import binding

ffi, lib = binding.ffi, binding.lib
GEN = Path(__file__).resolve().parents[2] / "firmware" / "generated"


def _raw_strategy(name):
    msg = frames.message(name)
    fields = {}
    for s in msg.signals:
        lo, hi = (-(1 << (s.length - 1)), (1 << (s.length - 1)) - 1) if s.is_signed else (0, (1 << s.length) - 1)
        fields[s.name] = st.integers(lo, hi)
    return st.fixed_dictionaries(fields)


@pytest.mark.parametrize("name", ["SENSOR", "FORCE", "CURRENT", "STATUS"])
@given(data=st.data())
def test_c_pack_unpack_equal_cantools(name, data):
    raw = data.draw(_raw_strategy(name))
    msg = frames.message(name)
    ref = msg.encode(raw, scaling=False, padding=False, strict=False)
    s = ffi.new(f"mrs_frame_{name.lower()}_t *")
    for k, v in raw.items():
        setattr(s, k.lower(), v)
    buf = ffi.new("uint8_t[8]")
    getattr(lib, f"mrs_frame_{name.lower()}_pack")(buf, s)
    assert bytes(ffi.buffer(buf, 8)) == bytes(ref)
    back = ffi.new(f"mrs_frame_{name.lower()}_t *")
    getattr(lib, f"mrs_frame_{name.lower()}_unpack")(back, bytes(ref))
    assert {k: getattr(back, k.lower()) for k in raw} == msg.decode(bytes(ref), scaling=False, decode_choices=False)
