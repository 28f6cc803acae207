"""The sensor chain compiled: :meth:`mrseat.models.sensors.SensorChain.read` on arrays, the same operations in order.

``sp`` float64 [:data:`NSP`] holds the chain's parameters (the ``SP_*`` indices), ``ss`` float64 [:data:`NSS`]
its state (``SS_*``: the three biquads' states, the drifts, the previous deflection reading), and ``noise``
float64 [n, 5] the run's noise drawn ahead from the run's own stream, exactly the rows the reference draws
one sample at a time (:meth:`mrseat.models.sensors.SensorChain.noise_rows`).
"""
from __future__ import annotations

import numpy as np

from . import INLINE, JIT, njit
from ..models.sensors import SensorChain
from .plant import NOUT, O_AFLOOR, O_ASEAT, O_CLIP, O_VREL, O_XREL

(SP_IDEAL, SP_ACC_LP, SP_AB0, SP_AB1, SP_AB2, SP_AA1, SP_AA2, SP_VEL_LP, SP_VB0, SP_VB1, SP_VB2, SP_VA1, SP_VA2,
 SP_ACC_SD, SP_BIAS0, SP_BIAS1, SP_DRIFT, SP_PHI, SP_DRIFT_SD, SP_DEFL_NOISE, SP_LSB, SP_FS, SP_ARANGE) = range(23)
NSP = 23
(SS_F1, SS_F2, SS_S1, SS_S2, SS_V1, SS_V2, SS_D0, SS_D1, SS_XPREV, SS_HAVE_X, SS_FIRST) = range(11)
NSS = 11


def sensor_arrays(chain: SensorChain, n: int):
    """``(sp, ss, noise)`` of a fresh chain for ``n`` samples (the chain's stream is consumed)."""
    p = chain.p
    sp = np.zeros(NSP)
    ss = np.zeros(NSS)
    sp[SP_IDEAL] = 1.0 if chain.ideal else 0.0
    sp[SP_FS] = chain.fs
    if chain.ideal:
        return sp, ss, np.zeros((max(n, 1), 5))
    if chain._acc_lp:
        sp[SP_ACC_LP] = 1.0
        sp[SP_AB0:SP_AA2 + 1] = chain._lp_floor.c
    if chain._vel_lp:
        sp[SP_VEL_LP] = 1.0
        sp[SP_VB0:SP_VA2 + 1] = chain._lp_vel.c
    sp[SP_ACC_SD] = chain._acc_sd
    sp[SP_BIAS0], sp[SP_BIAS1] = chain._bias
    if p.accel_drift > 0:
        sp[SP_DRIFT], sp[SP_PHI], sp[SP_DRIFT_SD] = 1.0, chain._phi, chain._drift_sd
    ss[SS_D0], ss[SS_D1] = chain._drift
    sp[SP_DEFL_NOISE], sp[SP_LSB], sp[SP_ARANGE] = p.deflection_noise, p.deflection_lsb, p.accel_range
    ss[SS_FIRST] = 1.0
    return sp, ss, chain.noise_rows(n)


@njit(**INLINE)
def _biquad(sp, b, ss, z, x):
    y = sp[b] * x + ss[z]
    ss[z] = sp[b + 1] * x - sp[b + 3] * y + ss[z + 1]
    ss[z + 1] = sp[b + 2] * x - sp[b + 4] * y
    return y


@njit(**INLINE)
def _prime(sp, b, ss, z, x):
    ss[z] = x - sp[b] * x
    ss[z + 1] = sp[b + 2] * x - sp[b + 4] * x


@njit(**INLINE)
def read(sp, ss, noise, k, o, r):
    """The readings of plant sample ``o`` (row ``k`` of the noise) into ``r`` (a copy of ``o`` with the
    measured fields replaced)."""
    for j in range(NOUT):
        r[j] = o[j]
    if sp[SP_IDEAL] != 0.0:
        return
    n_af = noise[k, 0]
    n_as = noise[k, 1]
    n_x = noise[k, 2]
    if sp[SP_DRIFT] != 0.0:
        ss[SS_D0] = sp[SP_PHI] * ss[SS_D0] + sp[SP_DRIFT_SD] * noise[k, 3]
        ss[SS_D1] = sp[SP_PHI] * ss[SS_D1] + sp[SP_DRIFT_SD] * noise[k, 4]
    af = o[O_AFLOOR] + sp[SP_ACC_SD] * n_af
    as_ = o[O_ASEAT] + sp[SP_ACC_SD] * n_as
    if sp[SP_ACC_LP] != 0.0:
        if ss[SS_FIRST] != 0.0:
            _prime(sp, SP_AB0, ss, SS_F1, af)
            _prime(sp, SP_AB0, ss, SS_S1, as_)
        af = _biquad(sp, SP_AB0, ss, SS_F1, af)
        as_ = _biquad(sp, SP_AB0, ss, SS_S1, as_)
    af += sp[SP_BIAS0] + ss[SS_D0]
    as_ += sp[SP_BIAS1] + ss[SS_D1]
    clipped = 0.0
    rng = sp[SP_ARANGE]
    if rng > 0.0:
        if abs(af) >= rng:
            af = rng if af > 0 else -rng
            clipped += 8.0
        if abs(as_) >= rng:
            as_ = rng if as_ > 0 else -rng
            clipped += 4.0
    x = o[O_XREL] + sp[SP_DEFL_NOISE] * n_x
    q = sp[SP_LSB]
    if q > 0:
        x = round(x / q) * q
    if sp[SP_VEL_LP] != 0.0:
        if ss[SS_HAVE_X] == 0.0:
            ss[SS_XPREV] = x
            ss[SS_HAVE_X] = 1.0
            _prime(sp, SP_VB0, ss, SS_V1, o[O_VREL])
        v = _biquad(sp, SP_VB0, ss, SS_V1, (x - ss[SS_XPREV]) * sp[SP_FS])
        ss[SS_XPREV] = x
    else:
        v = o[O_VREL]
    ss[SS_FIRST] = 0.0
    r[O_XREL] = x
    r[O_VREL] = v
    r[O_ASEAT] = as_
    r[O_AFLOOR] = af
    r[O_CLIP] = clipped
