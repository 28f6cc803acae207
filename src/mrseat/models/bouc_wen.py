"""Bouc-Wen model of the MR damper (paper Sect. 2, Eq. 1, Table 2).

Read as DOMAIN.md section 1 says:

    F  = c0(I) xdot + k0 (x - x0) + alpha(I) z
    zdot = -gamma |xdot| z |z|^(n-1) - beta xdot |z|^n + A xdot

with x in **mm**, xdot in mm/s, F in **N**, z in mm, c0 and alpha quadratic in
the coil current I [A]. The hysteresis saturates at z_sat = (A/(beta+gamma))^(1/n)
(20.3 mm for Table 2), so with n = 1 the damper behaves like a current-controlled
Coulomb friction plus a small viscous part.

Notes
-----
*Integration of the hysteresis.* z depends on the path of x only (the equation is rate-independent), so it is
advanced over a displacement increment ``dx`` rather than over time:

    dz/dx = A - gamma sgn(dx) z |z|^(n-1) - beta |z|^n

For n = 1 this is linear in z on each side of z = 0, and :func:`hysteresis_step`
uses its **exact** exponential solution, splitting the increment where z
crosses zero. For other n it uses classical RK4 in x with sub-steps small enough
that each moves z by at most a few percent of z_sat. Either way there is no time
step limit from the stiffness (gamma = 2.72 /mm means z saturates within
0.4 mm of travel); the only assumption is that x moves monotonically within one
increment, which holds for the sub-steps the plant takes.

The coil current seen by the fluid can lag the commanded one: a first-order
driver with time constant ``tau`` [s] (0 reproduces the paper) is part of
:class:`BoucWenParams` and applied by the plant.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .. import presets
from ..errors import InputError

DAMPER_FORMAT = "mrseat-damper/1"


def command_unit(data: dict) -> str:
    """The command a damper preset's polynomials take: ``"A"`` (a coil current, every shipped preset) or
    ``"V"`` (identified against the driver's voltage: ``"command": "voltage"`` or ``current_max`` in V)."""
    d = data.get("driver", {})
    cmax = d.get("current_max") if isinstance(d, dict) else None
    volt = data.get("command") == "voltage" or (isinstance(cmax, dict) and cmax.get("unit") == "V")
    return "V" if volt else "A"


@dataclass(frozen=True)
class BoucWenParams:
    """Bouc-Wen parameters in the paper's units (mm, N, A).

    Attributes
    ----------
    c0_poly : tuple of float
        Viscous coefficient c0(I) = p0 + p1 I + p2 I^2 [N s/mm].
    alpha_poly : tuple of float
        Hysteresis force gain alpha(I) = p0 + p1 I + p2 I^2 [N/mm].
    k0 : float
        Accumulator stiffness [N/mm].
    x0 : float
        Equilibrium offset [mm].
    beta, gamma : float
        Hysteresis shape [1/mm^n].
    n : float
        Smoothness exponent [-].
    A : float
        Hysteresis scale [-].
    current_max : float
        Largest coil current the driver delivers [A].
    tau : float
        Current-driver time constant [s]; 0 means no lag.
    coil_resistance : float
        Coil resistance for the coil-power metric [ohm].
    name : str
        Preset name, for reports.
    """

    c0_poly: tuple[float, float, float]
    alpha_poly: tuple[float, float, float]
    k0: float
    x0: float
    beta: float
    gamma: float
    n: float
    A: float
    current_max: float = 1.5
    tau: float = 0.0
    coil_resistance: float = 5.0
    name: str = "custom"

    def __post_init__(self):
        values = {"c0_poly": self.c0_poly, "alpha_poly": self.alpha_poly, "k0": self.k0, "x0": self.x0,
                  "beta": self.beta, "gamma": self.gamma, "n": self.n, "A": self.A, "current_max": self.current_max,
                  "tau": self.tau, "coil_resistance": self.coil_resistance}
        for key, v in values.items():  # the preset files' check, whatever made the parameters
            for x in (v if isinstance(v, (tuple, list)) else (v,)):
                presets.finite(x, f"Bouc-Wen {key}")
        if len(self.c0_poly) != 3 or len(self.alpha_poly) != 3:
            raise InputError("Bouc-Wen c0_poly and alpha_poly are three coefficients each (p0 + p1 I + p2 I^2)")
        if not 0 < self.n <= 10:
            raise InputError(f"Bouc-Wen n must be in (0, 10], got {self.n}")
        if self.beta < 0:  # k0 may be negative: a fit leaves it free to say what a record says (identify.py)
            raise InputError(f"Bouc-Wen beta must be >= 0, got {self.beta:g}")
        if not 0 < self.current_max <= 100:
            raise InputError(f"current_max must be in (0, 100] A, got {self.current_max}")
        if not self.coil_resistance > 0:
            raise InputError(f"coil_resistance must be > 0 ohm, got {self.coil_resistance}")
        if self.tau > 1.0:
            raise InputError(f"driver time constant tau must be at most 1 s, got {self.tau}")
        for k in range(21):  # a viscous or hysteretic gain below 0 inside the current range makes the damper active
            i = self.current_max * k / 20
            if self.c0(i) < 0 or self.alpha(i) < 0:
                raise InputError(f"Bouc-Wen c0(I) and alpha(I) must be >= 0 on [0, current_max]; at {i:g} A "
                                 f"c0 = {self.c0(i):g} N s/mm, alpha = {self.alpha(i):g} N/mm")
        if self.beta + self.gamma <= 0 or self.A <= 0:
            raise InputError("Bouc-Wen needs beta + gamma > 0 and A > 0 for a bounded hysteresis")
        if self.current_max <= 0:
            raise InputError(f"current_max must be positive, got {self.current_max}")
        if self.tau < 0:
            raise InputError(f"driver time constant tau must be >= 0, got {self.tau}")

    # -- presets -------------------------------------------------------------
    @classmethod
    def preset(cls, name_or_path: str | Path = "table2", voltage_ok: bool = False) -> "BoucWenParams":
        """Load a damper preset file (shipped name such as ``table2``, or a path).

        A preset identified against the driver's voltage (:func:`command_unit` ``"V"``) is refused unless
        ``voltage_ok`` (scoring it on a record, ``mrseat identify evaluate``): the plant takes a current."""
        data = presets.load("damper", name_or_path, DAMPER_FORMAT)
        origin = str(name_or_path)
        if data.get("model") != "bouc-wen":
            raise presets.PresetError(f"{origin}: model {data.get('model')!r} is not 'bouc-wen'")
        p = data.get("parameters", {})
        d = data.get("driver", {})
        if command_unit(data) == "V" and not voltage_ok:
            raise presets.PresetError(f"{origin}: identified against the driver's voltage (V), not the coil current; "
                                      "the plant takes a current in A: fit a record of the current (--command-unit A)")
        v = lambda sec, k: presets.value(sec, k, origin)  # noqa: E731
        try:
            return cls(
                c0_poly=tuple(float(c) for c in v(p, "c0_poly")),
                alpha_poly=tuple(float(c) for c in v(p, "alpha_poly")),
                k0=float(v(p, "k0")),
                x0=float(v(p, "x0")),
                beta=float(v(p, "beta")),
                gamma=float(v(p, "gamma")),
                n=float(v(p, "n")),
                A=float(v(p, "A")),
                current_max=float(v(d, "current_max")),
                tau=float(presets.value(d, "tau", origin)) if "tau" in d else 0.0,
                coil_resistance=float(presets.value(d, "coil_resistance", origin)) if "coil_resistance" in d else 5.0,
                name=str(data.get("name", origin)),
            )
        except (TypeError, ValueError) as exc:
            raise presets.PresetError(f"{origin}: {exc}") from None

    def to_dict(self) -> dict:
        """The preset-file form of these parameters (inverse of :meth:`preset`)."""
        return {
            "format": DAMPER_FORMAT,
            "name": self.name,
            "model": "bouc-wen",
            "units": {"x": "mm", "v": "mm/s", "force": "N", "current": "A", "z": "mm"},
            "parameters": {
                "c0_poly": {"value": list(self.c0_poly), "unit": "N*s/mm"},
                "alpha_poly": {"value": list(self.alpha_poly), "unit": "N/mm"},
                "k0": {"value": self.k0, "unit": "N/mm"},
                "x0": {"value": self.x0, "unit": "mm"},
                "beta": {"value": self.beta, "unit": "1/mm^n"},
                "gamma": {"value": self.gamma, "unit": "1/mm^n"},
                "n": {"value": self.n, "unit": "1"},
                "A": {"value": self.A, "unit": "1"},
            },
            "driver": {
                "current_max": {"value": self.current_max, "unit": "A"},
                "tau": {"value": self.tau, "unit": "s"},
                "coil_resistance": {"value": self.coil_resistance, "unit": "ohm"},
            },
        }

    def with_(self, **changes) -> "BoucWenParams":
        """A copy with some fields changed (e.g. ``p.with_(tau=0.005)``)."""
        return replace(self, **changes)

    # -- current-dependent coefficients ---------------------------------------
    def c0(self, current: float) -> float:
        """Viscous coefficient at ``current`` [A] -> [N s/mm]."""
        p0, p1, p2 = self.c0_poly
        return p0 + current * (p1 + current * p2)

    def alpha(self, current: float) -> float:
        """Hysteresis gain at ``current`` [A] -> [N/mm]."""
        p0, p1, p2 = self.alpha_poly
        return p0 + current * (p1 + current * p2)

    @property
    def z_sat(self) -> float:
        """Saturated hysteresis state (A/(beta+gamma))^(1/n) [mm]."""
        return (self.A / (self.beta + self.gamma)) ** (1.0 / self.n)

    def force(self, x_mm: float, v_mm: float, z_mm: float, current: float) -> float:
        """Damper force [N] at displacement [mm], velocity [mm/s], hysteresis [mm], current [A]."""
        return self.c0(current) * v_mm + self.k0 * (x_mm - self.x0) + self.alpha(current) * z_mm


def hysteresis_step(p: BoucWenParams, z: float, dx: float) -> float:
    """Advance the hysteresis state ``z`` [mm] over a monotonic displacement ``dx`` [mm].

    Exact for n = 1 (piecewise exponential solution, split at z = 0); RK4 in x
    with adaptive sub-steps for other n. See the module docstring.
    """
    if dx == 0.0:
        return z
    if p.n == 1.0:
        return hysteresis_n1(p.A, p.beta, p.gamma, z, dx)
    return _hyst_rk4(p, z, dx)


def hysteresis_n1(A: float, beta: float, gamma: float, z: float, dx: float) -> float:
    """Exact n = 1 update of the hysteresis state ``z`` over a monotonic ``dx`` (any length unit, A and
    gamma, beta in its inverse); at most one zero crossing. Plain floats: the compiled loop and the
    identification's recursions run this same function (:mod:`mrseat.kernel`, :mod:`mrseat.models.damper_recursions`).

    On each side of z = 0, dz/dx = A - k z with k = gamma sgn(dx) + beta sgn(z),
    so z(u) = A/k + (z - A/k) e^(-k u). Moving against the sign of z, z reaches
    0 after u0 = ln(1 - k z / A) / k (k = gamma - beta > 0 there, times the
    direction) and then continues on the other branch, which leads away from 0
    and cannot cross again.
    """
    if dx == 0.0:
        return z
    s = 1.0 if dx > 0.0 else -1.0
    if z == 0.0 or (z > 0.0) == (s > 0.0):
        # moving with the sign of z (or from 0): no crossing possible
        k = (gamma + beta) * s
        z_eq = A / k
        return z_eq + (z - z_eq) * math.exp(-k * dx)
    # moving against z: branch k1 = (gamma - beta) s until z = 0
    k1 = (gamma - beta) * s
    if abs(k1) < 1e-12:
        u0 = -z / A
    else:
        arg = 1.0 - k1 * z / A  # > 1 for a real crossing
        if arg <= 0.0:  # beta > gamma and |z| beyond A/|k1|: no crossing, z runs away (an unstable fit)
            z_eq = A / k1
            return z_eq + (z - z_eq) * math.exp(-k1 * dx)
        u0 = math.log(arg) / k1
    if (dx - u0) * s <= 0.0:  # no crossing within dx
        if abs(k1) < 1e-12:
            return z + A * dx
        z_eq = A / k1
        return z_eq + (z - z_eq) * math.exp(-k1 * dx)
    rest = dx - u0
    k2 = (gamma + beta) * s
    z_eq = A / k2
    return z_eq * (1.0 - math.exp(-k2 * rest))


def _hyst_rk4(p: BoucWenParams, z: float, dx: float) -> float:
    return hysteresis_rk4(p.A, p.beta, p.gamma, p.n, p.z_sat, z, dx)


def hysteresis_rk4(A: float, beta: float, gamma: float, n: float, z_sat: float, z: float, dx: float) -> float:
    """The hysteresis state [mm] after a monotonic ``dx`` [mm] for any n: classical RK4 in x, sub-steps that
    move z by at most about 5 % of ``z_sat`` [mm] each (plain floats and arithmetic: the compiled loop runs
    this same function, :mod:`mrseat.kernel`)."""
    s = 1.0 if dx > 0 else -1.0
    scale = max(abs(z), z_sat)
    stiff = (gamma + beta) * scale ** (n - 1.0)
    m = max(1, int(math.ceil(abs(dx) * stiff / 0.05)))
    h = dx / m
    for _ in range(m):  # dz/dx = A - gamma s z |z|^(n-1) - beta |z|^n, written out four times (no helper:
        # the compiled loop compiles this function alone)
        za = z
        k1 = A - gamma * s * za * abs(za) ** (n - 1.0) - beta * abs(za) ** n
        za = z + 0.5 * h * k1
        k2 = A - gamma * s * za * abs(za) ** (n - 1.0) - beta * abs(za) ** n
        za = z + 0.5 * h * k2
        k3 = A - gamma * s * za * abs(za) ** (n - 1.0) - beta * abs(za) ** n
        za = z + h * k3
        k4 = A - gamma * s * za * abs(za) ** (n - 1.0) - beta * abs(za) ** n
        z += h * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0
    return z


def simulate_force(p: BoucWenParams, x_mm, v_mm, current, z0: float = 0.0, substeps: int = 1):
    """Force [N] and hysteresis [mm] along a sampled motion, open loop.

    Parameters
    ----------
    x_mm, v_mm : array_like
        Displacement [mm] and velocity [mm/s] samples.
    current : array_like or float
        Coil current at the fluid [A] (any driver lag already applied).
    z0 : float
        Initial hysteresis state [mm].
    substeps : int
        Linear sub-samples of x between samples for the hysteresis update
        (1 is exact for n = 1 when x is monotonic between samples).

    Returns
    -------
    force, z : ndarray
    """

    x = np.asarray(x_mm, dtype=float)
    v = np.asarray(v_mm, dtype=float)
    cur = np.broadcast_to(np.asarray(current, dtype=float), x.shape)
    zs = np.empty_like(x)
    z = z0
    zs[0] = z
    for k in range(1, len(x)):
        dx = (x[k] - x[k - 1]) / substeps
        for _ in range(substeps):
            z = hysteresis_step(p, z, dx)
        zs[k] = z
    c0 = p.c0_poly[0] + cur * (p.c0_poly[1] + cur * p.c0_poly[2])
    al = p.alpha_poly[0] + cur * (p.alpha_poly[1] + cur * p.alpha_poly[2])
    return c0 * v + p.k0 * (x - p.x0) + al * zs, zs


def peak_force_sine(p: BoucWenParams, freq_hz: float, amp_mm: float, current: float,
                    cycles: int = 4, fs: float = 20000.0) -> float:
    """Steady-state peak |force| [N] for x = amp sin(2 pi f t) at a constant current.

    The first ``cycles - 1`` cycles settle the hysteresis; the peak is taken
    over the last one.
    """

    t = np.arange(int(round(cycles * fs / freq_hz)) + 1) / fs
    w = 2 * math.pi * freq_hz
    x = amp_mm * np.sin(w * t)
    v = amp_mm * w * np.cos(w * t)
    f, _ = simulate_force(p, x, v, current)
    last = t >= (cycles - 1) / freq_hz
    return float(np.max(np.abs(f[last])))
