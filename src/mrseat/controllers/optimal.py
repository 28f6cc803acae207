"""Clipped-optimal (semi-active, ``clipped-lqr``) and unclipped (active, ``active-lqr``) LQR on Wk-weighted comfort.

Once called the semi-active and active "bounds": a clipped LQR tuned per case is a good law, not an upper limit
(carried to another seat, the shipped law beat it by 10-14 %, DOMAIN.md section 10); the limit of a semi-active
damper is :mod:`mrseat.preview`'s.

DOMAIN.md sections 4 and 8: the clipped LQR
is the clipped-optimal law of Dyke et al. (1996), "Modeling and control of
magnetorheological dampers for seismic response reduction", Smart Mater.
Struct. 5: an LQR on the seat model augmented with the ISO 2631-1 Wk filter
states, with the cost on the weighted operator acceleration, the travel and
the force, its force clipped to what the damper can do now (dissipative and
inside the envelope at the true state), put into the damper by the exact
inverse (:class:`~mrseat.controllers.inverse.ExactInverse`). The active LQR
is the same LQR with its force applied by an ideal actuator.

Model (relative displacements, absolute velocities; the floor velocity v0 is
the disturbance, white or, optionally, the output of a resonant floor model
whose frequency and damping come from the scenario's floor spectrum,
:func:`floor_model`: on a band-limited floor such as ISO 5007's the LQR then
knows where the floor's energy lies)::

    x = [q1, qs, v1, vs, xw],  q1 = z1 - z0,  qs = zs - z0
    q1' = v1 - v0,  qs' = vs - v0
    m1 v1' = -k1 (q1 - qs) - c1 (v1 - vs)                     (a1 = v1')
    ms vs' =  k1 (q1 - qs) + c1 (v1 - vs) - ks qs - F
    xw' = Aw xw + Bw a1,  aw = Cw xw                          (Wk, 8 states)

    J = integral of  aw^2 + q_travel qs^2 + r F^2  dt  ->  F = -K x

with F the total damper force [N] (positive opposing a positive relative
velocity, as everywhere). The Wk filter is the analog ISO 2631-1 weighting of
:mod:`mrseat.metrics` built as a cascade of its four second-order stages
(well conditioned), discretised for the controller by zero-order hold; its
state is driven by the true operator acceleration. Both use the true
state: they are not realisable, they say how far physics lets a law go.

The weights and the floor model (white, or resonant) are tuned per scenario by
:func:`mrseat.simulate.compare` (a grid on the scenario's tuning seeds, never on
the reported ones; the objective is the operator a_w with the travel no larger
than the passive seat's and no more end-stop hits). Where the floor's band lies
below the seat's isolation range (ISO 5007 class 3 under the 1.8 Hz Table 4
seat) the tuned LQR converges on a locked seat: that is then what physics lets a
semi-active law reach. Tuning a clipped LQR is not a proof of optimality: a
semi-active law may beat it by noise or, where clipping changes the problem
most, by more; the report shows it.
"""
from __future__ import annotations

import numpy as np
from scipy import linalg

from .. import metrics
from ..errors import InputError
from ..models.plant import current_for_force
from .base import Command, ControlContext, Controller
from .limiter import SemiActiveLimiter


def wk_state_space() -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """The analog Wk weighting (unit gain) as ``(A, B, C, D)``: a cascade of its four stages."""
    A = np.zeros((0, 0))
    B = np.zeros((0, 1))
    C = np.zeros((1, 0))
    D = 1.0
    # scipy.signal on first use: about 1 s to import (metrics._signal), which a HIL node never needs
    from scipy.signal import tf2ss

    for num, den in metrics.wk_stages():
        a2, b2, c2, d2 = tf2ss(num, den)
        # series: stage input = previous output (C x + D u)
        n1, n2 = A.shape[0], a2.shape[0]
        An = np.zeros((n1 + n2, n1 + n2))
        An[:n1, :n1] = A
        An[n1:, :n1] = b2 @ C
        An[n1:, n1:] = a2
        Bn = np.vstack([B, b2 * D])
        Cn = np.hstack([d2 * C, c2])
        A, B, C, D = An, Bn, Cn, float(d2[0, 0]) * D
    return A, B, C, D


