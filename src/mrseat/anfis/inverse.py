"""The ANFIS inverse that works in the loop (issue 17): its inputs, the envelope before it, its use.

The paper's inverse learns I from (x, v, v(k-1), f, f(k-1)) on smooth 13 Hz motion at 0.75 +- 0.5 A. In
the closed loop it met what it never saw: the 0 A floor of the envelope most of the time, saturated
demands, and relative velocities outside its training range; it regressed toward its mean current and
made the paper's chain a fixed 0.5 A damper. This module builds the inverse the loop needs:

**Inputs the physics needs.** At the present motion the damper's force is a quadratic in the current,
F(I) = a I^2 + b I + c (paper Eq. 1: a and b are linear in the velocity and the hysteresis state, c holds
the 0 A force), the same quadratic the limiter and the analytic inverse form from the measured motion and
the observed hysteresis state. Written in s = I / I_max, F(s) - c = A s^2 + B s with A = a I_max^2 and
B = b I_max, so the current that gives a desired force F inside the envelope depends on two numbers only,
the **envelope inputs** (:data:`LOOP_INPUTS`, the default ``kind="envelope"``):

- u = (F - F(0)) / (F(I_max) - F(0)): where in the envelope the demand lies [-] (0: the 0 A end,
  1: the I_max end);
- rho = A / (A + B): the envelope's curvature [-] (0: a force linear in the current; Table 2 gives about
  -1 where the hysteresis dominates and 0.2 where the velocity does), clipped to [-2, 1];

u is clipped to [-0.25, 1.25] (a demand outside the envelope gets an end of [0, I_max] anyway, and the
envelope's span vanishing near v = z = 0 would otherwise stretch u without limit).

Both are dimensionless and bounded, so a small network (and a small table) covers them; the exact inverse
of the model is the root of u = rho s^2 + (1 - rho) s, and the network learns it together with what the
teacher adds (below). ``kind="state"`` takes (v, zeta, f_m) instead: the velocity [m/s], the observed
z / z_sat and f - k0 (x - x0) [N], for the comparison of structures.

**The envelope before the network.** A demand at or beyond the force of one end of [0, I_max] at the
present motion gets that end's current; only a demand strictly inside the envelope goes to the network
(:class:`LoopInverse`; the firmware does the same with the limiter's range, controller.c). The driver
lag is the driver-lag inverse's (the chain's ``lag_comp``), after the inverse, where it matters.

The training in the loop that makes the network: :mod:`mrseat.training.loop`.
"""
from __future__ import annotations

from importlib import resources

import numpy as np

from ..actuator.command import Command
from ..errors import InputError
from ..models.bouc_wen import BoucWenParams
from ..models.plant import force_envelope
from .model import load

LOOP_INPUTS = ("u [-]", "rho [-]")
STATE_INPUTS = ("v [m/s]", "zeta [-]", "f_m [N]")
INPUT_KINDS = {"envelope": LOOP_INPUTS, "state": STATE_INPUTS}
RHO_RANGE = (-2.0, 1.0)
U_RANGE = (-0.25, 1.25)  # beyond it the answer is an end of [0, I_max] anyway


def loop_inputs(p: BoucWenParams, x: float, v: float, zeta: float, f_des: float, kind: str = "envelope") -> tuple:
    """The inputs of ``kind`` for a deflection x [m], velocity v [m/s], zeta = z / z_sat [-] and desired
    force [N]: (u, rho) or (v, zeta, f_m) (module docstring)."""
    if kind == "state":
        return v, zeta, f_des - p.k0 * (1000.0 * x - p.x0)
    z = zeta * p.z_sat
    v_mm = 1000.0 * v
    a = p.c0_poly[2] * v_mm + p.alpha_poly[2] * z
    b = p.c0_poly[1] * v_mm + p.alpha_poly[1] * z
    c = p.c0_poly[0] * v_mm + p.alpha_poly[0] * z + p.k0 * (1000.0 * x - p.x0)
    A, B = a * p.current_max**2, b * p.current_max
    span = A + B
    if span == 0.0:
        return 0.0, 0.0
    u = min(max((f_des - c) / span, U_RANGE[0]), U_RANGE[1])
    rho = min(max(A / span, RHO_RANGE[0]), RHO_RANGE[1])
    return u, rho


def end_current(p: BoucWenParams, x: float, v: float, z: float, f_des: float, tol: float = 1e-9):
    """The current of the envelope's end a demand lies at or beyond, or None for an interior demand."""
    x_mm, v_mm = 1000.0 * x, 1000.0 * v
    f0 = p.force(x_mm, v_mm, z, 0.0)
    f1 = p.force(x_mm, v_mm, z, p.current_max)
    lo, hi = force_envelope(p, x_mm, v_mm, z)
    if f_des <= lo + tol:
        return 0.0 if f0 <= f1 else p.current_max
    if f_des >= hi - tol:
        return p.current_max if f1 >= f0 else 0.0
    return None


class LoopInverse:
    """The loop-trained network as an inverse (``-anfis-loop``): the envelope's ends explicitly, the
    network inside. ``model`` is an :class:`ANFIS` on the inputs of one of :data:`INPUT_KINDS` (default: the
    shipped ``mrseat/data/anfis_loop.npz``); ``recorder`` (optional) sees every interior call."""

    name = "anfis-loop"
    uses_truth = False

    def __init__(self, damper: BoucWenParams, model=None, recorder=None):
        self.p = damper
        if model is None:
            model = resources.files("mrseat") / "data" / "anfis_loop.npz"
        self.m = model if hasattr(model, "predict") else load(model)
        kinds = [k for k, names in INPUT_KINDS.items() if tuple(self.m.input_names) == names]
        if not kinds:
            raise InputError(f"the loop inverse needs a model on {' or '.join(', '.join(n) for n in INPUT_KINDS.values())}"
                             f", this one has {', '.join(self.m.input_names)}")
        self.kind = kinds[0]
        self.recorder = recorder

    def command(self, f_desired: float, s, z_hat: float):
        """The current [A] for ``f_desired`` [N] at sample ``s``: exact at the envelope's ends, the network inside."""
        i = end_current(self.p, s.x_rel, s.v_rel, z_hat, f_desired)
        if i is None:
            u = loop_inputs(self.p, s.x_rel, s.v_rel, z_hat / self.p.z_sat, f_desired, self.kind)
            i = float(self.m.predict(np.array([u]))[0])
            if self.recorder is not None:
                self.recorder(u, f_desired, s)
        return Command(i)


