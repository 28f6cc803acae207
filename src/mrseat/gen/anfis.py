"""Compile a trained ANFIS model into fixed-point C tables (``mrseat anfis compile``).

Output: ``mrs_anfis_model.h`` and ``mrs_anfis_model.c`` defining
``const mrs_anfis_model_t mrs_anfis_model_default`` for ``firmware/src/anfis.c``.

Representation chosen (documented in the README with its measured accuracy,
flash and cost): the membership functions are *computed* with the shared
exp table (one coefficient multiply, one square, one table lookup each) and the
consequents are folded into raw-unit coefficients in Q format, so the tables
hold only R (1 + 5) coefficients and U MF centres/widths: 32 rules and 10 MFs
take under 1 KiB. An N-dimensional grid with multilinear interpolation was not
built: at 5 inputs even 8 points per axis is 32 768 entries (64 KiB in Q15),
over the 32 KiB flash budget.

Input formats (``firmware/include/mrs/formats.h``): x Q7.24 m, v Q11.20 m/s,
third input v(k-1) Q11.20 m/s or zeta = z / z_sat Q2.30, f and f(k-1) Q15.16 N.
The banner carries the generator version and a hash of the model's values; no
timestamp, so regeneration is byte-identical.
"""
from __future__ import annotations

import hashlib
from importlib import resources

import numpy as np
from mrseat.anfis.inverse import LOOP_INPUTS, RHO_RANGE, U_RANGE
from mrseat.errors import InputError
from mrseat.fw.coefficients import CUR_FRAC, FORCE_FRAC, POS_FRAC, VEL_FRAC, coef, q

GENERATOR_VERSION = 1
MODEL_FORMAT = 1


class CompileError(InputError):
    pass


def input_gains(model, z_sat: float) -> tuple[list[float], bool]:
    """Per input, the factor from physical units to its Q format; and whether the third input is z.

    Parameters
    ----------
    model : mrseat.anfis.model.ANFIS
        the trained network (5 inputs)
    z_sat : float
        the damper's hysteretic saturation [m] (``BoucWenParams.z_sat``), the third input's scale when it is z
    """
    third_is_z = model.input_names[2].startswith("z")
    gains = [2.0**POS_FRAC, 2.0**VEL_FRAC,
             (2.0**30 / z_sat) if third_is_z else 2.0**VEL_FRAC,
             2.0**FORCE_FRAC, 2.0**FORCE_FRAC]
    return gains, third_is_z


def model_hash(model) -> str:
    """The first 16 hex digits of the sha256 of ``model``'s values (the banner's model hash)."""
    h = hashlib.sha256()
    for a in (*model.centers, *model.sigmas, model.mf_index, model.theta, model.mean, model.scale, model.lo, model.hi):
        h.update(np.ascontiguousarray(a, dtype=np.float64 if a.dtype.kind == "f" else np.int64).tobytes())
    h.update(repr((model.y_max, list(model.input_names))).encode())
    return h.hexdigest()[:16]


def _model_tables(model, gains: list[float]):
    """The network in the firmware's units: per membership function its input, centre (in the input's Q
    format, ``gains`` per input) and 1/sigma as a coefficient; per rule its MF indices, its bias (Q CUR_FRAC)
    and its five input coefficients (the normalisation folded in)."""
    offs = np.cumsum([0] + [len(c) for c in model.centers])
    mf_input, mf_center, mf_inv = [], [], []
    for j in range(5):
        for c, s in zip(model.centers[j], model.sigmas[j]):
            c_phys = c * model.scale[j] + model.mean[j]
            s_phys = s * model.scale[j]
            mf_input.append(j)
            mf_center.append(q(c_phys * gains[j], 0))
            mf_inv.append(coef(2.0**24 / (gains[j] * s_phys), f"inv_sigma[{j}]"))
    rule_mf = (model.mf_index + offs[:5][None, :]).astype(int)
    bias, rcoef = [], []
    for r in range(model.n_rules):
        th = model.theta[r]
        b = th[0] - float(np.sum(th[1:] * model.mean / model.scale))
        bias.append(q(b, CUR_FRAC))
        for j in range(5):
            rcoef.append(coef(th[1 + j] / (model.scale[j] * gains[j]) * 2.0**CUR_FRAC, f"a[{r},{j}]"))
    return mf_input, mf_center, mf_inv, rule_mf, bias, rcoef


