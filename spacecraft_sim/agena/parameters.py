"""Parameter sets of the gravity-gradient Agena (seed 002, first paper, Tables 1-3), SI inside.

Each table is written below in the paper's own units, as text, and converted **once** by
:func:`spacecraft_sim.units.to_si` when :func:`table1_agena_a`, :func:`table2_typical` or
:func:`table3_agena_b` builds the :class:`Craft`.  Readings the tables leave open, and what is
taken here (all stated again in ``docs/agena_equations.md``):

* ``ft-lb-sec^2`` is slug ft^2; ``ft-lb/oersted`` is a magnetic moment (in vacuum 1 Oe <-> 1 G,
  so ``0.0004 ft-lb/Oe = 5.42 A m^2``, which is the paper's ``5423 UPC``); ``ft^3`` area moments.
* Products of inertia (Table 3) are ``I_xy = integral(x y dm)``; the tensor carries ``-I_xy``.
* The spring constant K is not given: 0 (Eq. 14 is written "for zero spring constant").
* The torque generator command tau is Eq. 13, ``tau = -omega_0 h sin(beta)``, where a table
  does not list it (Tables 1-2); Table 3 lists tau ("torque generator and drift"), read by default as
  an offset on the Eq. 13 command (:func:`table3_agena_b`).
* Table 2's pitch solar series prints "-2 sin 2w0t - 6 s 2w0t": two terms at 2 w0 t.  Both are
  kept as printed (their sum, -8e-5 ft-lb, multiplies sin 2 w0 t).
* Table 1 gives no moments, area moments or solar torque: they are zero in that set.
* Orbits: the eccentricity 0.005 of the Table 2 runs; Tables 1 and 3 give omega_0 = 0.0011 rad/s,
  hence the semi-major axis ``(mu / omega_0^2)^(1/3)``, with e = 0 (not stated).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from ..constants import MU_EARTH, R_EARTH
from ..units import to_si

Array = NDArray[np.float64]

NAUTICAL_MILE = 1852.0
"""m (international nautical mile)."""


@dataclass(frozen=True)
class CMG:
    """One control moment gyro of a roll-skewed vee (seed 002, Eqs. 10-13 and Fig. 1).

    ``side = +1`` is CMG_1 of Fig. 1 (output axis -X, spin axis above the horizontal plane,
    ``H = h (0, -cos phi, -sin phi)``); ``side = -1`` is CMG_2 (output axis +X, spin axis below,
    ``H = h (0, -cos phi, +sin phi)``), with ``phi = beta - sigma`` (Eq. 11).
    ``tau`` is the torque-generator command (N m); None means Eq. 13 for the orbit it flies.
    """

    h: float
    beta: float
    damping: float
    side: int
    spring: float = 0.0
    tau: float | None = None

    def __post_init__(self) -> None:
        if self.side not in (1, -1):
            raise ValueError(f"side must be +1 or -1, got {self.side}")
        if not (self.h > 0.0 and self.damping > 0.0 and self.spring >= 0.0):
            raise ValueError("a CMG needs h > 0, D > 0 and K >= 0")


@dataclass(frozen=True)
class OrbitSpec:
    """Keplerian orbit of the craft (SI, rad).  ``t = 0`` is at true anomaly ``nu0``; the paper's
    time origin for its Fourier series is the ascending node, at argument of latitude 0, so the
    solar series takes ``t`` from ``t_node`` (s, the ascending-node time)."""

    a: float
    e: float
    inclination: float
    raan: float = 0.0
    argp: float = 0.0
    nu0: float = 0.0
    t_node: float = 0.0
    epoch: str = "2026-03-20T00:00:00Z"

    @property
    def mean_motion(self) -> float:
        """``omega_0 = 2 pi / period = sqrt(mu / a^3)``, rad/s."""
        return math.sqrt(MU_EARTH / self.a**3)

    @property
    def period(self) -> float:
        return 2.0 * math.pi / self.mean_motion


@dataclass(frozen=True)
class SolarSeries:
    """Open-loop solar torque, body axes (seed 002, Tables 2-3): per axis
    ``M = c0 + sum_n (cos_n cos(n w0 t) + sin_n sin(n w0 t))``, N m, ``t`` from the ascending node.
    ``cos``/``sin`` have shape (3, N): row = axis, column n-1 = harmonic n."""

    c0: Array = field(default_factory=lambda: np.zeros(3))
    cos: Array = field(default_factory=lambda: np.zeros((3, 3)))
    sin: Array = field(default_factory=lambda: np.zeros((3, 3)))


@dataclass(frozen=True)
class Craft:
    """Everything the plant and the environment need about one Agena configuration (SI)."""

    name: str
    inertia: Array
    cmgs: tuple[CMG, ...]
    orbit: OrbitSpec
    magnetic_moment: Array = field(default_factory=lambda: np.zeros(3))
    area_moment: Array = field(default_factory=lambda: np.zeros(3))
    drag_coefficient: float = 2.0
    solar: SolarSeries = field(default_factory=SolarSeries)

    def with_(self, **changes: object) -> Craft:
        """A copy with some fields changed (``dataclasses.replace``)."""
        return replace(self, **changes)  # type: ignore[arg-type]


# --- conversions of the paper's text ------------------------------------------------------------


def _inertia(principal: tuple[str, str, str], products: tuple[str, str, str] = ("0 slug*ft**2",) * 3) -> Array:
    ix, iy, iz = (float(to_si(v, "kg*m**2")) for v in principal)
    ixy, ixz, iyz = (float(to_si(v, "kg*m**2")) for v in products)
    return np.array([[ix, -ixy, -ixz], [-ixy, iy, -iyz], [-ixz, -iyz, iz]])


def _vector(texts: tuple[str, str, str], unit: str) -> Array:
    return np.array([float(to_si(v, unit)) for v in texts])


def _moment(text: str) -> float:
    # the paper's ft-lb/oersted: oersted read as gauss (vacuum), which units.py maps to 1e-4 T
    return float(to_si(text.replace("oersted", "gauss"), "A*m**2"))


def _series(terms: dict[int, list[tuple[str, int, float]]], scale: str) -> SolarSeries:
    """``terms[axis] = [(kind, n, coefficient)]`` in units of ``scale``; kind "c", "s" or "0"."""
    unit = float(to_si(scale, "N*m"))
    n_max = max((n for rows in terms.values() for _, n, _ in rows), default=1)
    c0, cc, ss = np.zeros(3), np.zeros((3, n_max)), np.zeros((3, n_max))
    for axis, rows in terms.items():
        for kind, n, value in rows:
            if kind == "0":
                c0[axis] += value * unit
            elif kind == "c":
                cc[axis, n - 1] += value * unit
            else:
                ss[axis, n - 1] += value * unit
    return SolarSeries(c0, cc, ss)


def _semi_major_from_rate(omega0_text: str) -> float:
    w0 = float(to_si(omega0_text, "rad/s"))
    return (MU_EARTH / w0**2) ** (1.0 / 3.0)


# --- Table 1: Agena flight test vehicle A ---------------------------------------------------------


def table1_agena_a() -> Craft:
    """Table 1 (Agena A): I = 6000, 6000, 600 ft-lb-sec^2; H = 3.32, D = 2.21 ft-lb-sec;
    beta = 20 deg; omega_0 = 0.0011 rad/s; i = 75 deg (a vee pair)."""
    h = float(to_si("3.32 ft-lb-sec", "N*m*s"))
    d = float(to_si("2.21 ft-lb-sec", "N*m*s"))
    beta = float(to_si("20 deg", "rad"))
    orbit = OrbitSpec(a=_semi_major_from_rate("0.0011 rad/s"), e=0.0, inclination=float(to_si("75 deg", "rad")))
    return Craft(
        name="table1_agena_a",
        inertia=_inertia(("6000 ft-lb-sec^2", "6000 ft-lb-sec^2", "600 ft-lb-sec^2")),
        cmgs=(CMG(h, beta, d, +1), CMG(h, beta, d, -1)),
        orbit=orbit,
    )


# --- Table 2: typical satellite for the compensation study ----------------------------------------

TABLE2_SOLAR = {  # x 1e-5 ft-lb, as printed (t from the ascending node)
    0: [("0", 0, 1.2), ("c", 1, -15.0), ("c", 2, -3.0), ("c", 3, -0.5), ("s", 1, -5.0), ("s", 2, 1.0)],
    1: [("0", 0, -2.0), ("c", 1, -1.5), ("c", 2, -10.0), ("c", 3, 0.8), ("s", 1, 12.0), ("s", 2, -2.0),
        ("s", 2, -6.0)],
    2: [("0", 0, 0.8), ("c", 1, 3.0), ("c", 3, -0.2), ("s", 1, -3.0), ("s", 2, 0.5)],
}


def table2_typical(altitude_nmi: float = 300.0, eccentricity: float = 0.005) -> Craft:
    """Table 2: I = 7300, 8300, 1400 ft-lb-sec^2; h = 3.32 ft-lb-sec; D = 1.8 ft-lb-sec;
    beta = 30 deg; m = 0.0004 ft-lb/oersted per axis; i = 90 deg; a = 1000, 60, 600 ft^3; the
    solar series; e = 0.005 at 300 or 500 nautical miles (mean altitude: a = R_E + altitude)."""
    h = float(to_si("3.32 ft-lb-sec", "N*m*s"))
    d = float(to_si("1.8 ft-lb-sec", "N*m*s"))
    beta = float(to_si("30 deg", "rad"))
    orbit = OrbitSpec(
        a=R_EARTH + altitude_nmi * NAUTICAL_MILE, e=eccentricity, inclination=float(to_si("90 deg", "rad"))
    )
    m = _moment("0.0004 ft-lb/oersted")
    return Craft(
        name=f"table2_typical_{altitude_nmi:g}nmi",
        inertia=_inertia(("7300 ft-lb-sec^2", "8300 ft-lb-sec^2", "1400 ft-lb-sec^2")),
        cmgs=(CMG(h, beta, d, +1), CMG(h, beta, d, -1)),
        orbit=orbit,
        magnetic_moment=np.array([m, m, m]),
        area_moment=_vector(("1000 ft^3", "60 ft^3", "600 ft^3"), "m**3"),
        solar=_series(TABLE2_SOLAR, "1e-5 ft-lb"),
    )


# --- Table 3: Agena flight vehicle B, four CMGs ---------------------------------------------------

TABLE3_SOLAR = {0: [("0", 0, 6.8), ("c", 1, -27.0), ("c", 2, -1.3), ("s", 1, -16.1), ("s", 2, -0.3)]}


def table3_agena_b(tau_reading: str = "offset") -> Craft:
    """Table 3 (Agena B): I = 7900, 8200, 1000; I_xy, I_xz, I_yz = 100, 200, 260 ft-lb-sec^2;
    h = 3.32 ft-lb-sec (x4, redundant vee pairs); beta_12 = 22 deg, beta_34 = 38 deg;
    D = 1.3, 2.0, 1.7, 1.9 ft-lb-sec; tau = 4.0, -3.9, -6.8, -6.6 x 1e-4 ft-lb;
    omega_0 = 0.0011 rad/s; i = 75 deg; a = 950, -500, 0 ft^3; m = 5.1, 0.9, 5.2 x 1e-4 ft-lb/Oe;
    M_sx series, M_sy = M_sz = 0.

    ``tau_reading``: the table's tau ("torque generator and drift") read as an ``"offset"`` added to
    the Eq. (13) command ``-omega_0 h sin beta`` (default: the craft then settles, undisturbed, to a
    steady state with the gimbals 10-18 deg off null), or as the ``"total"`` gimbal torque (then the
    undisturbed craft keeps a +-4 deg pitch oscillation with the gimbals near 12-32 deg)."""
    if tau_reading not in ("offset", "total"):
        raise ValueError("tau_reading must be 'offset' or 'total'")
    h = float(to_si("3.32 ft-lb-sec", "N*m*s"))
    betas = [float(to_si(b, "rad")) for b in ("22 deg", "22 deg", "38 deg", "38 deg")]
    dampings = [float(to_si(f"{v} ft-lb-sec", "N*m*s")) for v in (1.3, 2.0, 1.7, 1.9)]
    taus = [float(to_si(f"{v}e-4 ft-lb", "N*m")) for v in (4.0, -3.9, -6.8, -6.6)]
    sides = (+1, -1, +1, -1)
    orbit = OrbitSpec(a=_semi_major_from_rate("0.0011 rad/s"), e=0.0, inclination=float(to_si("75 deg", "rad")))
    if tau_reading == "offset":
        taus = [t - orbit.mean_motion * h * math.sin(b) for t, b in zip(taus, betas, strict=True)]
    cmgs = tuple(CMG(h, b, d, s, tau=t) for b, d, s, t in zip(betas, dampings, sides, taus, strict=True))
    return Craft(
        name="table3_agena_b",
        inertia=_inertia(
            ("7900 ft-lb-sec^2", "8200 ft-lb-sec^2", "1000 ft-lb-sec^2"),
            ("100 ft-lb-sec^2", "200 ft-lb-sec^2", "260 ft-lb-sec^2"),
        ),
        cmgs=cmgs,
        orbit=orbit,
        magnetic_moment=np.array([_moment(f"{v}e-4 ft-lb/oersted") for v in (5.1, 0.9, 5.2)]),
        area_moment=_vector(("950 ft^3", "-500 ft^3", "0 ft^3"), "m**3"),
        solar=_series(TABLE3_SOLAR, "1e-5 ft-lb"),
    )
