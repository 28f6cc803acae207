"""2-DOF human-seat model (paper Sect. 4.1, Eq. 14, Table 4).

    m1 z1'' + k1 (z1 - zs) + c1 (z1' - zs') = 0
    ms zs'' - k1 (z1 - zs) - c1 (z1' - zs') + ks (zs - z0) + F_MR = 0

State ``X = [z1, zs, z1', zs']`` [m, m, m/s, m/s]; inputs the base (cab floor)
displacement z0 [m] and the suspension force F_MR [N] (damper force plus any
end-stop force, positive when it opposes a positive relative velocity
zs' - z0'). Eq. (15)'s 6-state vector with z2 is a leftover of another model
(DOMAIN.md section 1); this is the 4-state model of Eq. (14).

Operator-mass presets (55, 80, 98 kg: ISO 5007's light and heavy test persons
and Table 4) scale m1 and, with it, k1 and c1, so that the body mode keeps its
frequency and damping ratio -- an assumption, since the paper gives only 80 kg.

:meth:`SeatParams.discretize` gives the exact discrete model for a step h with
the force held constant (zero-order hold) and the base displacement linear
over the step (first-order hold), via the matrix exponential of the augmented
system, computed in plain Python floats (:func:`expm_exact`) so that the result
does not depend on the CPU's BLAS kernels.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from . import presets
from .errors import InputError

SEAT_FORMAT = "mrseat-seat/1"
OPERATOR_MASSES = (55.0, 80.0, 98.0)


def expm_exact(M) -> list:
    """Matrix exponential in plain Python floats: scaling and squaring with a Taylor series.

    Used instead of scipy.linalg.expm so that the discretisation -- and every
    simulation -- is the same to the last bit on any CPU: BLAS kernels chosen
    by CPU features (as in an emulated guest) change expm's last bits. The
    matrix is scaled by 2^-s until its 1-norm is below 1/2, the Taylor series
    summed to 20 terms (truncation < 1e-25 relative), then squared s times.
    """
    A = [[float(v) for v in row] for row in np.asarray(M, dtype=float)]
    n = len(A)
    norm = max(sum(abs(A[i][j]) for i in range(n)) for j in range(n))
    s = 0
    while norm > 0.5:
        norm /= 2.0
        s += 1
    f = 2.0**-s
    A = [[v * f for v in row] for row in A]

    def mul(X, Y):
        return [[sum(X[i][k] * Y[k][j] for k in range(n)) for j in range(n)] for i in range(n)]

    E = [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
    T = [row[:] for row in E]
    for k in range(1, 21):
        T = [[v / k for v in row] for row in mul(T, A)]
        E = [[E[i][j] + T[i][j] for j in range(n)] for i in range(n)]
    for _ in range(s):
        E = mul(E, E)
    return E


@dataclass(frozen=True)
class SeatParams:
    """Human-seat parameters (SI units).

    Attributes
    ----------
    m1 : float
        operator body mass [kg]
    ms : float
        seat mass [kg]
    c1 : float
        body damping [N s/m]
    k1 : float
        body stiffness [N/m]
    ks : float
        suspension spring stiffness [N/m]
    end_stops : bool
        whether the bump stops act
    travel_limit : float
        free travel each side of mid position [m]
    stop_stiffness : float
        bump-stop stiffness beyond the limit [N/m]
    name : str
    """

    m1: float = 80.0
    ms: float = 10.0
    c1: float = 550.0
    k1: float = 105000.0
    ks: float = 12350.0
    end_stops: bool = False
    travel_limit: float = 0.05
    stop_stiffness: float = 2.0e5
    name: str = "table4"

    def __post_init__(self):
        for f in ("m1", "ms", "k1", "ks"):
            if getattr(self, f) <= 0:
                raise InputError(f"seat parameter {f} must be positive, got {getattr(self, f)}")
        if self.c1 < 0:
            raise InputError("seat parameter c1 must be >= 0")
        if self.travel_limit <= 0 or self.stop_stiffness < 0:
            raise InputError("end-stop travel_limit must be > 0 and stiffness >= 0")

    @classmethod
    def preset(cls, name_or_path: str | Path = "table4") -> "SeatParams":
        """A shipped seat preset (``table4``) or a preset file."""
        data = presets.load("seat", name_or_path, SEAT_FORMAT)
        origin = str(name_or_path)
        p = data.get("parameters", {})
        es = data.get("end_stops", {})
        v = lambda k: float(presets.value(p, k, origin))  # noqa: E731
        return cls(
            m1=v("m1"), ms=v("ms"), c1=v("c1"), k1=v("k1"), ks=v("ks"),
            end_stops=bool(es.get("enabled", False)),
            travel_limit=float(presets.value(es, "travel_limit", origin)) if "travel_limit" in es else 0.05,
            stop_stiffness=float(presets.value(es, "stiffness", origin)) if "stiffness" in es else 2.0e5,
            name=str(data.get("name", origin)),
        )

    def with_operator_mass(self, m1: float) -> "SeatParams":
        """Operator of mass ``m1`` [kg]; k1 and c1 scale with it (same body mode)."""
        if m1 <= 0:
            raise InputError(f"operator mass must be positive, got {m1}")
        r = m1 / self.m1
        return replace(self, m1=m1, k1=self.k1 * r, c1=self.c1 * r, name=f"{self.name}-{m1:g}kg")

    def with_(self, **changes) -> "SeatParams":
        """A copy with some fields changed."""
        return replace(self, **changes)

    # -- linear model ------------------------------------------------------------
    def state_space(self):
        """Continuous ``(A, B)`` with X = [z1, zs, z1', zs'], U = [z0, F_MR]."""
        m1, ms, c1, k1, ks = self.m1, self.ms, self.c1, self.k1, self.ks
        A = np.array([
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [-k1 / m1, k1 / m1, -c1 / m1, c1 / m1],
            [k1 / ms, -(k1 + ks) / ms, c1 / ms, -c1 / ms],
        ])
        B = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [ks / ms, -1.0 / ms]])
        return A, B

    def discretize(self, h: float):
        """Exact discrete model over a step ``h`` [s].

        Returns ``(Phi, G_z0, G_v0, G_F)``: X[k+1] = Phi X[k] + G_z0 z0[k]
        + G_v0 v0 + G_F F, for a base displacement z0[k] + v0 t over the step
        and a force F held over the step.
        """
        A, B = self.state_space()
        M = np.zeros((7, 7))
        M[:4, :4] = A
        M[:4, 4] = B[:, 0]  # z0 enters like a state that moves at v0
        M[:4, 6] = B[:, 1]
        M[4, 5] = 1.0  # z0' = v0
        E = np.array(expm_exact(M * h))
        return E[:4, :4], E[:4, 4], E[:4, 5], E[:4, 6]

    def natural_frequencies(self, extra_stiffness: float = 0.0) -> tuple[float, float]:
        """Undamped natural frequencies [Hz] of the two modes.

        ``extra_stiffness`` [N/m] is added in parallel with ks (for example the
        damper's accumulator stiffness k0).
        """
        K = np.array([[self.k1, -self.k1], [-self.k1, self.k1 + self.ks + extra_stiffness]])
        M = np.diag([self.m1, self.ms])
        w2 = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
        return tuple(float(math.sqrt(x) / (2 * math.pi)) for x in w2)
