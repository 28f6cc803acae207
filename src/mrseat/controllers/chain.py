"""Controllers built from parts: the semi-active chain, passive, on-off, active.

``SemiActiveChain(law, inverse)`` is the paper's Fig. 11 structure: force law
-> semi-active limiter -> inverse model -> coil current, with the hysteresis
observer shared by the limiter and the analytic inverse. The comfort laws'
chains (:mod:`.comfort`) add the driver-lag inverse after the inverse model and
the play operator before the hysteresis observer (``lag_comp``, ``play``), and
give laws that ask for it the damper's model force at the present motion and the
modelled fluid current.

The **idle rule** (``idle``, off by default; on in the shipped adaptive skyhook): the coil gets 0 A unless the
law's demand is dissipative and more than the damper gives at 0 A, in the model at the present motion; the
limited force is then that 0 A force. Without it the limiter clips a non-dissipative demand to 0 N and the
inverse looks for the current whose force is nearest 0 N (or nearest a demand below the 0 A force): just after
a reversal the hysteretic force opposes the viscous one, the force falls with the current, and the chain drives
current to cancel force, which the coil's lag and the observer's error turn into force at the wrong time. On
the floors study's runs that is about 1.3 % of the periods, at 0.15-0.19 A on average. A law with every gain
zero is, with the rule, the seat at 0 A to the bit (tested); the rule took 0.2-1.6 % off the shipped law's a_w
on every case of the floors study (docs/laws.md).
"""
from __future__ import annotations

from ..errors import InputError
from ..models.plant import idles
from .base import Command, ControlContext, Controller
from .comfort import DriverLagInverse, Play
from .estimators import AbsoluteMotion, HysteresisObserver
from .inverse import INVERSES
from .limiter import SemiActiveLimiter


def _kernel_laws():
    # inside: mrseat.kernel.laws imports numba, which a controller built for the reference path never needs
    from ..kernel import laws

    return laws


class SemiActiveChain(Controller):
    """Force law -> semi-active limiter -> inverse -> (driver-lag inverse) -> current.

    Parameters
    ----------
    name : str
    law : a force law (``reset(ctx)``, ``demand(s)``, ``commit(f)``, ``describe()``)
    inverse : {"analytic", "exact", "anfis"}
    lag_comp : bool
        put the current through the driver lag's inverse (the context's damper tau)
    play : float
        play of the deflection before the hysteresis observer [m]
    idle : bool
        the idle rule (module docstring): 0 A unless the demand is dissipative and more than 0 A gives
    """

    def __init__(self, name: str, law, inverse: str = "analytic", lag_comp: bool = False, play: float = 0.0,
                 idle: bool = False):
        if inverse not in INVERSES:
            raise InputError(f"unknown inverse {inverse!r}; use one of {', '.join(INVERSES)}")
        if not (play >= 0 and play < 0.01):
            raise InputError(f"play must be in [0, 10 mm), got {play!r} m")
        self.name = name
        self.law = law
        self.inverse_name = inverse
        self.lag_comp = bool(lag_comp)
        self.play_width = float(play)
        self.idle = bool(idle)
        #: a callable(damper) -> inverse used instead of the named one (e.g. a recording inverse)
        self.inverse_factory = None

    def reset(self, ctx: ControlContext) -> None:
        """Clear the state for a run with control period ``ctx.dt`` [s] (the context's damper and seat).
        Builds the hysteresis observer, the limiter and the inverse on the context's damper model.
        """
        self.law.reset(ctx)
        self.obs = HysteresisObserver(ctx.damper)
        self.limiter = SemiActiveLimiter(ctx.damper)
        self.inverse = (self.inverse_factory or INVERSES[self.inverse_name])(ctx.damper)
        self.truth = self.inverse.uses_truth
        self.play = Play(self.play_width)
        self.lag = DriverLagInverse(ctx.damper.tau if self.lag_comp else 0.0, ctx.dt, ctx.damper.current_max)
        self.damper = ctx.damper
        self.wants_force = getattr(self.law, "needs_model_force", False)

    def step(self, s) -> Command:
        """One control period: sensor sample ``s`` -> :class:`Command` (the current [A], with the law's demand and
        the limited force [N] for the report).
        """
        if self.truth:  # the exact inverse: the limiter clips to the damper's true envelope
            z_hat = s.hyst_z
            x, v = s.zs - s.z0, s.vs - s.v0
            f_dem = self.law.demand(s)
        else:
            z_hat = self.obs.update(self.play(s.x_rel))
            x, v = s.x_rel, s.v_rel
            if self.wants_force:  # the damper's force now, at the modelled fluid current
                self.law.model_force = self.damper.force(1000.0 * x, 1000.0 * v, z_hat, self.lag.i_model)
            f_dem = self.law.demand(s)
        f0 = self.damper.force(1000.0 * x, 1000.0 * v, z_hat, 0.0) if self.idle else 0.0
        if self.idle and idles(f_dem, v, f0):  # 0 A, and the force it gives
            f_des, cmd = f0, Command(0.0, direct=self.truth)
        else:
            f_des = self.limiter.limit(f_dem, x, v, z_hat)
            cmd = self.inverse.command(f_des, s, z_hat)
        self.law.commit(f_des)
        if not self.truth:
            cmd.current = self.lag.command(cmd.current)
        cmd.demand = f_dem
        cmd.desired = f_des
        return cmd

    def compiled_form(self):
        """The compiled form after :meth:`reset` (:mod:`mrseat.kernel.laws`), or None: the float ANFIS inverses,
        a replaced inverse and laws without one run on the reference path."""
        law_form = getattr(self.law, "compiled_law", None)
        if self.inverse_factory is not None or self.inverse_name not in ("analytic", "exact") or law_form is None:
            return None
        kl = _kernel_laws()
        f = kl.CompiledForm(kl.K_CHAIN)
        f.damper(self.damper)
        f.cp[kl.CP_INV] = kl.INV_EXACT if self.inverse_name == "exact" else kl.INV_ANALYTIC
        f.cp[kl.CP_LAG_TAU], f.cp[kl.CP_LAG_E], f.cp[kl.CP_LAG_G] = self.lag.tau, self.lag.e, self.lag.g
        f.cp[kl.CP_PLAY] = self.play.p
        f.cp[kl.CP_IDLE] = 1.0 if self.idle else 0.0
        law_form(f)
        return f

    def describe(self):
        """The chain's structure and the law's parameters for the report (JSON-serialisable)."""
        d = {"structure": "law -> semi-active limiter -> inverse" + (" -> driver-lag inverse" if self.lag_comp else ""),
             "inverse": self.inverse_name, "law": type(self.law).__name__}
        if self.lag_comp or self.play_width:
            d.update({"lag_comp": self.lag_comp, "play": self.play_width})
        if self.idle:
            d["idle"] = True
        d.update(self.law.describe())
        return d


