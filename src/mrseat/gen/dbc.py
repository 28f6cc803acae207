"""Generate the C frame codec from the one DBC file: ``firmware/generated/mrs_frames.{h,c}``.

    python -m mrseat.gen.dbc [--check] [--out firmware/generated]

For every frame of ``src/mrseat/data/mrseat.dbc``: its identifier (also its E2E Data ID),
a struct of the raw signal integers, and ``pack``/``unpack`` functions
(little-endian bit fields, signed fields sign-extended), plus, for every
signal, the coefficient that turns its raw integer into the firmware's Q
format (``formats.h``) and back (``MRS_FRAME_<FRAME>_<SIGNAL>_TO_Q``,
``..._FROM_Q``). For decoding, ``mrs_frame_<frame>_<signal>_to_q(raw)`` is the same
value as ``mrs_mul_coef(raw, ..._TO_Q)`` for every raw integer the field can hold, with
no saturation test where none can be reached (a product, or a plain multiply for a
power-of-two scale): the generator checks it on every raw value. Integer only: C99
with the firmware flags. The banner carries the generator version and a hash of the
DBC; regeneration is byte-identical.
"""
from __future__ import annotations

import hashlib
import sys
from pathlib import Path

from mrseat.can import e2e, frames
from mrseat.fw import fixedpoint as fx
from mrseat.fw.coefficients import ACC_FRAC, CUR_FRAC, FORCE_FRAC, POS_FRAC, VEL_FRAC, coef
from mrseat.gen.contract import generator_main

GENERATOR_VERSION = 7
#: the codec's C interface (the frame structs and the pack/unpack signatures): canio.c checks it
FRAMES_API = 1

#: the firmware Q format (fraction bits) of each physical signal; None: plain integer
Q_FORMATS = {
    ("SENSOR", "X_rel"): POS_FRAC, ("SENSOR", "V_rel"): VEL_FRAC, ("SENSOR", "A_floor"): ACC_FRAC,
    ("SENSOR", "A_seat"): ACC_FRAC, ("FORCE", "Force"): FORCE_FRAC, ("FORCE", "I_meas"): CUR_FRAC,
    ("CURRENT", "I_cmd"): CUR_FRAC,
}


def dbc_path() -> Path:
    """The DBC file the frames come from (:func:`mrseat.can.frames.dbc_path`)."""
    return frames.dbc_path()


def conversions(db) -> dict:
    """(frame, signal) -> (to_q Coef, from_q Coef, q) for the signals with a Q format."""
    out = {}
    for (fr, sig), qb in Q_FORMATS.items():
        s = db.get_message_by_name(fr).get_signal_by_name(sig)
        if s.offset != 0:
            raise ValueError(f"{fr}.{sig}: offsets are not supported by the generator")
        out[(fr, sig)] = (coef(s.scale * 2.0**qb, f"{sig} to Q"), coef(1.0 / (s.scale * 2.0**qb), f"{sig} from Q"), qb)
    return out


def _to_q_body(raw_lo: int, raw_hi: int, c) -> str:
    """The C body of ``int32_t f(int32_t raw)`` equal to mrs_mul_coef(raw, c) on [raw_lo, raw_hi], checked
    here on every value of the range; saturating mrs_mul_coef where the range could reach saturation."""

    want = [fx.mul_shift_s32(r, c.m, c.sh) for r in range(raw_lo, raw_hi + 1)]
    if any(w in (fx.INT32_MIN, fx.INT32_MAX) for w in want):
        return f"return mrs_mul_coef(raw, (mrs_coef_t){{{c.m}, {c.sh}u}});"
    k = abs(c.m).bit_length() - 1
    if c.m > 0 and c.m == 1 << k and k >= c.sh:
        body, got = f"return raw * {1 << (k - c.sh)};", [r << (k - c.sh) for r in range(raw_lo, raw_hi + 1)]
    elif c.sh == 0:
        body, got = f"return raw * {c.m};", [r * c.m for r in range(raw_lo, raw_hi + 1)]
    else:
        rnd = 1 << (c.sh - 1)
        body = f"return (int32_t)((((int64_t)raw * {c.m}) + {rnd}) >> {c.sh}u);"
        got = [(r * c.m + rnd) >> c.sh for r in range(raw_lo, raw_hi + 1)]
    if got != want:
        raise AssertionError(f"to_q shortcut differs from mrs_mul_coef for {c}")
    return body


