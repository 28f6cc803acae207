"""The plant's step compiled: :meth:`mrseat.models.plant.Plant.step` on arrays, the same operations in the same order.

The arrays (built by :func:`plant_arrays` from a :class:`~mrseat.models.plant.Plant`):

- ``prm`` float64 [:data:`NPRM`]: the damper, driver, friction, stops and layout (the ``P_*`` indices);
- ``elem`` float64 [n_elements, 4]: the seat's linear elements ``(i, j, k [N/m], c [N s/m])``, j = -1 the base;
- ``masses`` float64 [n_nodes] [kg];
- ``disc`` float64 [ns, ns + 4]: the exact discrete model of one sub-step, columns ``Phi | G_z0 | G_v0 | G_F``
  (:meth:`mrseat.models.seat.SeatParams.discretize`), and the driver lag's sub-step coefficients (:func:`disc_array`);
- ``st`` float64 [ns + :data:`NST`]: the state, ``X`` then the ``S_*`` entries;
- ``out`` float64 [:data:`NOUT`]: the sample at the end of a step, the fields of
  :class:`~mrseat.models.plant.PlantOutput` in their order (the ``O_*`` indices).

:class:`CompiledPlant` wraps them in the reference's API (``step(current, dt, force, sample, direct) ->
PlantOutput``), for callers that step the plant themselves: the HIL's plant node.
"""
from __future__ import annotations

import math

import numpy as np

from . import INLINE, JIT, njit
from ..errors import InputError
from ..models.bouc_wen import hysteresis_n1, hysteresis_rk4
from ..models.plant import Plant, PlantOutput

#: the Bouc-Wen hysteresis steps (mrseat.models.bouc_wen) compiled with the kernel's options; the laws' observer uses them too
hyst_n1 = njit(**JIT)(hysteresis_n1)
hyst_rk4 = njit(**JIT)(hysteresis_rk4)

# prm: the plant's parameters
(P_C0A, P_C0B, P_C0C, P_ALA, P_ALB, P_ALC, P_K0, P_X0, P_BETA, P_GAMMA, P_N, P_A, P_IMAX, P_TAU, P_ZSAT,
 P_STOPS, P_LIM, P_KST, P_PROG, P_FRIC, P_KA, P_FS_IN, P_MAXSUB, P_NODES, P_FRAME, P_SURFACE) = range(26)
NPRM = 26
# st after X: the state beside the seat's
(S_Z, S_W, S_I, S_V0, S_V0S, S_DTS, S_T, S_ED, S_EIN, S_HITS, S_INSTOP) = range(11)
NST = 11
# out: PlantOutput's fields
(O_T, O_XREL, O_VREL, O_ASEAT, O_AFLOOR, O_FORCE, O_CURRENT, O_Z1, O_ZS, O_V1, O_VS, O_A1, O_Z0, O_V0, O_HYST,
 O_HITS, O_ED, O_EIN, O_ASURF, O_CLIP) = range(20)
NOUT = 20


def plant_arrays(plant: Plant):
    """``(prm, elem, masses, zl)`` of a reference plant (its damper, seat and excitation)."""
    dp, s, m = plant.damper, plant.seat, plant.model
    prm = np.zeros(NPRM)
    prm[P_C0A:P_C0C + 1] = dp.c0_poly
    prm[P_ALA:P_ALC + 1] = dp.alpha_poly
    prm[P_K0], prm[P_X0], prm[P_BETA], prm[P_GAMMA], prm[P_N], prm[P_A] = dp.k0, dp.x0, dp.beta, dp.gamma, dp.n, dp.A
    prm[P_IMAX], prm[P_TAU], prm[P_ZSAT] = dp.current_max, dp.tau, dp.z_sat
    prm[P_STOPS] = 1.0 if s.end_stops else 0.0
    prm[P_LIM], prm[P_KST], prm[P_PROG] = s.travel_limit, s.stop_stiffness, s.stop_progression
    prm[P_FRIC] = s.friction
    prm[P_KA] = 1.0 / s.friction_slip if s.friction else 0.0
    prm[P_FS_IN], prm[P_MAXSUB] = plant.exc.fs, plant.max_substep
    prm[P_NODES], prm[P_FRAME], prm[P_SURFACE] = m.n, m.frame, m.surface
    elem = np.array([[i, j, k, c] for i, j, k, c in m.elements], dtype=float)
    return prm, elem, np.array(m.masses, dtype=float), np.ascontiguousarray(plant.exc.z0, dtype=float)