def seat_model(seat) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(A, B_F, B_v0, C_a1)`` of the 4-state seat model in relative displacements (module docstring), on the
    seat's 2-DOF design view (:meth:`mrseat.models.seat.SeatParams.design`)."""
    d = seat.design()
    m1, ms, c1, k1, ks = d.m1, d.ms, d.c1, d.k1, d.ks
    A = np.array([
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
        [-k1 / m1, k1 / m1, -c1 / m1, c1 / m1],
        [k1 / ms, -(k1 + ks) / ms, c1 / ms, -c1 / ms],
    ])
    BF = np.array([0.0, 0.0, 0.0, -1.0 / ms])
    Bv = np.array([-1.0, -1.0, 0.0, 0.0])
    Ca = A[2].copy()
    return A, BF, Bv, Ca


def floor_model(z0, fs: float) -> tuple[float, float]:
    """A resonant model of a floor: the peak frequency [Hz] of its acceleration spectrum in 0.3-30 Hz and a
    damping ratio from the half-power band around it, clipped to [0.05, 1].

    Used by the LQRs' optional floor model: the floor velocity as the output of
    ``v0'' + 2 zeta w v0' + w^2 v0 = u`` (white u), so the LQR knows where the floor's energy lies.
    """
    # scipy.signal on first use, as in wk_state_space
    from scipy.signal import welch

    v = np.diff(np.asarray(z0, dtype=float)) * fs
    a = np.diff(v) * fs
    f, S = welch(a, fs=fs, nperseg=int(min(len(a), 10 * fs)))
    sel = (f >= 0.3) & (f <= 30.0)
    f, S = f[sel], S[sel]
    if not len(f) or not np.any(S > 0):
        return 0.0, 1.0
    k = int(np.argmax(S))
    half = S >= 0.5 * S[k]
    lo, hi = k, k
    while lo > 0 and half[lo - 1]:
        lo -= 1
    while hi < len(f) - 1 and half[hi + 1]:
        hi += 1
    fp = float(f[k])
    zeta = float(np.clip((f[hi] - f[lo]) / (2.0 * fp), 0.05, 1.0))
    return fp, zeta


WEIGHTINGS = ("wk", "none")