def _le_bytes(start: int, length: int):
    """Per byte a little-endian (Intel) field touches: (byte, the field's bit offset at that byte's bit 0)."""
    if start < 0 or length < 1 or length > 32 or start + length > 64:
        raise ValueError(f"field at bit {start}, {length} bits, does not fit a 32-bit value in 8 bytes")
    return [(j, 8 * j - start) for j in range(start // 8, (start + length - 1) // 8 + 1)]


def _get_expr(start: int, length: int) -> str:
    """C expression for the unsigned field: one shift per byte, no loop (the step's cost budget)."""
    terms = [f"((uint32_t)src[{j}] << {off}u)" if off > 0 else f"((uint32_t)src[{j}] >> {-off}u)" if off < 0
             else f"(uint32_t)src[{j}]" for j, off in _le_bytes(start, length)]
    mask = (1 << length) - 1
    return "((" + " | ".join(terms) + f") & 0x{mask:X}u)"


def _pack_lines(start: int, length: int, val: str) -> list[str]:
    """C statements OR-ing the field into the zeroed frame, byte by byte."""
    out = []
    mask = (1 << length) - 1
    for j, off in _le_bytes(start, length):
        lo, hi = max(start, 8 * j) - 8 * j, min(start + length, 8 * j + 8) - 8 * j
        bm = ((1 << (hi - lo)) - 1) << lo
        shifted = f"(({val} & 0x{mask:X}u) >> {off}u)" if off > 0 else f"(({val} & 0x{mask:X}u) << {-off}u)" \
            if off < 0 else f"({val} & 0x{mask:X}u)"
        out.append(f"    dst[{j}] = (uint8_t)(dst[{j}] | (uint8_t)({shifted} & 0x{bm:02X}u));")
    return out


def _header_lines(msg, conv: dict) -> list[str]:
    """``mrs_frames.h``'s lines for DBC message ``msg``: its identifier and E2E seed, the raw struct, pack and
    unpack, and each converted signal's Q-format coefficients, raw range and ``_to_q`` (``conv``:
    :func:`conversions`)."""
    N = msg.name.upper()
    low = msg.name.lower()
    hdr = []
    hdr.append(f"/** {msg.name}: id 0x{msg.frame_id:03X} (E2E Data ID), {msg.length} bytes. "
               f"{(msg.comment or '').strip()} */")
    hdr.append(f"#define MRS_FRAME_{N}_ID 0x{msg.frame_id:03X}u")
    hdr.append(f"/** E2E Profile 1 CRC of the Data ID's two bytes: where {msg.name}'s CRC starts "
               "(mrs_e2e_p01_seed). */")
    hdr.append(f"#define MRS_FRAME_{N}_E2E_SEED 0x{e2e.p01_seed(msg.frame_id):02X}u")
    hdr.append("typedef struct {")
    for s in msg.signals:
        ctype = "int32_t" if s.is_signed else "uint32_t"
        hdr.append(f"    {ctype} {s.name.lower()}; /**< raw, {s.length} bit, x {s.scale:g} {s.unit or ''} */")
    hdr.append(f"}} mrs_frame_{low}_t;")
    hdr.append(f"void mrs_frame_{low}_pack(uint8_t dst[8], const mrs_frame_{low}_t *src);")
    hdr.append(f"void mrs_frame_{low}_unpack(mrs_frame_{low}_t *dst, const uint8_t src[8]);")
    for s in msg.signals:
        if (msg.name, s.name) in conv:
            to_q, from_q, qb = conv[(msg.name, s.name)]
            SN = s.name.upper()
            hdr.append(f"/** raw {msg.name}.{s.name} -> Q{31 - qb}.{qb} and back (multiply with mrs_mul_coef) */")
            hdr.append(f"#define MRS_FRAME_{N}_{SN}_TO_Q ((mrs_coef_t){{{to_q.m}, {to_q.sh}u}})")
            hdr.append(f"#define MRS_FRAME_{N}_{SN}_FROM_Q ((mrs_coef_t){{{from_q.m}, {from_q.sh}u}})")
            lo = round(s.minimum / s.scale)
            hi = round(s.maximum / s.scale)
            hdr.append(f"#define MRS_FRAME_{N}_{SN}_RAW_MIN ({lo})")
            hdr.append(f"#define MRS_FRAME_{N}_{SN}_RAW_MAX ({hi})")
            f_lo, f_hi = (-(1 << (s.length - 1)), (1 << (s.length - 1)) - 1) if s.is_signed \
                else (0, min((1 << s.length) - 1, 2**31 - 1))
            hdr.append(f"/** mrs_mul_coef(raw, MRS_FRAME_{N}_{SN}_TO_Q) for any raw value of the field */")
            hdr.append(f"static inline int32_t mrs_frame_{low}_{s.name.lower()}_to_q(int32_t raw)")
            hdr.append("{")
            hdr.append("    " + _to_q_body(f_lo, f_hi, to_q))
            hdr.append("}")
    hdr.append("")
    return hdr


def _source_lines(msg) -> list[str]:
    """``mrs_frames.c``'s lines for DBC message ``msg``: its pack and unpack."""
    low = msg.name.lower()
    src = []
    src.append(f"MRS_ALWAYS_INLINE void mrs_frame_{low}_pack(uint8_t dst[8], const mrs_frame_{low}_t *src)")
    src.append("{")
    src.append("    for (uint32_t k = 0u; k < 8u; k++) {")
    src.append("        dst[k] = 0u;")
    src.append("    }")
    for s in msg.signals:
        src.append(f"    /* {s.name}: bits {s.start}..{s.start + s.length - 1} */")
        src += _pack_lines(s.start, s.length, f"(uint32_t)src->{s.name.lower()}")
    src.append("}")
    src.append("")
    src.append(f"MRS_ALWAYS_INLINE void mrs_frame_{low}_unpack(mrs_frame_{low}_t *dst, const uint8_t src[8])")
    src.append("{")
    for s in msg.signals:
        g = _get_expr(s.start, s.length)
        if s.is_signed:
            src.append(f"    dst->{s.name.lower()} = sign_extend({g}, {s.length}u);")
        else:
            src.append(f"    dst->{s.name.lower()} = {g};")
    src.append("}")
    src.append("")
    return src


def render(path: Path | None = None) -> dict[str, str]:
    """``mrs_frames.h`` and ``.c`` as text: the frame codec of the DBC at ``path`` (default: :func:`dbc_path`)."""
    # cantools only to render the DBC (a generator's check, not needed at run time)
    import cantools

    path = path or dbc_path()
    text = path.read_text()
    db = cantools.database.load_string(text, database_format="dbc")
    h = hashlib.sha256(text.encode()).hexdigest()[:16]
    conv = conversions(db)
    banner = (f"/* %s: generated by mrseat.gen.dbc version {GENERATOR_VERSION} from {path.name}; "
              f"do not edit.\n * Regenerate: python -m mrseat.gen.dbc\n * DBC hash: {h}\n */\n")
    hdr = [banner % "mrs_frames.h", "#ifndef MRS_FRAMES_H", "#define MRS_FRAMES_H", "",
           "#include <stdint.h>", "", '#include "mrs/fixed.h"', "",
           f"#define MRS_FRAMES_DBC_HASH \"{h}\"",
           f"#define MRS_FRAMES_API {FRAMES_API} /**< the codec's interface: canio.c checks it */", ""]
    src = [banner % "mrs_frames.c", '#include "mrs_frames.h"', "", '#include "mrs/compiler.h"', "",
           "/* pack and unpack are inlined into the ECU's frame handling on target (one translation unit): the",
           " * fields nobody reads (the E2E header the receiver checks itself) and the struct between them go */", "",
           "static int32_t sign_extend(uint32_t v, uint32_t len)",
           "{", "    const uint32_t m = 1u << (len - 1u);",
           "    return (int32_t)(v ^ m) - (int32_t)m;", "}", ""]
    for msg in db.messages:
        hdr += _header_lines(msg, conv)
        src += _source_lines(msg)
    hdr += ["#endif /* MRS_FRAMES_H */", ""]
    return {"mrs_frames.h": "\n".join(hdr), "mrs_frames.c": "\n".join(src)}


def main(argv=None) -> int:
    """``python -m mrseat.gen.dbc [--out DIR] [--check]`` (:func:`mrseat.gen.contract.generator_main`)."""
    return generator_main("mrseat.gen.dbc", __doc__, [("dbc", render)], argv)


if __name__ == "__main__":
    sys.exit(main())
