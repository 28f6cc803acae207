"""The step-wise plant: 2-DOF human-seat model + Bouc-Wen MR damper + base input.

One API serves the offline loop, the cffi firmware loop and the HIL plant
node::

    plant = Plant(excitation, seat=SeatParams(), damper=BoucWenParams.preset())
    out = plant.step(current=0.4, dt=1/2000)     # -> PlantOutput

``step(current, dt)`` holds the commanded coil current over ``dt`` and returns
what the sensors read at the end of the step. ``step(current, dt, force=F)``
instead applies the force ``F`` [N] exactly (the ideal active actuator);
``current`` is then only recorded. ``step(current, dt, direct=True)`` bypasses
the driver lag (the exact inverse's ideal driver).

Notes
-----
*Integration.* Each step is split into sub-steps of at most ``max_substep`` [s] (default
0.25 ms, two per 2 kHz control period). On a sub-step the seat is advanced with
its exact discrete model (:meth:`SeatParams.discretize`: force held, base
displacement linear). The damper force is treated by Heun's method: evaluated
at the start, the sub-step taken, the force re-evaluated at the predicted end
(with the hysteresis advanced exactly over the predicted relative
displacement, :func:`bouc_wen.hysteresis_step`), and the step corrected with
the mean force -- exact for the linear part, second order for the coupling.
Against the damper's pre-yield stiffness (alpha A, up to 4.3e6 N/m at 1.5 A)
on the 10 kg seat a sub-step is omega h = 0.16 rad. Measured against scipy's
implicit Radau solver (rtol 1e-9) on a 2 Hz / 10 mm base sine at 1 A: rms error
of the operator acceleration 0.03 % at 0.25 ms, 0.12 % at 0.5 ms; the test
suite checks it.

The driver lag (``damper.tau`` > 0) is exact for a held command: the fluid
current follows I' = (I_cmd - I)/tau, and the force on a sub-step uses the
sub-step mean of I.

End stops (``seat.end_stops``) add ``stop_stiffness * (|x| - limit)`` against
the deflection beyond ``travel_limit``; an entry into the stop counts as a hit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .bouc_wen import BoucWenParams, _hyst_exact_n1, hysteresis_step
from .errors import InputError
from .road import Excitation
from .seat import SeatParams


@dataclass(slots=True)
class PlantOutput:
    """What the plant gives at the end of a step.

    Measured (what the real seat's sensors give, DOMAIN.md section 4):

    Attributes
    ----------
    t : float
        time [s]
    x_rel : float
        suspension deflection zs - z0 [m] (linkage potentiometer)
    v_rel : float
        relative velocity zs' - z0' [m/s]
    a_seat : float
        seat (cushion) acceleration zs'' [m/s^2] (accelerometer)
    a_floor : float
        cab-floor acceleration z0'' [m/s^2], backward difference of the base velocity
        since the last sensor sample
    force : float
        damper force [N], positive opposing positive v_rel (load cell)
    current : float
        coil current at the fluid [A]

    Simulation truth (not available to a real controller):

    z1, zs : float
        operator and seat absolute displacement [m]
    v1, vs : float
        their velocities [m/s]
    a1 : float
        operator (body mass) acceleration [m/s^2]
    z0, v0 : float
        base displacement [m] and velocity [m/s]
    hyst_z : float
        Bouc-Wen hysteresis state [mm]
    stop_hits : int
        end-stop entries so far
    e_damper : float
        net work the damper has taken from the seat since t = 0 [J]
        (the integral of F v_rel dt; positive: dissipated)
    e_in : float
        work the damper has put into the seat since t = 0 [J] (the integral of
        max(0, -F v_rel) dt, per integration sub-step; a real damper returns only what its
        accumulator spring and hysteresis stored)
    """

    t: float
    x_rel: float
    v_rel: float
    a_seat: float
    a_floor: float
    force: float
    current: float
    z1: float
    zs: float
    v1: float
    vs: float
    a1: float
    z0: float
    v0: float
    hyst_z: float
    stop_hits: int
    e_damper: float = 0.0
    e_in: float = 0.0


class Plant:
    """Seat + damper + base excitation, advanced by :meth:`step`.

    Parameters
    ----------
    excitation : Excitation
        base displacement input; the plant stops at its end
    seat : SeatParams
    damper : BoucWenParams
    max_substep : float
        largest internal integration step [s]
    """

    def __init__(self, excitation: Excitation, seat: SeatParams | None = None,
                 damper: BoucWenParams | None = None, max_substep: float = 2.5e-4):
        self.exc = excitation
        self.seat = seat or SeatParams()
        self.damper = damper or BoucWenParams.preset()
        if not max_substep > 0:
            raise InputError("max_substep must be positive")
        self.max_substep = float(max_substep)
        self._disc_cache: dict[float, tuple] = {}
        self._last_h, self._last_disc = None, None
        self._zl = self.exc.z0.tolist()  # Python floats index ~10x faster than numpy scalars
        self._fs_in = float(self.exc.fs)
        self.reset()

    # -- state ---------------------------------------------------------------
    def reset(self):
        """Back to rest at t = 0 (seat at the base position, z = 0, no current)."""
        z0 = float(self.exc.z0[0])
        self.t = 0.0
        self._x = [z0, z0, 0.0, 0.0]  # z1, zs, v1, vs [m, m, m/s, m/s]
        self._z = 0.0  # hysteresis [mm]
        self._i = 0.0  # fluid current [A]
        self._v0 = 0.0
        self._v0_sample = 0.0  # base velocity at the last sensor sample
        self._dt_sample = 0.0  # time since the last sensor sample
        self._stop_hits = 0
        self._in_stop = False
        self._force = 0.0
        self._nsub_total = 0
        self._e_damper = 0.0  # J
        self._e_in = 0.0  # J

    @property
    def t_end(self) -> float:
        """The excitation's duration [s]."""
        return self.exc.duration

    def _disc(self, h: float):
        if h == self._last_h:
            return self._last_disc
        key = round(h, 15)
        d = self._disc_cache.get(key)
        if d is None:
            Phi, Gz, Gv, Gf = self.seat.discretize(h)
            d = (tuple(map(tuple, Phi.tolist())), tuple(Gz.tolist()), tuple(Gv.tolist()), tuple(Gf.tolist()))
            self._disc_cache[key] = d
        self._last_h, self._last_disc = h, d
        return d

    def _base(self, t: float) -> float:
        """Base displacement [m] at time t (linear between samples, held at the ends)."""
        z = self._zl
        u = t * self._fs_in
        i = int(u)
        n = len(z) - 1
        if i >= n:
            return z[n]
        if i < 0:
            return z[0]
        zi = z[i]
        return zi + (u - i) * (z[i + 1] - zi)

    # -- stepping ------------------------------------------------------------
    def step(self, current: float, dt: float, force: float | None = None, sample: bool = True,
             direct: bool = False) -> PlantOutput:
        """Advance by ``dt`` [s] with the commanded ``current`` [A] held.

        If ``force`` [N] is given, that force is applied exactly instead of the
        Bouc-Wen force (an ideal force actuator: the active bound); the current
        is recorded only. The command is clipped to [0, current_max]: a driver
        cannot do more. ``direct=True`` puts the command into the fluid at the
        start of the step, without the driver's lag (the exact inverse's ideal
        driver); the damper then follows its own physics over the step.
        ``sample=False`` advances without taking a sensor sample (a command
        change inside a control period): the floor accelerometer's difference
        then spans the whole time since the last sample.
        """
        if not dt > 0:
            raise InputError(f"dt must be positive, got {dt}")
        if self.t + dt > self.t_end + 1e-9:
            raise InputError(f"step to t={self.t + dt:.6f} s runs past the excitation end {self.t_end:.6f} s")
        if not math.isfinite(current):
            raise InputError("current must be finite")
        dp = self.damper
        i_cmd = min(max(current, 0.0), dp.current_max)
        n = max(1, int(math.ceil(dt / self.max_substep - 1e-9)))
        h = dt / n
        Phi, Gz, Gv, Gf = self._disc(h)
        (p00, p01, p02, p03), (p10, p11, p12, p13), (p20, p21, p22, p23), (p30, p31, p32, p33) = Phi
        gz0, gz1, gz2, gz3 = Gz
        gv0, gv1, gv2, gv3 = Gv
        gf0, gf1, gf2, gf3 = Gf
        c0a, c0b, c0c = dp.c0_poly
        ala, alb, alc = dp.alpha_poly
        k0, xoff = dp.k0, dp.x0
        seat = self.seat
        stops = seat.end_stops
        lim, kst = seat.travel_limit, seat.stop_stiffness
        lag = dp.tau > 0.0
        if lag:
            e = math.exp(-h / dp.tau)
            mean_gain = dp.tau / h * (1.0 - e)
        x1, xs, v1, vs = self._x
        z = self._z
        i_f = i_cmd if direct else self._i
        e_d, e_in = self._e_damper, self._e_in
        t = self.t
        zb = self._base(t)
        v0 = self._v0
        nonlinear_z = dp.n != 1.0
        hyst = hysteresis_step
        f_applied = 0.0
        zl = self._zl
        fs_in = self._fs_in
        nlast = len(zl) - 1
        A_, beta_, gamma_ = dp.A, dp.beta, dp.gamma
        t0 = t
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
                i_use = i_f = i_cmd
            xr = xs - zb
            if force is None:
                c0i = c0a + i_use * (c0b + i_use * c0c)
                ali = ala + i_use * (alb + i_use * alc)
                f = c0i * (1000.0 * (vs - v0)) + k0 * (1000.0 * xr - xoff) + ali * z
            else:
                f = force
            fst = 0.0
            if stops:
                ax = abs(xr)
                if ax > lim:
                    fst = kst * (ax - lim) * (1.0 if xr > 0 else -1.0)
            ft = f + fst
            n1 = p00 * x1 + p01 * xs + p02 * v1 + p03 * vs + gz0 * zb + gv0 * v0 + gf0 * ft
            n2 = p10 * x1 + p11 * xs + p12 * v1 + p13 * vs + gz1 * zb + gv1 * v0 + gf1 * ft
            n3 = p20 * x1 + p21 * xs + p22 * v1 + p23 * vs + gz2 * zb + gv2 * v0 + gf2 * ft
            n4 = p30 * x1 + p31 * xs + p32 * v1 + p33 * vs + gz3 * zb + gv3 * v0 + gf3 * ft
            if force is None:
                # Heun: re-evaluate the damper force at the predicted end of the
                # sub-step and apply the mean (the model is linear in F)
                xr1 = n2 - zb_next
                dx1 = 1000.0 * (xr1 - xr)
                z1 = hyst(dp, z, dx1) if nonlinear_z else _hyst_exact_n1(A_, beta_, gamma_, z, dx1)
                f1 = c0i * (1000.0 * (n4 - v0)) + k0 * (1000.0 * xr1 - xoff) + ali * z1
                df = 0.5 * (f1 - f)
                n1 += gf0 * df
                n2 += gf1 * df
                n3 += gf2 * df
                n4 += gf3 * df
                f += df
            f_applied = f
            x1, xs, v1, vs = n1, n2, n3, n4
            de = f * ((xs - zb_next) - xr)  # J: the sub-step's mean force times its relative travel
            e_d += de
            if de < 0.0:
                e_in -= de
            dx_mm = 1000.0 * ((xs - zb_next) - xr)
            z = hyst(dp, z, dx_mm) if nonlinear_z else _hyst_exact_n1(A_, beta_, gamma_, z, dx_mm)
            if stops:
                inside = abs(xs - zb_next) > lim
                if inside and not self._in_stop:
                    self._stop_hits += 1
                self._in_stop = inside
            zb = zb_next
        t = t_next
        self._nsub_total += n
        self._x = [x1, xs, v1, vs]
        self._z = z
        self._i = i_f
        self._e_damper, self._e_in = e_d, e_in
        self.t = t
        self._v0 = v0
        self._dt_sample += dt
        out = self._output(i_f if force is None else i_cmd, force, self._dt_sample, f_applied)
        if sample:
            self._v0_sample = v0
            self._dt_sample = 0.0
        return out

    def _output(self, i_now: float, force: float | None, dt: float, f_last: float) -> PlantOutput:
        x1, xs, v1, vs = self._x
        zb = self._base(self.t)
        v0 = self._v0
        xr = xs - zb
        vr = vs - v0
        dp = self.damper
        if force is None:
            f = dp.force(1000.0 * xr, 1000.0 * vr, self._z, self._i)
        else:
            f = force
        fs_total = f
        s = self.seat
        if s.end_stops and abs(xr) > s.travel_limit:
            fs_total += s.stop_stiffness * (abs(xr) - s.travel_limit) * (1.0 if xr > 0 else -1.0)
        body = s.k1 * (x1 - xs) + s.c1 * (v1 - vs)
        a1 = -body / s.m1
        a_s = (body - s.ks * (xs - zb) - fs_total) / s.ms
        a_floor = (v0 - self._v0_sample) / dt
        self._force = f
        return PlantOutput(self.t, xr, vr, a_s, a_floor, f, i_now, x1, xs, v1, vs, a1, zb, v0,
                           self._z, self._stop_hits, self._e_damper, self._e_in)

    def state_output(self) -> PlantOutput:
        """The sensor readings at the current state without advancing (used at t = 0)."""
        return self._output(self._i, None, 1.0, 0.0)

    def solve_current(self, force: float) -> float:
        """The current [A] that makes the damper produce ``force`` [N] in the present state.

        Uses the true hysteresis state (an oracle, for the exact inverse);
        clipped to [0, current_max].
        """
        x1, xs, v1, vs = self._x
        zb = self._base(self.t)
        return current_for_force(self.damper, force, 1000.0 * (xs - zb), 1000.0 * (vs - self._v0), self._z)


def current_for_force(p: BoucWenParams, force: float, x_mm: float, v_mm: float, z_mm: float) -> float:
    """Solve F = c0(I) v + k0 (x - x0) + alpha(I) z for I in [0, current_max].

    F(I) is quadratic in I: a I^2 + b I + c = 0 with a = c0_2 v + alpha_2 z,
    b = c0_1 v + alpha_1 z, c = c0_0 v + alpha_0 z + k0 (x - x0) - F. Of the
    roots in range the smaller is taken; if none is in range, the end of the
    range whose force is closer to F. This is the analytic inverse (with z
    from an observer) and, with the true state, the exact one.
    """
    c0a, c0b, c0c = p.c0_poly
    ala, alb, alc = p.alpha_poly
    a = c0c * v_mm + alc * z_mm
    b = c0b * v_mm + alb * z_mm
    c = c0a * v_mm + ala * z_mm + p.k0 * (x_mm - p.x0) - force
    imax = p.current_max
    best = None
    if abs(a) < 1e-12 * (abs(b) + 1e-12):
        if abs(b) > 1e-15:
            r = -c / b
            if 0.0 <= r <= imax:
                best = r
    else:
        disc = b * b - 4.0 * a * c
        if disc >= 0.0:
            sq = math.sqrt(disc)
            q = -0.5 * (b + (sq if b >= 0 else -sq))  # numerically stable pair q/a, c/q
            if q != 0.0:
                r1, r2 = q / a, c / q
                if 0.0 <= r1 <= imax:
                    best = r1
                if 0.0 <= r2 <= imax and (best is None or r2 < best):
                    best = r2
            elif 0.0 <= imax:
                best = 0.0
    if best is not None:
        return best
    f_hi = (a * imax + b) * imax + c
    return 0.0 if abs(c) <= abs(f_hi) else imax


def force_envelope(p: BoucWenParams, x_mm: float, v_mm: float, z_mm: float) -> tuple[float, float]:
    """Smallest and largest force [N] the damper can produce now, over I in [0, current_max]."""
    c0a, c0b, c0c = p.c0_poly
    ala, alb, alc = p.alpha_poly
    a = c0c * v_mm + alc * z_mm
    b = c0b * v_mm + alb * z_mm
    c = c0a * v_mm + ala * z_mm + p.k0 * (x_mm - p.x0)
    imax = p.current_max
    f1 = (a * imax + b) * imax + c
    lo, hi = (c, f1) if c <= f1 else (f1, c)
    if a != 0.0:
        iv = -b / (2.0 * a)
        if 0.0 < iv < imax:
            fv = (a * iv + b) * iv + c
            if fv < lo:
                lo = fv
            elif fv > hi:
                hi = fv
    return lo, hi


def integrate_reference(base, seat: SeatParams, damper: BoucWenParams, current: float,
                        t_eval, rtol: float = 1e-10, atol: float = 1e-13, method: str = "DOP853"):
    """Reference solution of the full seat + damper + hysteresis ODE (for tests).

    ``base(t) -> (z0 [m], v0 [m/s])`` is a smooth base motion; the ODE (with
    ``zdot = -gamma |v| z |z|^(n-1) - beta v |z|^n + A v`` in mm) is solved by
    scipy's ``solve_ivp`` at tight tolerances at a constant current. Returns
    ``(X, z)`` at ``t_eval``.
    """
    # scipy on first use: about 0.3 s to import, which most callers of this module never need
    from scipy.integrate import solve_ivp

    A, B = seat.state_space()
    dp = damper
    c0 = dp.c0(current)
    al = dp.alpha(current)

    def rhs(t, y):
        X = y[:4]
        z = y[4]
        z0, v0 = base(t)
        xr = 1000 * (X[1] - z0)
        vr = 1000 * (X[3] - v0)
        f = c0 * vr + dp.k0 * (xr - dp.x0) + al * z
        dX = A @ X + B[:, 0] * z0 + B[:, 1] * f
        az = abs(z)
        dz = -dp.gamma * abs(vr) * z * az ** (dp.n - 1) - dp.beta * vr * az**dp.n + dp.A * vr
        return np.concatenate([dX, [dz]])

    z00, _ = base(0.0)
    y0 = np.array([z00, z00, 0.0, 0.0, 0.0])
    t_eval = np.asarray(t_eval, dtype=float)
    sol = solve_ivp(rhs, (0.0, t_eval[-1]), y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"reference solver failed: {sol.message}")
    return sol.y[:4].T, sol.y[4]