class Passive(Controller):
    """Constant coil current [A]."""

    def __init__(self, current: float = 0.0, name: str | None = None):
        self.current = float(current)
        self.name = name or f"passive-{current:g}A"

    def reset(self, ctx):
        """Check the current against the context's damper (``current_max`` [A])."""
        if not 0.0 <= self.current <= ctx.damper.current_max:
            raise InputError(f"passive current {self.current} A outside [0, {ctx.damper.current_max}] A")

    def step(self, s) -> Command:
        """The constant current [A], whatever the sample."""
        return Command(self.current)

    def compiled_form(self):
        """The compiled form (:mod:`mrseat.kernel.laws`): the constant current."""
        kl = _kernel_laws()
        f = kl.CompiledForm(kl.K_PASSIVE)
        f.law(self.current)
        return f

    def describe(self):
        """The law's parameters for the report (JSON-serialisable)."""
        return {"current": self.current}


class OnOffSkyhook(Controller):
    """On-off skyhook: I_max when vs v_rel > 0, else 0 A."""

    def __init__(self, name: str = "onoff-skyhook", sensing: str = "measured", f_corner: float = 0.2):
        self.name = name
        self.est = AbsoluteMotion(f_corner, sensing)

    def reset(self, ctx):
        """Clear the state for a run with control period ``ctx.dt`` [s] (the context's damper and seat)."""
        self.est.reset(ctx.dt)
        self.imax = ctx.damper.current_max

    def step(self, s) -> Command:
        """I_max [A] when the estimated absolute seat velocity and the deflection rate have the same sign, else 0."""
        _, vs = self.est.update(s)
        return Command(self.imax if vs * s.v_rel > 0.0 else 0.0)

    def compiled_form(self):
        """The compiled form after :meth:`reset` (:mod:`mrseat.kernel.laws`)."""
        kl = _kernel_laws()
        f = kl.CompiledForm(kl.K_ONOFF)
        f.cp[kl.CP_IMAX] = self.imax
        f.estimator(self.est)
        return f

    def describe(self):
        """The law's parameters for the report (JSON-serialisable)."""
        return {"sensing": self.est.sensing}


class ActiveSkyhook(Controller):
    """Ideal active skyhook: a force actuator with no limits, F = c_sky vs.

    Not realisable with a damper; the physical bound for comparison.
    """

    def __init__(self, c_sky: float = 2000.0, name: str = "active-skyhook", sensing: str = "measured",
                 f_corner: float = 0.2):
        self.name = name
        self.c_sky = c_sky
        self.est = AbsoluteMotion(f_corner, sensing)

    def reset(self, ctx):
        """Clear the state for a run with control period ``ctx.dt`` [s] (the context's damper and seat)."""
        self.est.reset(ctx.dt)

    def step(self, s) -> Command:
        """The force [N] c_sky vs, applied by an ideal actuator (no current, no limits)."""
        _, vs = self.est.update(s)
        f = self.c_sky * vs
        return Command(0.0, force=f, demand=f, desired=f)

    def compiled_form(self):
        """The compiled form after :meth:`reset` (:mod:`mrseat.kernel.laws`)."""
        kl = _kernel_laws()
        f = kl.CompiledForm(kl.K_ACTIVE)
        f.estimator(self.est)
        f.law(self.c_sky)
        return f

    def describe(self):
        """The law's parameters for the report (JSON-serialisable)."""
        return {"c_sky": self.c_sky, "sensing": self.est.sensing}