def _c_ints(name: str, ctype: str, vals, per: int = 8) -> str:
    """A static const C array ``name`` of ``ctype`` holding the integers ``vals``, ``per`` a line."""
    out = [f"static const {ctype} {name}[{len(vals)}] MRS_TABLE_ATTR = {{"]
    for i in range(0, len(vals), per):
        out.append("    " + ", ".join(str(int(v)) for v in vals[i:i + per]) + ",")
    out.append("};")
    return "\n".join(out)


def _c_coefs(name: str, vals, per: int = 3) -> str:
    """A static const ``mrs_coef_t`` C array ``name`` holding the coefficients ``vals``, ``per`` a line."""
    out = [f"static const mrs_coef_t {name}[{len(vals)}] MRS_TABLE_ATTR = {{"]
    for i in range(0, len(vals), per):
        out.append("    " + " ".join(f"{{{c.m}, {c.sh}u}}," for c in vals[i:i + per]))
    out.append("};")
    return "\n".join(out)


def compile_model(model, z_sat: float, source: str = "model") -> dict[str, str]:
    """``mrs_anfis_model.h`` and ``.c`` as text: ``const mrs_anfis_model_t mrs_anfis_model_default``.

    Parameters
    ----------
    model : mrseat.anfis.model.ANFIS
        the trained network: 5 inputs, at most 255 rules and 32 membership functions
    z_sat : float
        the damper's hysteretic saturation [m] (:func:`input_gains`)
    source : str
        the model's name for the banner
    """
    if model.n_inputs != 5:
        raise CompileError(f"the firmware evaluates 5-input models, this one has {model.n_inputs}")
    U = sum(len(c) for c in model.centers)
    if model.n_rules > 255 or U > 32:
        raise CompileError(f"too large for the firmware tables: {model.n_rules} rules (max 255), {U} MFs (max 32)")
    gains, third_is_z = input_gains(model, z_sat)
    mf_input, mf_center, mf_inv, rule_mf, bias, rcoef = _model_tables(model, gains)
    lo = [q(model.lo[j] * gains[j], 0) for j in range(5)]
    hi = [q(model.hi[j] * gains[j], 0) for j in range(5)]
    h = model_hash(model)
    banner = (f"/* %s: generated by mrseat.gen.anfis version {GENERATOR_VERSION}; do not edit.\n"
              f" * Regenerate: mrseat anfis compile MODEL -o firmware/generated/ (model: {source})\n"
              f" * Model hash: {h}; {model.n_rules} rules, {U} membership functions, inputs: "
              f"{', '.join(model.input_names)}\n */\n")
    header = banner % "mrs_anfis_model.h" + f"""#ifndef MRS_ANFIS_MODEL_H
#define MRS_ANFIS_MODEL_H

#include "mrs/anfis.h"

/** Layout version of the compiled model, checked against the one mrs/anfis.h declares. */
#define MRS_ANFIS_MODEL_FORMAT {MODEL_FORMAT}
#if MRS_ANFIS_MODEL_FORMAT != MRS_ANFIS_MODEL_LAYOUT
#error "mrs_anfis_model.h has another layout than mrs/anfis.h: recompile the model (mrseat anfis compile)"
#endif
/** Hash of the model these tables were compiled from. */
#define MRS_ANFIS_MODEL_HASH "{h}"

#ifndef MRS_TABLE_ATTR
#define MRS_TABLE_ATTR
#endif

/** The compiled default inverse model. */
extern const mrs_anfis_model_t mrs_anfis_model_default;

#endif /* MRS_ANFIS_MODEL_H */
"""

    body = "\n\n".join([
        _c_ints("mf_input", "uint8_t", mf_input),
        _c_ints("mf_center", "int32_t", mf_center, 4),
        _c_coefs("mf_inv_sigma", mf_inv),
        _c_ints("rule_mf", "uint8_t", rule_mf.reshape(-1), 10),
        _c_ints("rule_bias", "int32_t", bias, 6),
        _c_coefs("rule_coef", rcoef),
    ])
    src = banner % "mrs_anfis_model.c" + f"""#include "mrs_anfis_model.h"

{body}

const mrs_anfis_model_t mrs_anfis_model_default = {{
    {model.n_rules}u, {U}u, {1 if third_is_z else 0}u,
    {{{", ".join(str(v) for v in lo)}}},
    {{{", ".join(str(v) for v in hi)}}},
    {q(model.y_max, CUR_FRAC)},
    mf_input, mf_center, mf_inv_sigma, rule_mf, rule_bias, rule_coef,
}};
"""
    return {"mrs_anfis_model.h": header, "mrs_anfis_model.c": src}