def disc_array(plant: Plant, dt: float) -> np.ndarray:
    """The sub-step model ``disc`` for a step of ``dt`` [s] (the sub-step the reference takes for it), and in its
    last column the driver lag's decay e = exp(-h / tau) and mean gain tau / h (1 - e) over a sub-step h (the
    reference computes them each step: the same expressions, once)."""
    n = max(1, int(math.ceil(dt / plant.max_substep - 1e-9)))
    h = dt / n
    Phi, Gz, Gv, Gf = plant._disc(h)
    lag = np.zeros(len(Gz))
    tau = plant.damper.tau
    if tau > 0.0:
        e = math.exp(-h / tau)
        lag[0], lag[1] = e, tau / h * (1.0 - e)
    return np.ascontiguousarray(np.column_stack([np.array(Phi), Gz, Gv, Gf, lag]), dtype=float)


def state_array(plant: Plant) -> np.ndarray:
    """The reference plant's present state as ``st``."""
    ns = 2 * plant.model.n
    st = np.zeros(ns + NST)
    st[:ns] = plant._x
    st[ns + S_Z], st[ns + S_W], st[ns + S_I] = plant._z, plant._w, plant._i
    st[ns + S_V0], st[ns + S_V0S], st[ns + S_DTS], st[ns + S_T] = plant._v0, plant._v0_sample, plant._dt_sample, plant.t
    st[ns + S_ED], st[ns + S_EIN] = plant._e_damper, plant._e_in
    st[ns + S_HITS], st[ns + S_INSTOP] = plant._stop_hits, 1.0 if plant._in_stop else 0.0
    return st


@njit(**INLINE)
def _base(zl, fs_in, t):
    u = t * fs_in
    i = int(u)
    n = len(zl) - 1
    if i >= n:
        return zl[n]
    if i < 0:
        return zl[0]
    zi = zl[i]
    return zi + (u - i) * (zl[i + 1] - zi)


@njit(**INLINE)
def _hyst(prm, z, dx):
    if dx == 0.0:
        return z
    if prm[P_N] == 1.0:
        return hyst_n1(prm[P_A], prm[P_BETA], prm[P_GAMMA], z, dx)
    return hyst_rk4(prm[P_A], prm[P_BETA], prm[P_GAMMA], prm[P_N], prm[P_ZSAT], z, dx)


