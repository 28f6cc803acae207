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

from ..errors import InputError
from .bouc_wen import BoucWenParams, hysteresis_n1, hysteresis_step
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
    a_surface : float
        acceleration of the seat surface [m/s^2], where ISO 10326-1 puts the pad between the cushion
        and the person (the frame's own without a cushion)
    clipped : int
        a sensor reading's signals at their end of scale (:data:`mrseat.models.sensors.CLIP_BITS`; the plant's
        own samples: 0)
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
    a_surface: float = math.nan
    clipped: int = 0


class Plant:
    """Seat + damper + base excitation, advanced by :meth:`step`: the readable reference.

    The compiled closed loop (:mod:`mrseat.kernel`) runs the same physics, operation for operation, and
    is the default path of a study; this class is what it is checked against (bit for bit).

    Parameters
    ----------
    excitation : Excitation
        base displacement input; the plant stops at its end
    seat : SeatParams
        the seat and the person (:mod:`mrseat.models.seat`)
    damper : BoucWenParams
        the damper and its driver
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
        self.model = self.seat.lumped()
        self._disc_cache: dict[float, tuple] = {}
        self._last_h, self._last_disc = None, None
        self._zl = self.exc.z0.tolist()  # Python floats index ~10x faster than numpy scalars
        self._fs_in = float(self.exc.fs)
        self.reset()

    # -- state ---------------------------------------------------------------
    def reset(self):
        """Back to t = 0: every mass at the base position, z = 0, no current; moving with the floor's first
        velocity when the excitation starts moving (:attr:`Excitation.moving_start`), so the floor
        accelerometer's first difference is the floor's own, not a step from rest."""
        z0 = float(self.exc.z0[0])
        n = self.model.n
        v_start = self.exc.start_velocity()
        self.t = 0.0
        self._x = [z0] * n + [v_start] * n  # positions [m], velocities [m/s] of the nodes
        self._z = 0.0  # hysteresis [mm]
        self._w = 0.0  # friction state [-]
        self._i = 0.0  # fluid current [A]
        self._v0 = v_start
        self._v0_sample = v_start  # base velocity at the last sensor sample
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
        # long: the reference step reads operation for operation as the compiled one
        # (mrseat.kernel.plant.plant_step, one numba function), and the two are held equal bit for bit: split
        # one, and the other no longer lines up with it for a reader checking them side by side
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
        ns = len(Gz)
        nn = ns // 2
        fi = self.model.frame  # the frame's position; its velocity is fi + nn
        c0a, c0b, c0c = dp.c0_poly
        ala, alb, alc = dp.alpha_poly
        k0, xoff = dp.k0, dp.x0
        seat = self.seat
        stops = seat.end_stops
        lim, kst, prog = seat.travel_limit, seat.stop_stiffness, seat.stop_progression
        fric = seat.friction
        if fric:
            ka = 1.0 / seat.friction_slip  # Dahl: A = gamma = 1/slip, beta = 0, w in [-1, 1]
        lag = dp.tau > 0.0
        if lag:
            e = math.exp(-h / dp.tau)
            mean_gain = dp.tau / h * (1.0 - e)
        X = list(self._x)
        z = self._z
        w = self._w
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
            xs, vs = X[fi], X[fi + nn]
            xr = xs - zb
            if force is None:
                c0i = c0a + i_use * (c0b + i_use * c0c)
                ali = ala + i_use * (alb + i_use * alc)
                f = c0i * (1000.0 * (vs - v0)) + k0 * (1000.0 * xr - xoff) + ali * z
            else:
                f = force
            ff = fric * w if fric else 0.0  # friction [N], opposing the motion like the damper
            fst = 0.0
            if stops:
                ax = abs(xr)
                if ax > lim:
                    d = ax - lim
                    fst = (kst * d if not prog else kst * d * (1.0 + prog * d)) * (1.0 if xr > 0 else -1.0)
            ft = f + fst
            if fric:
                ft += ff
            N = [0.0] * ns
            for r in range(ns):
                row = Phi[r]
                acc = row[0] * X[0]
                for c in range(1, ns):
                    acc += row[c] * X[c]
                N[r] = acc + Gz[r] * zb + Gv[r] * v0 + Gf[r] * ft
            xr1 = N[fi] - zb_next
            if force is None or fric:
                # Heun: re-evaluate the damper's (and the friction's) force at the predicted end of the sub-step
                # and apply the mean (the model is linear in F)
                dx1 = 1000.0 * (xr1 - xr)
                df = 0.0
                if force is None:
                    z1 = hyst(dp, z, dx1) if nonlinear_z else hysteresis_n1(A_, beta_, gamma_, z, dx1)
                    f1 = c0i * (1000.0 * (N[fi + nn] - v0)) + k0 * (1000.0 * xr1 - xoff) + ali * z1
                    df = 0.5 * (f1 - f)
                    f += df
                if fric:
                    w1 = hysteresis_n1(ka, 0.0, ka, w, 0.001 * dx1)
                    dff = 0.5 * (fric * w1 - ff)
                    df += dff
                for r in range(ns):
                    N[r] += Gf[r] * df
            f_applied = f
            X = N
            dxr = (X[fi] - zb_next) - xr
            de = f * dxr  # J: the sub-step's mean force times its relative travel
            e_d += de
            if de < 0.0:
                e_in -= de
            dx_mm = 1000.0 * dxr
            z = hyst(dp, z, dx_mm) if nonlinear_z else hysteresis_n1(A_, beta_, gamma_, z, dx_mm)
            if fric:
                w = hysteresis_n1(ka, 0.0, ka, w, dxr)
            if stops:
                inside = abs(X[fi] - zb_next) > lim
                if inside and not self._in_stop:
                    self._stop_hits += 1
                self._in_stop = inside
            zb = zb_next
        t = t_next
        self._nsub_total += n
        self._x = X
        self._z = z
        self._w = w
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

    def suspension_forces(self, xr: float, vr: float, force: float | None = None) -> tuple[float, float]:
        """(the damper's force, the whole suspension force) [N] now at deflection ``xr`` [m] and rate ``vr``
        [m/s]: the Bouc-Wen force at the state's hysteresis and fluid current (or the ideal actuator's
        ``force``), plus the friction and the end stop."""
        dp = self.damper
        f = dp.force(1000.0 * xr, 1000.0 * vr, self._z, self._i) if force is None else force
        s = self.seat
        total = f
        if s.end_stops and abs(xr) > s.travel_limit:
            d = abs(xr) - s.travel_limit
            fst = s.stop_stiffness * d if not s.stop_progression else s.stop_stiffness * d * (1.0 + s.stop_progression * d)
            total += fst * (1.0 if xr > 0 else -1.0)
        if s.friction:
            total += s.friction * self._w
        return f, total

    def accelerations(self, zb: float, v0: float, f_total: float) -> list:
        """The node accelerations [m/s^2] now, for the base at ``zb`` [m] moving at ``v0`` [m/s] and the
        suspension force ``f_total`` [N] on the frame: each element's force on its two nodes, over the mass."""
        m = self.model
        X = self._x
        n = m.n
        tot = [0.0] * n
        for i, j, k, c in m.elements:
            if j < 0:
                fe = k * (X[i] - zb)
                if c:
                    fe += c * (X[i + n] - v0)
            else:
                fe = k * (X[i] - X[j]) + c * (X[i + n] - X[j + n])
                tot[j] += fe
            tot[i] -= fe
        tot[m.frame] -= f_total
        return [tot[i] / m.masses[i] for i in range(n)]

    def _output(self, i_now: float, force: float | None, dt: float, f_last: float) -> PlantOutput:
        X = self._x
        n = self.model.n
        fi = self.model.frame
        zb = self._base(self.t)
        v0 = self._v0
        xr = X[fi] - zb
        vr = X[fi + n] - v0
        f, fs_total = self.suspension_forces(xr, vr, force)
        acc = self.accelerations(zb, v0, fs_total)
        a_floor = (v0 - self._v0_sample) / dt
        self._force = f
        return PlantOutput(self.t, xr, vr, acc[fi], a_floor, f, i_now, X[0], X[fi], X[n], X[fi + n], acc[0], zb, v0,
                           self._z, self._stop_hits, self._e_damper, self._e_in, acc[self.model.surface])

    def state_output(self) -> PlantOutput:
        """The sensor readings at the current state without advancing (used at t = 0)."""
        return self._output(self._i, None, 1.0, 0.0)

    def solve_current(self, force: float) -> float:
        """The current [A] that makes the damper produce ``force`` [N] in the present state.

        Uses the true hysteresis state (an oracle, for the exact inverse);
        clipped to [0, current_max].
        """
        n, fi = self.model.n, self.model.frame
        zb = self._base(self.t)
        return current_for_force(self.damper, force, 1000.0 * (self._x[fi] - zb), 1000.0 * (self._x[fi + n] - self._v0),
                                 self._z)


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
    return solve_current(c0a, c0b, c0c, ala, alb, alc, p.k0, p.x0, p.current_max, force, x_mm, v_mm, z_mm)


