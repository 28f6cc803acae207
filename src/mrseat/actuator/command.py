"""What a controller asks of the plant for the next period: the coil current, or an ideal force, and what
the chain recorded on the way (:class:`Command`)."""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(slots=True)
class Command:
    """What a controller asks of the plant for the next period.

    Attributes
    ----------
    current : float
        commanded coil current [A]
    force : float or None
        if set, the force [N] to apply exactly (an ideal active
        actuator: the active bounds); the current is then recorded only
    demand : float
        the force law's demanded damper force [N] (nan if none)
    desired : float
        the force after the semi-active limiter [N] (nan if none)
    direct : bool
        the current reaches the fluid at once, without the driver's lag
        (the exact inverse's ideal driver)
    faults : int
        the firmware supervisor's active fault flags (``MRS_FAULT_*``, supervisor.h; 0 for a float law)
    clipped : int
        the inputs the controller got at their end of scale on the way to it (the frames codec's,
        :data:`mrseat.models.sensors.CLIP_BITS`; the sensors' own are in the reading)
    """

    current: float
    force: float | None = None
    demand: float = math.nan
    desired: float = math.nan
    direct: bool = False
    faults: int = 0
    clipped: int = 0
