"""Compiled force recursions for identification: the paper's Bouc-Wen and Spencer's modified Bouc-Wen,
both behind a first-order driver lag, along a whole sampled record.

A least-squares fit evaluates a model over a record of ~10^5 samples hundreds of times (finite-
difference Jacobians), so the recursions are compiled with numba (:mod:`mrseat.jit`; ``cache=True``: the machine code is kept in ``__pycache__`` after the first call; ``nogil=True``:
the columns of a finite-difference Jacobian run on threads, one per core); without it they run as
Python (:data:`COMPILED` False), the same results about 50 times slower. Units: x [mm], v [mm/s], command [V or A], F [N],
dt [s]. The command reaches the fluid through u' = -eta (u - cmd), held constant over each sample
(ZOH), so u_k = cmd_{k-1} + (u_{k-1} - cmd_{k-1}) e^(-eta dt); eta = inf (or 0 <= ... see callers)
means no lag. The first sample starts from u = cmd_0, z = 0 (and y = x_0 for Spencer).
"""
from __future__ import annotations

import math

import numpy as np

from ..jit import COMPILED, njit  # noqa: F401  (COMPILED: read by the identify command)
from .bouc_wen import hysteresis_n1


# the plant's exact n = 1 update, compiled as it is (one source for both)
_hyst_n1 = njit(cache=True, nogil=True)(hysteresis_n1)


def bouc_wen_force(x, v, cmd, dt, eta, c0p, alp, k0, x0, beta, gamma, A):
    """Paper Eq. 1 (n = 1): F = c0(u) v + k0 (x - x0) + alpha(u) z, c0 and alpha quadratic in u."""
    u, z = bouc_wen_states(x, cmd, dt, eta, beta, gamma, A)
    return (c0p[0] + u * (c0p[1] + u * c0p[2])) * v + k0 * (x - x0) + (alp[0] + u * (alp[1] + u * alp[2])) * z


@njit(cache=True, nogil=True)
def _spencer_rates(p, u, xk, vk, y, z):
    alpha = p[0] + p[1] * u
    c0 = p[2] + p[3] * u
    c1 = p[4] + p[5] * u
    k0 = p[6]
    gamma, beta, A, nn = p[9], p[10], p[11], p[12]
    ydot = (alpha * z + c0 * vk + k0 * (xk - y)) / (c0 + c1)
    w = vk - ydot
    az = abs(z)
    zdot = -gamma * abs(w) * z * az ** (nn - 1.0) - beta * w * az ** nn + A * w
    return ydot, zdot


@njit(cache=True, nogil=True)
def spencer_force(x, v, cmd, dt, p, max_step):
    """Spencer et al. (1997), Eq. 8-10, with p = (alpha_a, alpha_b, c0a, c0b, c1a, c1b, k0, k1, x0,
    gamma, beta, A, n, eta): F = c1(u) ydot + k1 (x - x0); y and z by RK4 in time over sub-steps small
    enough that the z equation's rate times the step stays below max_step; x and v linear within a sample.
    """
    n = x.shape[0]
    f = np.empty(n)
    eta = p[13]
    a = math.exp(-eta * dt) if eta > 0.0 else 0.0
    u = cmd[0]
    y = x[0]
    z = 0.0
    zs = (p[11] / max(p[9] + p[10], 1e-12)) ** (1.0 / max(p[12], 1e-6))  # z_sat
    for k in range(n):
        if k > 0:
            u = cmd[k - 1] + (u - cmd[k - 1]) * a
            vmax = max(abs(v[k - 1]), abs(v[k]))
            rate = (p[9] + p[10]) * vmax * max(abs(z), zs) ** (p[12] - 1.0) + 1.0
            m = int(math.ceil(rate * dt / max_step))
            m = max(1, min(m, 200))
            h = dt / m
            for j in range(m):
                s0 = j / m
                s1 = (j + 0.5) / m
                s2 = (j + 1.0) / m
                xa = x[k - 1] + (x[k] - x[k - 1]) * s0
                va = v[k - 1] + (v[k] - v[k - 1]) * s0
                xb = x[k - 1] + (x[k] - x[k - 1]) * s1
                vb = v[k - 1] + (v[k] - v[k - 1]) * s1
                xc = x[k - 1] + (x[k] - x[k - 1]) * s2
                vc = v[k - 1] + (v[k] - v[k - 1]) * s2
                ky1, kz1 = _spencer_rates(p, u, xa, va, y, z)
                ky2, kz2 = _spencer_rates(p, u, xb, vb, y + 0.5 * h * ky1, z + 0.5 * h * kz1)
                ky3, kz3 = _spencer_rates(p, u, xb, vb, y + 0.5 * h * ky2, z + 0.5 * h * kz2)
                ky4, kz4 = _spencer_rates(p, u, xc, vc, y + h * ky3, z + h * kz3)
                y += h * (ky1 + 2.0 * ky2 + 2.0 * ky3 + ky4) / 6.0
                z += h * (kz1 + 2.0 * kz2 + 2.0 * kz3 + kz4) / 6.0
        ydot, _ = _spencer_rates(p, u, x[k], v[k], y, z)
        f[k] = (p[4] + p[5] * u) * ydot + p[7] * (x[k] - p[8])
    return f


@njit(cache=True, nogil=True)
def bouc_wen_states(x, cmd, dt, eta, beta, gamma, A):
    """The lagged command u and the hysteresis z (n = 1) along a record: the paper model's force is
    linear in its other parameters given these two (variable projection, mrseat.identify)."""
    n = x.shape[0]
    us = np.empty(n)
    zs = np.empty(n)
    a = math.exp(-eta * dt) if eta > 0.0 else 0.0
    u = cmd[0]
    z = 0.0
    for k in range(n):
        if k > 0:
            u = cmd[k - 1] + (u - cmd[k - 1]) * a
            z = _hyst_n1(A, beta, gamma, z, x[k] - x[k - 1])
        us[k] = u
        zs[k] = z
    return us, zs