# -- the lookup form (lookup.h): the loop-trained network sampled on its two envelope inputs ------------------
LOOKUP_FORMAT = 2  # 2: the grid scales as Q16 integers (one multiply per input)
LOOKUP_GRID = (49, 31)  # points along u and along rho: 1 519 entries, 3.0 KiB


def lookup_table(model, i_max: float, n_u: int = LOOKUP_GRID[0], n_rho: int = LOOKUP_GRID[1]) -> dict:
    """The lookup form of a loop-trained network on the envelope inputs (mrseat.training.loop): the grid's
    ranges in Q16, its scales (grid steps per unit, Q16) and s = I / I_max in Q0.16 at every node
    (row-major in rho).

    Parameters
    ----------
    model : mrseat.anfis.model.ANFIS
        a network on the loop inputs (u, rho) (``mrseat anfis train --loop``)
    i_max : float
        the damper's largest current [A]: the table holds I / i_max
    n_u, n_rho : int
        the grid's points along u and along rho (2..1024 each, at most 8 KiB of table)
    """

    if tuple(model.input_names) != LOOP_INPUTS:
        raise CompileError(f"the lookup form takes a model on {', '.join(LOOP_INPUTS)} (mrseat anfis train --loop); "
                           f"this one has {', '.join(model.input_names)}")
    if not (2 <= n_u <= 1024 and 2 <= n_rho <= 1024):
        raise CompileError(f"lookup grid {n_u} x {n_rho}: each side needs 2..1024 points")
    if n_u * n_rho * 2 > 8192:
        raise CompileError(f"lookup grid {n_u} x {n_rho} is {2 * n_u * n_rho} bytes: over the 8 KiB of the tables' budget")
    u = np.linspace(U_RANGE[0], U_RANGE[1], n_u)
    r = np.linspace(RHO_RANGE[0], RHO_RANGE[1], n_rho)
    R, Uu = np.meshgrid(r, u, indexing="ij")
    s = model.predict(np.column_stack([Uu.ravel(), R.ravel()])) / i_max
    tab = np.clip(np.round(s * 65536.0), 0, 65535).astype(int)
    return {"n_u": n_u, "n_rho": n_rho, "u_lo": q(U_RANGE[0], 16), "u_hi": q(U_RANGE[1], 16),
            "rho_lo": q(RHO_RANGE[0], 16), "rho_hi": q(RHO_RANGE[1], 16),
            "u_scale": q((n_u - 1) / (U_RANGE[1] - U_RANGE[0]), 16),
            "rho_scale": q((n_rho - 1) / (RHO_RANGE[1] - RHO_RANGE[0]), 16), "s": tab.tolist()}