def lqr_gain(seat, r: float, q_travel: float, floor_hz: float = 0.0, floor_zeta: float = 0.3,
             weighting: str = "wk") -> np.ndarray:
    """The LQR gain K for the weights ``r`` [1/N^2 per (m/s^2)^2] on the force and ``q_travel``
    [1/m^2 per (m/s^2)^2] on the travel, the cost on the operator's acceleration Wk-weighted
    (``weighting="wk"``) or as it is (``"none"``). State order: the 4 seat states, the 8 Wk states (with
    ``"wk"``) and, with ``floor_hz`` > 0, the floor velocity and acceleration of the resonant floor model
    (:func:`floor_model`); ``floor_hz`` = 0 treats the floor velocity as white."""
    if not (r > 0 and np.isfinite(r)) or not (q_travel >= 0 and np.isfinite(q_travel)):
        raise InputError(f"LQR weights must be r > 0 and q_travel >= 0, got r={r!r}, q_travel={q_travel!r}")
    if not (floor_hz >= 0 and np.isfinite(floor_hz)) or not (floor_zeta > 0 and np.isfinite(floor_zeta)):
        raise InputError(f"floor model needs floor_hz >= 0 and floor_zeta > 0, got {floor_hz!r}, {floor_zeta!r}")
    if weighting not in WEIGHTINGS:
        raise InputError(f"weighting must be one of {', '.join(WEIGHTINGS)}, got {weighting!r}")
    As, BF, Bv, Ca = seat_model(seat)
    if weighting == "wk":
        Aw, Bw, Cw, Dw = wk_state_space()
    else:
        Aw, Bw, Cw, Dw = np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), 1.0
    nw = Aw.shape[0]
    nd = 2 if floor_hz > 0 else 0
    n = 4 + nw + nd
    A = np.zeros((n, n))
    A[:4, :4] = As
    A[4:4 + nw, :4] = Bw @ Ca[None, :]
    A[4:4 + nw, 4:4 + nw] = Aw
    if nd:
        wd = 2.0 * np.pi * floor_hz
        A[:4, 4 + nw] = Bv  # the floor velocity drives the relative displacements
        A[4 + nw:, 4 + nw:] = [[0.0, 1.0], [-wd * wd, -2.0 * floor_zeta * wd]]
    B = np.zeros((n, 1))
    B[:4, 0] = BF
    # the weighted acceleration: Cw xw + Dw a1 (Wk is strictly proper: Dw = 0; unweighted: a1 itself)
    caw = np.zeros(n)
    caw[:4] = Dw * Ca
    caw[4:4 + nw] = Cw[0]
    ctr = np.zeros(n)
    ctr[1] = 1.0
    Q = np.outer(caw, caw) + q_travel * np.outer(ctr, ctr)
    P = linalg.solve_continuous_are(A, B, Q, np.array([[r]]))
    return (B.T @ P / r)[0]