@njit(**INLINE)
def plant_step(st, prm, elem, masses, disc, zl, current, dt, force, has_force, direct, sample, out, work):
    """One step of ``dt`` [s] with ``current`` [A] held (or the ideal actuator's ``force`` [N] when
    ``has_force``): :meth:`mrseat.models.plant.Plant.step` on the arrays (module docstring); writes ``out``.
    ``work`` float64 [2 ns] is scratch space (no allocation in the loop): the state in ``work[:ns]``, the next
    in ``work[ns:]``, then the sample's node forces (:func:`output`)."""
    # long: the closed loop's inner step, one compiled function with its sub-steps' physics inline (a call per
    # sub-step and element costs what the loop was compiled to save), and line for line the reference's
    # (mrseat.models.plant.Plant.step), which it equals bit for bit
    nn = int(prm[P_NODES])
    ns = 2 * nn
    fi = int(prm[P_FRAME])
    imax = prm[P_IMAX]
    i_cmd = min(max(current, 0.0), imax)
    n = max(1, int(math.ceil(dt / prm[P_MAXSUB] - 1e-9)))
    h = dt / n
    c0a, c0b, c0c = prm[P_C0A], prm[P_C0B], prm[P_C0C]
    ala, alb, alc = prm[P_ALA], prm[P_ALB], prm[P_ALC]
    k0, xoff = prm[P_K0], prm[P_X0]
    stops = prm[P_STOPS] != 0.0
    lim, kst, prog = prm[P_LIM], prm[P_KST], prm[P_PROG]
    fric = prm[P_FRIC]
    ka = prm[P_KA]
    tau = prm[P_TAU]
    lag = tau > 0.0
    e = disc[0, ns + 3]
    mean_gain = disc[1, ns + 3]
    # work indexed, not sliced into views: their reference counts cost about a tenth of the step (0.05 us)
    for r in range(ns):
        work[r] = st[r]
    z = st[ns + S_Z]
    w = st[ns + S_W]
    i_f = i_cmd if direct else st[ns + S_I]
    e_d, e_in = st[ns + S_ED], st[ns + S_EIN]
    hits = st[ns + S_HITS]
    in_stop = st[ns + S_INSTOP] != 0.0
    t0 = st[ns + S_T]
    fs_in = prm[P_FS_IN]
    zb = _base(zl, fs_in, t0)
    v0 = st[ns + S_V0]
    nlast = len(zl) - 1
    f_applied = 0.0
    t_next = t0
    c0i = 0.0
    ali = 0.0
    for j in range(1, n + 1):
        t_next = t0 + j * h
        u = t_next * fs_in
        ib = int(u)
        if ib >= nlast:
            zb_next = zl[nlast]
        else:
            zi = zl[ib]
            zb_next = zi + (u - ib) * (zl[ib + 1] - zi)
        v0 = (zb_next - zb) / h
        if lag:
            i_use = i_cmd + (i_f - i_cmd) * mean_gain
            i_f = i_cmd + (i_f - i_cmd) * e
        else:
            i_use = i_cmd
            i_f = i_cmd
        xs = work[fi]
        vs = work[fi + nn]
        xr = xs - zb
        if not has_force:
            c0i = c0a + i_use * (c0b + i_use * c0c)
            ali = ala + i_use * (alb + i_use * alc)
            f = c0i * (1000.0 * (vs - v0)) + k0 * (1000.0 * xr - xoff) + ali * z
        else:
            f = force
        ff = fric * w if fric != 0.0 else 0.0
        fst = 0.0
        if stops:
            ax = abs(xr)
            if ax > lim:
                d = ax - lim
                fst = (kst * d if prog == 0.0 else kst * d * (1.0 + prog * d)) * (1.0 if xr > 0 else -1.0)
        ft = f + fst
        if fric != 0.0:
            ft += ff
        for r in range(ns):
            acc = disc[r, 0] * work[0]
            for c in range(1, ns):
                acc += disc[r, c] * work[c]
            work[ns + r] = acc + disc[r, ns] * zb + disc[r, ns + 1] * v0 + disc[r, ns + 2] * ft
        xr1 = work[ns + fi] - zb_next
        if (not has_force) or fric != 0.0:
            dx1 = 1000.0 * (xr1 - xr)
            df = 0.0
            if not has_force:
                z1 = _hyst(prm, z, dx1)
                f1 = c0i * (1000.0 * (work[ns + fi + nn] - v0)) + k0 * (1000.0 * xr1 - xoff) + ali * z1
                df = 0.5 * (f1 - f)
                f += df
            if fric != 0.0:
                w1 = hyst_n1(ka, 0.0, ka, w, 0.001 * dx1)
                dff = 0.5 * (fric * w1 - ff)
                df += dff
            for r in range(ns):
                work[ns + r] += disc[r, ns + 2] * df
        f_applied = f
        for r in range(ns):
            work[r] = work[ns + r]
        dxr = (work[fi] - zb_next) - xr
        de = f * dxr
        e_d += de
        if de < 0.0:
            e_in -= de
        z = _hyst(prm, z, 1000.0 * dxr)
        if fric != 0.0:
            w = hyst_n1(ka, 0.0, ka, w, dxr)
        if stops:
            inside = abs(work[fi] - zb_next) > lim
            if inside and not in_stop:
                hits += 1.0
            in_stop = inside
        zb = zb_next
    for r in range(ns):
        st[r] = work[r]
    st[ns + S_Z] = z
    st[ns + S_W] = w
    st[ns + S_I] = i_f
    st[ns + S_ED] = e_d
    st[ns + S_EIN] = e_in
    st[ns + S_HITS] = hits
    st[ns + S_INSTOP] = 1.0 if in_stop else 0.0
    st[ns + S_T] = t_next
    st[ns + S_V0] = v0
    st[ns + S_DTS] += dt
    output(st, prm, elem, masses, zl, i_f if not has_force else i_cmd, force, has_force, st[ns + S_DTS], out,
           work)
    if sample:
        st[ns + S_V0S] = v0
        st[ns + S_DTS] = 0.0
    return f_applied