def solve_current(c0a: float, c0b: float, c0c: float, ala: float, alb: float, alc: float, k0: float, x0: float,
                  imax: float, force: float, x_mm: float, v_mm: float, z_mm: float) -> float:
    """:func:`current_for_force` on the coefficients themselves: c0 = (c0a, c0b, c0c) [N s/mm per A^k],
    alpha = (ala, alb, alc) [N/mm per A^k], k0 [N/mm], x0 [mm], imax [A]; the current [A] for ``force`` [N] at
    x [mm], v [mm/s], z [mm]. Plain floats: the compiled loop runs this same function."""
    a = c0c * v_mm + alc * z_mm
    b = c0b * v_mm + alb * z_mm
    c = c0a * v_mm + ala * z_mm + k0 * (x_mm - x0) - force
    best = -1.0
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
                if 0.0 <= r2 <= imax and (best < 0.0 or r2 < best):
                    best = r2
            elif 0.0 <= imax:
                best = 0.0
    if best >= 0.0:
        return best
    f_hi = (a * imax + b) * imax + c
    return 0.0 if abs(c) <= abs(f_hi) else imax


def force_envelope(p: BoucWenParams, x_mm: float, v_mm: float, z_mm: float) -> tuple[float, float]:
    """Smallest and largest force [N] the damper can produce now, over I in [0, current_max]."""
    c0a, c0b, c0c = p.c0_poly
    ala, alb, alc = p.alpha_poly
    return envelope(c0a, c0b, c0c, ala, alb, alc, p.k0, p.x0, p.current_max, x_mm, v_mm, z_mm)


def idles(f_dem: float, v: float, f0: float) -> bool:
    """The semi-active chain's idle rule (:mod:`mrseat.controllers.chain`) for demand ``f_dem`` [N] at relative
    velocity ``v`` [m/s], where the damper gives ``f0`` [N] at 0 A: True when the demand is not dissipative, or
    0 A gives at least as much in its direction. Plain floats: the compiled loop runs this same function."""
    if f_dem * v <= 0.0:
        return True
    return f0 >= f_dem if v > 0.0 else f0 <= f_dem


def envelope(c0a: float, c0b: float, c0c: float, ala: float, alb: float, alc: float, k0: float, x0: float,
             imax: float, x_mm: float, v_mm: float, z_mm: float) -> tuple[float, float]:
    """:func:`force_envelope` on the coefficients themselves (as :func:`solve_current`): (F_lo, F_hi) [N]."""
    a = c0c * v_mm + alc * z_mm
    b = c0b * v_mm + alb * z_mm
    c = c0a * v_mm + ala * z_mm + k0 * (x_mm - x0)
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
