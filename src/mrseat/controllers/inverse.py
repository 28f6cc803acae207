"""Inverse models: desired damper force -> coil current (paper Sect. 3, Fig. 11).

An inverse is pluggable: ``command(f_desired, sensors, z_hat) -> Command``.

- :class:`AnalyticInverse` solves the Bouc-Wen force for the current (a
  quadratic in I, :func:`~mrseat.models.plant.current_for_force`) with the
  hysteresis state from the observer; what a controller without ANFIS can do.
- :class:`ExactInverse` the physical bound of an inverse (DOMAIN.md section 4):
  at each sample, the current that makes the real damper produce the (already
  clipped) desired force *at that instant*, from the true state (an oracle),
  put into the fluid without the driver's lag; over the period the damper
  then follows its own physics (its force flips with the relative velocity),
  so it can only dissipate. It replaces the earlier "perfect" inverse, which
  held the desired force over the whole period and so injected energy
  whenever the velocity changed sign inside it (an active actuator).
- :class:`AnfisInverse` a trained ANFIS model (paper Sect. 3), float.

``uses_truth`` tells the chain to give the limiter the true state too: an
exact inverse clips to the envelope the damper really has.
"""
from __future__ import annotations

from importlib import resources

import numpy as np

from ..anfis.inverse import LoopInverse
from ..anfis.model import load
from ..models.bouc_wen import BoucWenParams
from ..models.plant import current_for_force
from .base import Command


class AnalyticInverse:
    """The inverse of the damper model (:func:`mrseat.models.plant.current_for_force`) at the measured deflection and
    rate and the observed hysteresis state: the current [A] for a desired force [N].
    """

    name = "analytic"
    uses_truth = False

    def __init__(self, damper: BoucWenParams):
        self.p = damper

    def command(self, f_desired: float, s, z_hat: float) -> Command:
        """The current for ``f_desired`` [N] at sample ``s`` (x_rel [m], v_rel [m/s]) and ``z_hat`` [mm]."""
        i = current_for_force(self.p, f_desired, 1000.0 * s.x_rel, 1000.0 * s.v_rel, z_hat)
        return Command(i)


class ExactInverse:
    """The oracle inverse: the current [A] the damper needs now, from the plant's true state, with no driver lag
    (the ``*-exact`` rows; it never delivers net power, DOMAIN.md section 4).
    """

    name = "exact"
    uses_truth = True

    def __init__(self, damper: BoucWenParams):
        self.p = damper

    def command(self, f_desired: float, s, z_hat: float) -> Command:
        # the current the damper needs now, from the true state (an oracle), with no driver lag
        """The current for ``f_desired`` [N] at the true state of sample ``s``, reaching the fluid at once."""
        i = current_for_force(self.p, f_desired, 1000.0 * (s.zs - s.z0), 1000.0 * (s.vs - s.v0), s.hyst_z)
        return Command(i, direct=True)


class AnfisInverse:
    """A trained ANFIS model (float) as the inverse: inputs x, v, v(k-1) (or z), f, f(k-1).

    The model file is ``model`` (default: the shipped ``mrseat/data/anfis_paper.npz``, the
    model the firmware tables are compiled from).
    """

    name = "anfis"
    uses_truth = False

    def __init__(self, damper: BoucWenParams, model=None):
        self.p = damper
        if model is None:
            model = resources.files("mrseat") / "data" / "anfis_paper.npz"
        self.m = load(model) if not hasattr(model, "predict") else model
        self.third_is_z = self.m.input_names[2].startswith("z")
        self._prev = None

    def command(self, f_desired: float, s, z_hat: float) -> Command:
        """The current [A] the paper's network gives for ``f_desired`` [N] at sample ``s`` (with v and f of the
        previous period as its inputs).
        """
        if self._prev is None:
            self._prev = (s.v_rel, f_desired)
        v_prev, f_prev = self._prev
        third = z_hat if self.third_is_z else v_prev
        i = float(self.m.predict(np.array([[s.x_rel, s.v_rel, third, f_desired, f_prev]]))[0])
        self._prev = (s.v_rel, f_desired)
        return Command(i)


INVERSES = {"analytic": AnalyticInverse, "exact": ExactInverse, "anfis": AnfisInverse, "anfis-loop": LoopInverse}