@njit(**INLINE)
def output(st, prm, elem, masses, zl, i_now, force, has_force, dt, out, tot):
    """The sample at the present state (:meth:`mrseat.models.plant.Plant._output`) into ``out`` (``tot`` float64
    [>= nodes]: scratch for the node forces, its first entries)."""
    nn = int(prm[P_NODES])
    ns = 2 * nn
    fi = int(prm[P_FRAME])
    zb = _base(zl, prm[P_FS_IN], st[ns + S_T])
    v0 = st[ns + S_V0]
    xr = st[fi] - zb
    vr = st[fi + nn] - v0
    z = st[ns + S_Z]
    if not has_force:
        i = st[ns + S_I]
        f = ((prm[P_C0A] + i * (prm[P_C0B] + i * prm[P_C0C])) * (1000.0 * vr) + prm[P_K0] * (1000.0 * xr - prm[P_X0])
             + (prm[P_ALA] + i * (prm[P_ALB] + i * prm[P_ALC])) * z)
    else:
        f = force
    total = f
    lim = prm[P_LIM]
    if prm[P_STOPS] != 0.0 and abs(xr) > lim:
        d = abs(xr) - lim
        kst, prog = prm[P_KST], prm[P_PROG]
        fst = kst * d if prog == 0.0 else kst * d * (1.0 + prog * d)
        total += fst * (1.0 if xr > 0 else -1.0)
    if prm[P_FRIC] != 0.0:
        total += prm[P_FRIC] * st[ns + S_W]
    for r in range(nn):
        tot[r] = 0.0
    for r in range(elem.shape[0]):
        i = int(elem[r, 0])
        j = int(elem[r, 1])
        k = elem[r, 2]
        c = elem[r, 3]
        if j < 0:
            fe = k * (st[i] - zb)
            if c != 0.0:
                fe += c * (st[i + nn] - v0)
        else:
            fe = k * (st[i] - st[j]) + c * (st[i + nn] - st[j + nn])
            tot[j] += fe
        tot[i] -= fe
    tot[fi] -= total
    out[O_T] = st[ns + S_T]
    out[O_XREL] = xr
    out[O_VREL] = vr
    out[O_ASEAT] = tot[fi] / masses[fi]
    out[O_AFLOOR] = (v0 - st[ns + S_V0S]) / dt
    out[O_FORCE] = f
    out[O_CURRENT] = i_now
    out[O_Z1] = st[0]
    out[O_ZS] = st[fi]
    out[O_V1] = st[nn]
    out[O_VS] = st[fi + nn]
    out[O_A1] = tot[0] / masses[0]
    out[O_Z0] = zb
    out[O_V0] = v0
    out[O_HYST] = z
    out[O_HITS] = st[ns + S_HITS]
    out[O_ED] = st[ns + S_ED]
    out[O_EIN] = st[ns + S_EIN]
    sf = int(prm[P_SURFACE])
    out[O_ASURF] = tot[sf] / masses[sf]
    out[O_CLIP] = 0.0


def sample_of(out: np.ndarray) -> PlantOutput:
    """``out`` as a :class:`~mrseat.models.plant.PlantOutput`."""
    o = out.tolist()
    return PlantOutput(o[O_T], o[O_XREL], o[O_VREL], o[O_ASEAT], o[O_AFLOOR], o[O_FORCE], o[O_CURRENT], o[O_Z1],
                       o[O_ZS], o[O_V1], o[O_VS], o[O_A1], o[O_Z0], o[O_V0], o[O_HYST], int(o[O_HITS]), o[O_ED],
                       o[O_EIN], o[O_ASURF], int(o[O_CLIP]))


class CompiledPlant:
    """The reference :class:`~mrseat.models.plant.Plant`'s API on the compiled step: the same samples, bit for bit,
    for callers that step the plant one period at a time (the HIL's plant node)."""

    def __init__(self, excitation, seat=None, damper=None, max_substep: float = 2.5e-4):
        self.ref = Plant(excitation, seat, damper, max_substep)
        self.exc, self.seat, self.damper = self.ref.exc, self.ref.seat, self.ref.damper
        self.prm, self.elem, self.masses, self.zl = plant_arrays(self.ref)
        self._discs: dict[float, np.ndarray] = {}
        self.out = np.zeros(NOUT)
        self.work = np.zeros(4 * self.ref.model.n)
        self.reset()

    def reset(self):
        """Back to t = 0 (:meth:`mrseat.models.plant.Plant.reset`)."""
        self.ref.reset()
        self.st = state_array(self.ref)

    @property
    def t(self) -> float:
        """The present time [s]."""
        return float(self.st[2 * self.ref.model.n + S_T])

    @property
    def t_end(self) -> float:
        """The excitation's duration [s]."""
        return self.ref.t_end

    def disc(self, dt: float) -> np.ndarray:
        """The sub-step model for steps of ``dt`` [s], kept per step length."""
        d = self._discs.get(dt)
        if d is None:
            d = self._discs[dt] = disc_array(self.ref, dt)
        return d

    def step(self, current: float, dt: float, force: float | None = None, sample: bool = True,
             direct: bool = False) -> PlantOutput:
        """:meth:`mrseat.models.plant.Plant.step`, compiled."""
        if not dt > 0:
            raise InputError(f"dt must be positive, got {dt}")
        if self.t + dt > self.t_end + 1e-9:
            raise InputError(f"step to t={self.t + dt:.6f} s runs past the excitation end {self.t_end:.6f} s")
        if not math.isfinite(current):
            raise InputError("current must be finite")
        plant_step(self.st, self.prm, self.elem, self.masses, self.disc(dt), self.zl, float(current), float(dt),
                   0.0 if force is None else float(force), force is not None, bool(direct), bool(sample), self.out,
                   self.work)
        return sample_of(self.out)

    def state_output(self) -> PlantOutput:
        """The sample at the present state without advancing (t = 0)."""
        output(self.st, self.prm, self.elem, self.masses, self.zl, float(self.st[2 * self.ref.model.n + S_I]), 0.0,
               False, 1.0, self.out, self.work)
        return sample_of(self.out)
