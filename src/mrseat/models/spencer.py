"""The modified Bouc-Wen model of Spencer, Dyke, Sain and Carlson (1997), the second damper model of
the identification (``mrseat identify``), compared there with the paper's Bouc-Wen.

    F     = c1 ydot + k1 (x - x0)
    ydot  = (alpha z + c0 xdot + k0 (x - y)) / (c0 + c1)
    zdot  = -gamma |xdot - ydot| z |z|^(n-1) - beta (xdot - ydot) |z|^n + A (xdot - ydot)
    alpha = alpha_a + alpha_b u,  c0 = c0a + c0b u,  c1 = c1a + c1b u,  udot = -eta (u - v)

Spencer, B. F., Dyke, S. J., Sain, M. K., Carlson, J. D., "Phenomenological model for
magnetorheological dampers", J. Eng. Mech. 123(3), 230-238, 1997, doi:10.1061/(ASCE)0733-9399(1997)123:3(230).
Units here: x, y, z [mm], F [N], v the driver command [V], t [s]. The published values (their
Table 1, in cm) are the shipped preset ``spencer_1997.json`` (:data:`SPENCER_1997`), converted to mm; they
are the identification's start for the Dyke data set, which was recorded on the same damper. The plant
simulates the paper's Bouc-Wen only; a Spencer fit is reported and saved (``spencer.json``), scored on any
record by ``mrseat identify evaluate``, not simulated in the closed loop.

A preset file (``mrseat-spencer/1``) holds every parameter as ``{"value", "unit"}`` and the command it was
identified against (``"command": "voltage"`` or ``"current"``, V or A; files without the key are read from
the unit of ``alpha_b``). :func:`load` reads one by shipped name (``1997``) or path.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .. import presets
from .damper_recursions import spencer_force

NAMES = ("alpha_a", "alpha_b", "c0a", "c0b", "c1a", "c1b", "k0", "k1", "x0", "gamma", "beta", "A", "n", "eta")
UNITS = ("N/mm", "N/(mm V)", "N s/mm", "N s/(mm V)", "N s/mm", "N s/(mm V)", "N/mm", "N/mm", "mm", "1/mm^n",
         "1/mm^n", "1", "1", "1/s")
FORMAT = "mrseat-spencer/1"


@dataclass(frozen=True)
class SpencerParams:
    """Spencer et al. (1997) parameters in mm, N, s, V (see the module docstring for the equations)."""

    alpha_a: float
    alpha_b: float
    c0a: float
    c0b: float
    c1a: float
    c1b: float
    k0: float
    k1: float
    x0: float
    gamma: float
    beta: float
    A: float
    n: float
    eta: float

    def __post_init__(self):
        for k in NAMES:
            v = presets.finite(getattr(self, k), f"Spencer {k}")  # the preset files' check
            if k != "x0" and v < 0:  # stiffnesses, dampings and gains: what the identification's box allows
                raise presets.PresetError(f"Spencer {k} must be >= 0, got {v:g}")
        if not (self.n > 0 and self.eta > 0 and self.A > 0):
            raise presets.PresetError(f"Spencer n, eta and A must be > 0, got {self.n:g}, {self.eta:g}, {self.A:g}")

    def vector(self) -> np.ndarray:
        """The parameters as an array in the order of :data:`NAMES`."""
        return np.array([getattr(self, k) for k in NAMES], dtype=float)

    @classmethod
    def from_vector(cls, v) -> "SpencerParams":
        """Parameters from an array in the order of :data:`NAMES`."""
        return cls(*(float(x) for x in v))

    def to_dict(self, command_unit: str = "V") -> dict:
        """The preset-file form (inverse of :func:`load`); ``command_unit`` is the record's command, V (the
        driver's voltage, Spencer et al.'s) or A (a coil current), and names the per-command units."""
        if command_unit not in COMMAND:
            raise presets.PresetError(f"the command unit is V or A, got {command_unit!r}")
        units = [u.replace("V)", f"{command_unit})") for u in UNITS]
        return {"format": FORMAT, "model": "spencer-1997", "command": COMMAND[command_unit],
                "units": {"x": "mm", "v": "mm/s", "force": "N", "command": command_unit},
                "parameters": {k: {"value": val, "unit": u} for (k, val), u in zip(asdict(self).items(), units)}}


COMMAND = {"V": "voltage", "A": "current"}


def load(name_or_path: str | Path = "1997") -> tuple[SpencerParams, str]:
    """A Spencer preset (shipped ``spencer_<name>.json`` or a path) and its command unit, ``"V"`` or ``"A"``.

    Raises :class:`mrseat.presets.PresetError` (one line) on a missing, malformed or incomplete file."""
    data = presets.load("spencer", name_or_path, FORMAT)
    origin = str(name_or_path)
    if data.get("model") != "spencer-1997":
        raise presets.PresetError(f"{origin}: model {data.get('model')!r} is not 'spencer-1997'")
    par = data.get("parameters", {})
    try:
        p = SpencerParams(**{k: float(presets.value(par, k, origin)) for k in NAMES})
    except (TypeError, ValueError) as exc:
        raise presets.PresetError(f"{origin}: {exc}") from None
    cmd = data.get("command")
    if cmd is None:  # files written before the key: the per-command unit says it
        alpha_b = par.get("alpha_b", {})
        cmd = "current" if isinstance(alpha_b, dict) and str(alpha_b.get("unit", "")).endswith("A)") else "voltage"
    if cmd not in COMMAND.values():
        raise presets.PresetError(f"{origin}: command {cmd!r} is neither 'voltage' nor 'current'")
    return p, "V" if cmd == "voltage" else "A"


# Spencer et al. 1997, Table 1 (cm -> mm: N/cm / 10 = N/mm, N s/cm / 10, cm * 10, cm^-2 / 100)
SPENCER_1997, _ = load("1997")


def simulate(p: SpencerParams, x_mm, v_mm, cmd, fs: float, max_step: float = 0.5) -> np.ndarray:
    """Force [N] along a record: displacement [mm], velocity [mm/s], command [V] sampled at fs [Hz]."""

    x = np.ascontiguousarray(x_mm, dtype=float)
    v = np.ascontiguousarray(v_mm, dtype=float)
    u = np.ascontiguousarray(np.broadcast_to(np.asarray(cmd, dtype=float), x.shape))
    return spencer_force(x, v, u, 1.0 / fs, p.vector(), max_step)
