"""The seat and the seated person as one lumped model (paper Sect. 4.1, Eq. 14, Table 4; DOMAIN.md section 10).

The paper's 2-DOF model (Table 4) is the simplest case::

    m1 z1'' + k1 (z1 - zs) + c1 (z1' - zs') = 0
    ms zs'' - k1 (z1 - zs) - c1 (z1' - zs') + ks (zs - z0) + F_MR = 0

A seat as a supplier builds it adds, each optional (0 leaves it out, and the Table 4 preset has none):

- a **cushion** (foam) of stiffness ``kc`` and damping ``cc`` between the suspended frame and the seat
  surface, where the person sits and where ISO 10326-1 puts the accelerometer pad: a third node, the surface,
  of mass ``m0 + cushion_mass`` (the person's part that moves with the seat, and the foam's top);
- the person's **part that moves with the seat** ``m0`` [kg] (the thighs and pelvis: Fairley and Griffin's
  model, :mod:`mrseat.models.person`); without a cushion it rides on the frame;
- **guide and linkage friction** of ``friction`` [N] between the frame and the floor, besides the damper: a
  Dahl model, dw/dx = (1 - w sgn(x')) / ``friction_slip``, F = friction w (a friction force that builds up
  over the pre-sliding displacement ``friction_slip`` [m] and then slides; rate-independent, integrated
  exactly like the damper's hysteresis);
- **progressive bump stops**: beyond ``travel_limit`` the stop pushes back with
  ``stop_stiffness d (1 + stop_progression d)`` [N] for a penetration d [m] (rubber stiffening as it is
  compressed; ``stop_progression`` 0: linear, the Table 4 preset's);
- a **weight adjustment** (``mass_range`` [kg]): the spring's preload is set so that the seat rides at
  mid-stroke with any operator in the range; the dynamics are about that position, so the preload does not
  appear, and the ride frequency changes with the operator, not the static position. An operator outside
  the range is refused.

Nodes and state: node 0 the person's body mass m1, node 1 the suspended frame ms, node 2 the seat surface
(only with a cushion); ``X = [z_0 .. z_(n-1), z_0' .. z_(n-1)']`` [m, m/s], so the Table 4 model's state is
``[z1, zs, z1', zs']`` as in Eq. (14). Inputs: the base (cab floor) displacement z0 [m] (and its velocity, for
elements to the base that damp) and the suspension force F [N] on the frame (damper, friction and end stop;
positive when it opposes a positive relative velocity zs' - z0'). Eq. (15)'s 6-state vector with z2 is a
leftover of another model (DOMAIN.md section 1).

Operator masses: :meth:`SeatParams.with_operator_mass` scales the person's masses, stiffness and damping
together (the body mode keeps its frequency and damping ratio), the assumption the paper's single 80 kg
leaves open; :attr:`SeatParams.operator_mass` is the operator's body mass (Table 4: m1 itself).

:meth:`SeatParams.discretize` gives the exact discrete model for a step h with the force held constant
(zero-order hold) and the base displacement linear over the step (first-order hold), via the matrix
exponential of the augmented system, computed in plain Python floats (:func:`expm_exact`) so that the result
does not depend on the CPU's BLAS kernels.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np

from .. import presets
from ..errors import InputError

SEAT_FORMAT = "mrseat-seat/1"
SEAT_FORMATS = ("mrseat-seat/1", "mrseat-seat/2")
OPERATOR_MASSES = (55.0, 80.0, 98.0)
BODY, FRAME, SURFACE = 0, 1, 2  # the nodes (SURFACE only with a cushion; else the surface is the frame)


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
class Lumped:
    """The seat and person as nodes and linear elements (what :meth:`SeatParams.lumped` builds).

    Attributes
    ----------
    masses : tuple of float
        node masses [kg]: body, frame, (surface)
    elements : tuple of (int, int, float, float)
        ``(i, j, k [N/m], c [N s/m])`` between nodes i and j, j = -1 the base (floor); the force on i is
        -(k (z_i - z_j) + c (z_i' - z_j')) and on j its opposite
    frame : int
        the node the suspension force acts on
    surface : int
        the node under the person (the seat surface: the frame itself without a cushion)
    """

    masses: tuple
    elements: tuple
    frame: int = FRAME
    surface: int = FRAME

    @property
    def n(self) -> int:
        """Number of nodes (the state has twice as many entries)."""
        return len(self.masses)


@dataclass(frozen=True)
class SeatParams:
    """The seat and the seated person (SI units); the defaults are the paper's Table 4 (module docstring).

    Attributes
    ----------
    m1 : float
        the person's mass on the body spring [kg] (Table 4: the whole operator)
    ms : float
        suspended frame mass [kg]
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
        bump-stop stiffness at contact [N/m]
    name : str
        preset name, for reports
    m0 : float
        the person's mass that moves with the seat surface [kg] (0: none)
    kc : float
        cushion stiffness [N/m] (0: no cushion, the person sits on the frame)
    cc : float
        cushion damping [N s/m]
    cushion_mass : float
        moving mass of the cushion's top [kg] (with a cushion)
    friction : float
        guide and linkage friction [N] (0: none)
    friction_slip : float
        pre-sliding displacement of the friction [m]
    stop_progression : float
        bump-stop progression [1/m]: force k d (1 + p d) at penetration d
    operator_mass : float
        the operator's body mass [kg] (0: m1, the Table 4 reading)
    mass_range : tuple of float
        the weight adjustment's operator range [kg] (empty: any)
    person : str
        the person on the seat: ``own`` (the preset file's body, Table 4's), a person preset's name once one is
        put on it (:meth:`with_person`), empty for a seat as built that carries none yet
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
    m0: float = 0.0
    kc: float = 0.0
    cc: float = 0.0
    cushion_mass: float = 0.0
    friction: float = 0.0
    friction_slip: float = 0.5e-3
    stop_progression: float = 0.0
    operator_mass: float = 0.0
    mass_range: tuple = field(default=())
    person: str = "own"

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name in ("name", "end_stops", "mass_range", "person"):
                continue
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise InputError(f"seat parameter {f.name} must be a finite number, got {v!r}")
        for f in ("m1", "ms", "k1", "ks"):
            if getattr(self, f) <= 0:
                raise InputError(f"seat parameter {f} must be positive, got {getattr(self, f)}")
        for f in ("c1", "m0", "kc", "cc", "cushion_mass", "friction", "stop_progression", "operator_mass"):
            if getattr(self, f) < 0:
                raise InputError(f"seat parameter {f} must be >= 0, got {getattr(self, f)}")
        if self.travel_limit <= 0 or self.stop_stiffness < 0:
            raise InputError("end-stop travel_limit must be > 0 and stiffness >= 0")
        if self.friction > 0 and not self.friction_slip > 0:
            raise InputError("seat parameter friction_slip must be > 0 with friction")
        if self.kc > 0 and not self.m0 + self.cushion_mass > 0:
            raise InputError("a cushion needs a moving mass on it (m0 or cushion_mass > 0)")
        if self.cc > 0 and self.kc == 0:
            raise InputError("cushion damping cc needs a cushion stiffness kc > 0")
        if self.mass_range:
            lo, hi = self.mass_range
            if not 0 < lo < hi:
                raise InputError(f"the weight adjustment's range must be 0 < low < high kg, got {self.mass_range}")

    # -- presets ------------------------------------------------------------------
    @classmethod
    def preset(cls, name_or_path: str | Path = "table4") -> "SeatParams":
        """A shipped seat preset (``table4``, ...) or a preset file (formats :data:`SEAT_FORMATS`)."""
        data = presets.load("seat", name_or_path, SEAT_FORMATS)
        origin = str(name_or_path)
        if data["format"] == "mrseat-seat/1":
            return cls._from_v1(data, origin)
        return cls._from_v2(data, origin)

    @classmethod
    def _from_v1(cls, data: dict, origin: str) -> "SeatParams":
        p = data.get("parameters", {})
        es = data.get("end_stops", {})
        v = lambda k: presets.number(p, k, origin)  # noqa: E731
        return cls(
            m1=v("m1"), ms=v("ms"), c1=v("c1"), k1=v("k1"), ks=v("ks"),
            end_stops=bool(es.get("enabled", False)),
            travel_limit=presets.number(es, "travel_limit", origin) if "travel_limit" in es else 0.05,
            stop_stiffness=presets.number(es, "stiffness", origin) if "stiffness" in es else 2.0e5,
            name=str(data.get("name", origin)),
        )

    @classmethod
    def _from_v2(cls, data: dict, origin: str) -> "SeatParams":
        """A seat as built (``mrseat-seat/2``): suspension, stroke and stops, friction, cushion; no person (the
        scenario puts one on it, :mod:`mrseat.models.person`) -- until then a placeholder 80 kg Table 4 body."""
        sec = lambda k: data.get(k, {}) if isinstance(data.get(k, {}), dict) else {}  # noqa: E731
        susp, stroke, cush = sec("suspension"), sec("stroke"), sec("cushion")
        n = lambda s, k, d=None: presets.number(s, k, origin) if (k in s or d is None) else d  # noqa: E731
        total = n(stroke, "total")
        stops = sec("stops") or sec("end_stops")
        depth = n(stops, "depth", 0.0)
        if not 0 <= depth < 0.5 * total:
            raise presets.PresetError(f"{origin}: stops.depth must be in [0, half the stroke) m, got {depth:g}")
        mr = susp.get("mass_range")
        rng = ()
        if mr is not None:
            vals = mr.get("value") if isinstance(mr, dict) else mr
            if not (isinstance(vals, (list, tuple)) and len(vals) == 2):
                raise presets.PresetError(f"{origin}: suspension.mass_range must be [low, high] kg")
            rng = tuple(presets.finite(x, f"{origin}: suspension.mass_range") for x in vals)
        try:
            return cls(
                ms=n(data.get("frame", {}), "mass"),
                ks=n(susp, "spring_rate"),
                friction=n(susp, "friction", 0.0),
                friction_slip=n(susp, "friction_slip", 0.5e-3),
                travel_limit=0.5 * total - depth,
                end_stops=bool(stops.get("enabled", True)),
                stop_stiffness=n(stops, "stiffness", 2.0e5),
                stop_progression=n(stops, "progression", 0.0),
                kc=n(cush, "stiffness", 0.0), cc=n(cush, "damping", 0.0), cushion_mass=n(cush, "mass", 0.0),
                mass_range=rng,
                name=str(data.get("name", origin)),
                person="",
            )
        except InputError as exc:
            raise presets.PresetError(f"{origin}: {exc}") from None

    def to_dict(self) -> dict:
        """The preset-file form (inverse of :meth:`preset`): ``mrseat-seat/1`` for a seat that carries its own
        body (Table 4's reading), ``mrseat-seat/2`` for a seat as built (the person left out: the scenario puts
        one on it; the stroke written as twice the free travel, the stops' depth as 0)."""
        if self.person == "own":
            return {"format": "mrseat-seat/1", "name": self.name,
                    "parameters": {k: {"value": getattr(self, k), "unit": u} for k, u in
                                   (("m1", "kg"), ("ms", "kg"), ("c1", "N*s/m"), ("k1", "N/m"), ("ks", "N/m"))},
                    "end_stops": {"enabled": self.end_stops, "travel_limit": {"value": self.travel_limit, "unit": "m"},
                                  "stiffness": {"value": self.stop_stiffness, "unit": "N/m"}}}
        v = lambda x, u: {"value": x, "unit": u}  # noqa: E731
        susp = {"spring_rate": v(self.ks, "N/m"), "friction": v(self.friction, "N"),
                "friction_slip": v(self.friction_slip, "m")}
        if self.mass_range:
            susp["mass_range"] = v(list(self.mass_range), "kg")
        doc = {"format": "mrseat-seat/2", "name": self.name, "frame": {"mass": v(self.ms, "kg")},
               "suspension": susp, "stroke": {"total": v(2.0 * self.travel_limit, "m")},
               "stops": {"enabled": self.end_stops, "depth": v(0.0, "m"), "stiffness": v(self.stop_stiffness, "N/m"),
                         "progression": v(self.stop_progression, "1/m")}}
        if self.has_cushion:
            doc["cushion"] = {"stiffness": v(self.kc, "N/m"), "damping": v(self.cc, "N*s/m"),
                              "mass": v(self.cushion_mass, "kg")}
        return doc

    # -- operator ----------------------------------------------------------------
    @property
    def person_mass(self) -> float:
        """The operator's body mass [kg] (:attr:`operator_mass`, or m1 for the Table 4 reading)."""
        return self.operator_mass or self.m1

    def with_operator_mass(self, mass: float) -> "SeatParams":
        """Operator of body mass ``mass`` [kg]; the person's masses, stiffness and damping scale with it (same
        body mode). Refused outside the weight adjustment's range."""
        if not (isinstance(mass, (int, float)) and math.isfinite(mass) and mass > 0):
            raise InputError(f"operator mass must be positive, got {mass!r}")
        self.check_operator(mass)
        r = mass / self.person_mass
        if r == 1.0:
            return self
        return replace(self, m1=self.m1 * r, k1=self.k1 * r, c1=self.c1 * r, m0=self.m0 * r,
                       operator_mass=mass if self.operator_mass else 0.0, name=f"{self.name}-{mass:g}kg")

    def check_operator(self, mass: float) -> None:
        """Refuse an operator outside the weight adjustment's range (one line)."""
        if self.mass_range and not self.mass_range[0] <= mass <= self.mass_range[1]:
            lo, hi = self.mass_range
            raise InputError(f"seat {self.name}: its weight adjustment takes {lo:g}-{hi:g} kg, not a {mass:g} kg "
                             "operator")

    def with_person(self, m0: float, m1: float, k1: float, c1: float, operator_mass: float,
                    name: str = "person") -> "SeatParams":
        """This seat with a person of those masses [kg], stiffness [N/m] and damping [N s/m] on it (an operator of
        body mass ``operator_mass`` [kg], the model ``name``)."""
        return replace(self, m0=m0, m1=m1, k1=k1, c1=c1, operator_mass=operator_mass, person=name)

    def with_(self, **changes) -> "SeatParams":
        """A copy with some fields changed."""
        return replace(self, **changes)

    def suspended_mass(self, operator: float | None = None) -> float:
        """The mass the suspension carries [kg]: the frame, the cushion's top and the person's supported mass,
        for this operator or (``operator`` [kg]) another on the same seat."""
        person = self.m0 + self.m1
        if operator is not None:
            person *= operator / self.person_mass
        return self.ms + (self.cushion_mass if self.has_cushion else 0.0) + person

    def design(self) -> "SeatParams":
        """The 2-DOF view a law is designed on (paper Eq. 14): the person's body mass m1 on k1 and c1 above one
        seat mass, the frame with the cushion's top and the person's part moving with the seat (m0) lumped
        into it; the cushion taken as rigid. The Table 4 seat is its own design view."""
        if not self.has_cushion and not self.m0:
            return self
        ms = self.ms + self.m0 + (self.cushion_mass if self.has_cushion else 0.0)
        return replace(self, ms=ms, m0=0.0, kc=0.0, cc=0.0, cushion_mass=0.0)

    # -- linear model ------------------------------------------------------------
    @property
    def has_cushion(self) -> bool:
        """Whether a cushion separates the person from the frame."""
        return self.kc > 0

    def lumped(self) -> Lumped:
        """The nodes and linear elements (:class:`Lumped`); the Table 4 seat gives the paper's 2-DOF chain."""
        if self.has_cushion:
            masses = (self.m1, self.ms, self.m0 + self.cushion_mass)
            elements = ((BODY, SURFACE, self.k1, self.c1), (FRAME, -1, self.ks, 0.0),
                        (SURFACE, FRAME, self.kc, self.cc))
            return Lumped(masses, elements, FRAME, SURFACE)
        ms = self.ms + self.m0 if self.m0 else self.ms
        return Lumped((self.m1, ms), ((BODY, FRAME, self.k1, self.c1), (FRAME, -1, self.ks, 0.0)), FRAME, FRAME)

    def state_space(self):
        """Continuous ``(A, B)`` with X = [positions, velocities] of the nodes, U = [z0, F]; with a damped
        element to the base the base velocity enters too: then ``B`` has a third column for z0'."""
        lm = self.lumped()
        n = lm.n
        K = [[0.0] * n for _ in range(n)]
        C = [[0.0] * n for _ in range(n)]
        kb = [0.0] * n
        cb = [0.0] * n
        for i, j, k, c in lm.elements:
            K[i][i] += k
            C[i][i] += c
            if j < 0:
                kb[i] += k
                cb[i] += c
            else:
                K[i][j] -= k
                K[j][i] -= k
                K[j][j] += k
                C[i][j] -= c
                C[j][i] -= c
                C[j][j] += c
        A = np.zeros((2 * n, 2 * n))
        B = np.zeros((2 * n, 3 if any(cb) else 2))
        for i in range(n):
            A[i, n + i] = 1.0
            m = lm.masses[i]
            for j in range(n):
                A[n + i, j] = -K[i][j] / m
                A[n + i, n + j] = -C[i][j] / m
            B[n + i, 0] = kb[i] / m
            if B.shape[1] == 3:
                B[n + i, 2] = cb[i] / m
        B[n + lm.frame, 1] = -1.0 / lm.masses[lm.frame]
        return A, B

    def discretize(self, h: float):
        """Exact discrete model over a step ``h`` [s].

        Returns ``(Phi, G_z0, G_v0, G_F)``: X[k+1] = Phi X[k] + G_z0 z0[k]
        + G_v0 v0 + G_F F, for a base displacement z0[k] + v0 t over the step
        and a force F held over the step. Kept per seat and step (a study builds a plant per run).
        """
        return tuple(a.copy() for a in _discretize(self, float(h)))

    def _discretize(self, h: float):
        A, B = self.state_space()
        ns = A.shape[0]
        M = np.zeros((ns + 3, ns + 3))
        M[:ns, :ns] = A
        M[:ns, ns] = B[:, 0]  # z0 enters like a state that moves at v0
        if B.shape[1] == 3:
            M[:ns, ns + 1] = B[:, 2]
        M[:ns, ns + 2] = B[:, 1]
        M[ns, ns + 1] = 1.0  # z0' = v0
        E = np.array(expm_exact(M * h))
        return E[:ns, :ns], E[:ns, ns], E[:ns, ns + 1], E[:ns, ns + 2]

    def natural_frequencies(self, extra_stiffness: float = 0.0) -> tuple[float, ...]:
        """Undamped natural frequencies [Hz] of the modes, lowest first.

        ``extra_stiffness`` [N/m] is added in parallel with ks (for example the
        damper's accumulator stiffness k0).
        """
        A, _ = self.state_space()
        n = A.shape[0] // 2
        Kk = -A[n:, :n].copy()
        Kk[self.lumped().frame, self.lumped().frame] += extra_stiffness / self.lumped().masses[self.lumped().frame]
        w2 = np.sort(np.linalg.eigvals(Kk).real)
        return tuple(float(math.sqrt(max(x, 0.0)) / (2 * math.pi)) for x in w2)

    def ride_frequency(self, extra_stiffness: float = 0.0) -> float:
        """The seat's ride frequency with the person on it [Hz]: its lowest mode."""
        return self.natural_frequencies(extra_stiffness)[0]


@functools.lru_cache(maxsize=64)
def _discretize(seat: SeatParams, h: float):
    return seat._discretize(h)