class ClippedOptimal(Controller):
    """The clipped LQR (``clipped-lqr``) or, with ``clip=False``, the active LQR (``active-lqr``).

    Parameters
    ----------
    r : float
        force weight [1/N^2, relative to (m/s^2)^2 of a_w]
    q_travel : float
        travel weight [1/m^2, relative to (m/s^2)^2 of a_w]
    floor_hz, floor_zeta : float
        the resonant floor model (:func:`floor_model`); 0 Hz: a white floor velocity
    weighting : {"wk", "none"}
        the cost on the Wk-weighted or the unweighted operator acceleration
    clip : bool
        True: clipped to the damper and put in by the exact inverse; False: an ideal force actuator
    """

    def __init__(self, name: str = "clipped-lqr", r: float = 1e-6, q_travel: float = 100.0, floor_hz: float = 0.0,
                 floor_zeta: float = 0.3, weighting: str = "wk", clip: bool = True):
        self.name = name
        self.r, self.q_travel, self.clip = float(r), float(q_travel), bool(clip)
        self.floor_hz, self.floor_zeta = float(floor_hz), float(floor_zeta)
        self.weighting = "wk" if weighting in ("wk", 1, 1.0) else "none" if weighting in ("none", 0, 0.0) else weighting

    def reset(self, ctx: ControlContext) -> None:
        """Compute the LQR gain on the context's seat model and clear the filters' states."""
        K = lqr_gain(ctx.seat, self.r, self.q_travel, self.floor_hz, self.floor_zeta, self.weighting)
        self._nw = 8 if self.weighting == "wk" else 0
        self.K = K.tolist()
        self._floor = self.floor_hz > 0
        self._dt = ctx.dt
        self._v0 = None
        # The Wk states enter the law only through K_w xw. They run here in the real modal form of their
        # ZOH model at the control rate (scipy.linalg.cdf2rdf: a 2 x 2 block per complex pole pair; every
        # Wk stage has Q > 1/2): 4 blocks of 8 products instead of the 8 x 8 update, the same values to
        # ~1e-14 relative.
        # scipy.signal on first use, as in wk_state_space
        from scipy.signal import cont2discrete

        Aw, Bw, Cw, Dw = wk_state_space()
        Ad, Bd, _, _, _ = cont2discrete((Aw, Bw, Cw, np.array([[Dw]])), ctx.dt, method="zoh")
        w, v = linalg.eig(Ad)
        _, T = linalg.cdf2rdf(w, v)
        Ti = linalg.inv(T)
        Am, Bm = Ti @ Ad @ T, Ti @ Bd[:, 0]
        Cm = K[4:12] @ T if self._nw else np.zeros(8)
        blocks, i = [], 0
        while i < len(Bm):
            if i + 1 < len(Bm) and abs(Am[i + 1, i]) > 0:
                blocks.append((Am[i, i], Am[i, i + 1], Am[i + 1, i], Am[i + 1, i + 1], Bm[i], Bm[i + 1], Cm[i],
                               Cm[i + 1]))
                i += 2
            else:  # a real pole: a 1 x 1 block
                blocks.append((Am[i, i], 0.0, 0.0, 0.0, Bm[i], 0.0, Cm[i], 0.0))
                i += 1
        self._blocks = [tuple(float(x) for x in blk) for blk in blocks] if self._nw else []
        self._xi = [[0.0, 0.0] for _ in self._blocks]
        self.p = ctx.damper
        self.limiter = SemiActiveLimiter(ctx.damper)

    def _wk_term(self, a1: float) -> float:
        """K_w xw at this sample, then the Wk states advanced with this sample's a1."""
        y = 0.0
        for (a11, a12, a21, a22, b1, b2, c1, c2), xi in zip(self._blocks, self._xi):
            x1, x2 = xi
            y += c1 * x1 + c2 * x2
            xi[0] = a11 * x1 + a12 * x2 + b1 * a1
            xi[1] = a21 * x1 + a22 * x2 + b2 * a1
        return y

    def compiled_form(self):
        """The compiled form after :meth:`reset` (:mod:`mrseat.kernel.laws`): the gain, the Wk blocks."""
        # inside: mrseat.kernel imports numba, which the reference path never needs
        from ..kernel import laws

        f = laws.CompiledForm(laws.K_BOUND)
        f.damper(self.p)
        f.law(1.0 if self.clip else 0.0, 1.0 if self._floor else 0.0, self._nw, len(self._blocks), self._dt)
        f.cp[laws.CP_K:laws.CP_K + len(self.K)] = self.K
        for b, blk in enumerate(self._blocks):
            f.cp[laws.CP_K + 16 + 8 * b:laws.CP_K + 24 + 8 * b] = blk
        return f

    def step(self, s) -> Command:
        """One period on the true state: the LQR force [N], clipped to the damper's envelope and inverted exactly
        (``clipped-lqr``), or applied by an ideal actuator (``active-lqr``).
        """
        K = self.K
        q1, qs = s.z1 - s.z0, s.zs - s.z0
        f = -(K[0] * q1 + K[1] * qs + K[2] * s.v1 + K[3] * s.vs) - self._wk_term(s.a1)
        if self._floor:  # the floor model's states: the true floor velocity and its acceleration
            a0 = 0.0 if self._v0 is None else (s.v0 - self._v0) / self._dt
            self._v0 = s.v0
            f -= K[4 + self._nw] * s.v0 + K[5 + self._nw] * a0
        if not self.clip:
            return Command(0.0, force=f, demand=f, desired=f)
        xr, vr = qs, s.vs - s.v0
        f_des = self.limiter.limit(f, xr, vr, s.hyst_z)
        i = current_for_force(self.p, f_des, 1000.0 * xr, 1000.0 * vr, s.hyst_z)
        return Command(i, demand=f, desired=f_des, direct=True)

    def describe(self):
        """The law's parameters for the report (JSON-serialisable)."""
        return {"structure": f"LQR on the seat model, cost on the {'Wk-weighted' if self.weighting == 'wk' else 'unweighted'}"
                             " operator acceleration, true state" +
                (", clipped to the damper, exact inverse" if self.clip else ", ideal force actuator"),
                "r": self.r, "q_travel": self.q_travel, "floor_hz": self.floor_hz, "floor_zeta": self.floor_zeta,
                "weighting": self.weighting}