def compile_lookup(model, i_max: float, source: str = "model", n_u: int = LOOKUP_GRID[0],
                   n_rho: int = LOOKUP_GRID[1]) -> dict[str, str]:
    """``mrs_anfis_lookup.h`` and ``.c`` as text: ``const mrs_lookup_t mrs_anfis_lookup_default``.

    Parameters
    ----------
    model : mrseat.anfis.model.ANFIS
        a network on the loop inputs (:func:`lookup_table`)
    i_max : float
        the damper's largest current [A]
    source : str
        the model's name for the banner
    n_u, n_rho : int
        the grid (:func:`lookup_table`)
    """
    t = lookup_table(model, i_max, n_u, n_rho)
    h = model_hash(model)
    banner = (f"/* %s: generated by mrseat.gen.anfis version {GENERATOR_VERSION} (lookup form "
              f"{LOOKUP_FORMAT}); do not edit.\n"
              f" * Regenerate: mrseat anfis compile MODEL --form lookup -o firmware/generated/ (model: {source})\n"
              f" * Model hash: {h}; {model.n_rules} rules sampled on {n_u} x {n_rho} points of (u, rho), "
              f"s = I / I_max in Q0.16, bilinear\n */\n")
    header = banner % "mrs_anfis_lookup.h" + f"""#ifndef MRS_ANFIS_LOOKUP_H
#define MRS_ANFIS_LOOKUP_H

#include "mrs/lookup.h"

/** Layout version of the compiled table, checked against the one mrs/lookup.h declares. */
#define MRS_ANFIS_LOOKUP_FORMAT {LOOKUP_FORMAT}
#if MRS_ANFIS_LOOKUP_FORMAT != MRS_LOOKUP_LAYOUT
#error "mrs_anfis_lookup.h has another layout than mrs/lookup.h: recompile the table (mrseat anfis compile --lookup)"
#endif
/** Hash of the model this table was sampled from. */
#define MRS_ANFIS_LOOKUP_HASH "{h}"

#ifndef MRS_TABLE_ATTR
#define MRS_TABLE_ATTR
#endif

/** The compiled loop-trained inverse. */
extern const mrs_lookup_t mrs_anfis_lookup_default;

#endif /* MRS_ANFIS_LOOKUP_H */
"""
    rows = []
    vals = t["s"]
    for i in range(0, len(vals), 12):
        rows.append("    " + ", ".join(str(v) for v in vals[i:i + 12]) + ",")
    src = banner % "mrs_anfis_lookup.c" + f"""#include "mrs_anfis_lookup.h"

/* s = round(I / I_max 2^16) saturated to 65535 at the node (u_j, rho_k), row k = rho, column j = u */
static const uint16_t table_s[{len(vals)}] MRS_TABLE_ATTR = {{
{chr(10).join(rows)}
}};

const mrs_lookup_t mrs_anfis_lookup_default = {{
    {n_u}u, {n_rho}u, {t["u_lo"]}, {t["u_hi"]}, {t["rho_lo"]}, {t["rho_hi"]},
    {t["u_scale"]}, {t["rho_scale"]}, table_s,
}};
"""
    return {"mrs_anfis_lookup.h": header, "mrs_anfis_lookup.c": src}


# -- the image's two shipped models (the package's data, read through importlib.resources) -----------------
def default_rules() -> dict[str, str]:
    """``mrs_anfis_model.[ch]``: the paper's network (``mrseat/data/anfis_paper.npz``) on the Table 2 damper."""
    # inside: the ANFIS model and the damper presets are only needed when the tables are rendered
    from mrseat.anfis.model import load
    from mrseat.models.bouc_wen import BoucWenParams

    path = resources.files("mrseat") / "data" / "anfis_paper.npz"
    return compile_model(load(path), BoucWenParams.preset("table2").z_sat, "anfis_paper.npz")


def default_lookup() -> dict[str, str]:
    """``mrs_anfis_lookup.[ch]``: the loop-trained network (``mrseat/data/anfis_loop.npz``) in the lookup form."""
    # inside: as default_rules
    from mrseat.anfis.model import load
    from mrseat.models.bouc_wen import BoucWenParams

    path = resources.files("mrseat") / "data" / "anfis_loop.npz"
    return compile_lookup(load(path), BoucWenParams.preset("table2").current_max, "anfis_loop.npz")
