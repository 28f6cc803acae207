"""The controller interface that every float and firmware controller implements.

A controller is reset with a :class:`ControlContext` and then called once per
control period with the plant's :class:`~mrseat.models.plant.PlantOutput`; it returns
a :class:`Command` that the loop holds over the next period::

    ctrl.reset(ctx)
    cmd = ctrl.step(sensors)          # -> Command(current=..., force=None, ...)
    sensors = plant.step(cmd.current, ctx.dt, cmd.force)

Semi-active controllers are built as a chain (see :mod:`.chain`): a force law
gives the demanded damper force, the semi-active limiter makes it dissipative
and clips it to the damper's envelope, and an inverse model turns it into a
coil current.

Sign convention everywhere: a damper force F [N] is positive when it opposes a
positive relative velocity v_rel = zs' - z0' (it pushes the seat down), as in
paper Eq. (14). An "active force" u on the seat (up positive, as in the ADRC
and PID laws) is u = -F.
"""
from __future__ import annotations

import functools
from abc import ABC, abstractmethod
from dataclasses import dataclass

from ..actuator.command import Command  # noqa: F401 (the controllers' output, named here too)
from ..errors import UsageError
from ..models.bouc_wen import BoucWenParams
from ..models.plant import PlantOutput
from ..models.seat import SeatParams


@dataclass(frozen=True)
class ControlContext:
    """What a controller may know about its installation.

    Attributes
    ----------
    dt : float
        control period [s]
    damper : BoucWenParams
        the damper model the controller is designed with
    seat : SeatParams
        nominal seat parameters
    frames : bool
        sensors and commands pass through the HIL's CAN frame scaling
        (src/mrseat/data/mrseat.dbc), so an offline run matches the HIL bit for bit; the
        plausibility-only readings (FORCE frame) then come at the monitor rate
        (:data:`mrseat.can.frames.MONITOR_RATE`), not every period
    input_limits : dict or None
        the inputs' ends of scale less a step, where a reading is implausible (the firmware supervisor's range
        limits ``x_limit`` [m], ``v_max`` [m/s], ``a_max`` [m/s^2]; :meth:`mrseat.scenario.Scenario.context`:
        the frames' fields and the accelerometers' full scale); None: sensors without a range (ideal)
    """

    dt: float
    damper: BoucWenParams
    seat: SeatParams
    frames: bool = False
    input_limits: dict | None = None


class Controller(ABC):
    """A seat-damper controller: ``reset(ctx)`` then ``step(sensors) -> Command``.

    ``step`` takes a :class:`mrseat.models.plant.PlantOutput`; anything else is refused with
    :class:`mrseat.errors.UsageError` naming what it got (every subclass's ``step`` is checked)."""

    name: str = "controller"

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        inner = cls.__dict__.get("step")
        if inner is None or getattr(inner, "_checked", False) or getattr(inner, "__isabstractmethod__", False):
            return

        @functools.wraps(inner)
        def step(self, s, _inner=inner):
            if not isinstance(s, PlantOutput):
                raise UsageError(f"{type(self).__name__}.step takes the plant's output (mrseat.models.plant.PlantOutput), "
                                 f"got {type(s).__name__}")
            return _inner(self, s)

        step._checked = True
        cls.step = step

    @abstractmethod
    def reset(self, ctx: ControlContext) -> None:
        """Prepare for a run with control period ``ctx.dt``; clears all state."""

    @abstractmethod
    def step(self, s) -> Command:
        """One control period: sensor readings -> command held over the next period."""

    def describe(self) -> dict:
        """Parameters for the report (JSON-serialisable)."""
        return {}
