"""Two-body Keplerian orbit in eci, optionally with the J2 secular drift of the angles.

Elements are classical (Vallado, *Fundamentals of Astrodynamics and Applications*, 4th ed.,
Sect. 2.4): semi-major axis ``a`` (m), eccentricity ``e``, inclination ``i``, right ascension of
the ascending node ``raan``, argument of perigee ``argp`` and the true anomaly at the epoch ``nu0``
(rad).  For a circular orbit ``argp = 0`` and ``nu0`` is the argument of latitude at the epoch.

Only ellipses (``0 <= e < 1``) are supported; other values raise ``ValueError``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .constants import MU_EARTH, R_EARTH

Array = NDArray[np.float64]

J2_EARTH = 1.08262668e-3
"""Earth's unnormalised J2 (EGM-96, ``-sqrt(5) * C20bar``).  Defined here, not in constants.py."""


@dataclass(frozen=True)
class KeplerElements:
    """Classical elements, SI and radians; ``nu0`` is the true anomaly at the epoch (t = 0)."""

    a: float
    e: float
    i: float
    raan: float
    argp: float
    nu0: float


def circular(
    altitude: float, inclination: float, raan: float, argument_of_latitude: float = 0.0
) -> KeplerElements:
    """Circular orbit of radius ``R_EARTH + altitude`` (m); angles in rad."""
    return KeplerElements(R_EARTH + altitude, 0.0, inclination, raan, 0.0, argument_of_latitude)


def _check(el: KeplerElements) -> None:
    if not (el.a > 0.0 and 0.0 <= el.e < 1.0):
        raise ValueError(f"only elliptic orbits (a > 0, 0 <= e < 1) are supported, got a={el.a}, e={el.e}")


def period(el: KeplerElements, mu: float = MU_EARTH) -> float:
    """Keplerian period ``2 pi sqrt(a^3 / mu)``, s."""
    _check(el)
    return 2.0 * math.pi * math.sqrt(el.a**3 / mu)


def mean_motion(el: KeplerElements, mu: float = MU_EARTH) -> float:
    """``n = sqrt(mu / a^3)``, rad/s."""
    _check(el)
    return math.sqrt(mu / el.a**3)


def j2_secular_rates(
    el: KeplerElements, mu: float = MU_EARTH, j2: float = J2_EARTH, r_eq: float = R_EARTH
) -> tuple[float, float, float]:
    """First-order J2 secular rates ``(raan_dot, argp_dot, mean_anomaly_dot - n)``, rad/s.

    Vallado (4th ed.) Eq. 9-41: with ``p = a (1 - e^2)`` and ``k = n J2 (R/p)^2``,
    ``raan_dot = -3/2 k cos i``, ``argp_dot = 3/4 k (4 - 5 sin^2 i)``,
    ``M_dot - n = 3/4 k sqrt(1 - e^2) (2 - 3 sin^2 i)``.
    """
    n = mean_motion(el, mu)
    p = el.a * (1.0 - el.e**2)
    k = n * j2 * (r_eq / p) ** 2
    s2 = math.sin(el.i) ** 2
    raan_dot = -1.5 * k * math.cos(el.i)
    argp_dot = 0.75 * k * (4.0 - 5.0 * s2)
    m_dot = 0.75 * k * math.sqrt(1.0 - el.e**2) * (2.0 - 3.0 * s2)
    return raan_dot, argp_dot, m_dot


def _pq(raan: ArrayLike, i: ArrayLike, argp: ArrayLike) -> tuple[Array, Array]:
    """Perifocal unit vectors P (to perigee), Q in eci: columns 1, 2 of R3(-raan) R1(-i) R3(-argp)."""
    co, so = np.cos(raan), np.sin(raan)
    ci, si = np.cos(i), np.sin(i)
    cw, sw = np.cos(argp), np.sin(argp)
    p = np.stack(np.broadcast_arrays(co * cw - so * sw * ci, so * cw + co * sw * ci, sw * si), axis=-1)
    q = np.stack(np.broadcast_arrays(-co * sw - so * cw * ci, -so * sw + co * cw * ci, cw * si), axis=-1)
    return p, q


def elements_to_state(el: KeplerElements, mu: float = MU_EARTH) -> tuple[Array, Array]:
    """Position (m) and velocity (m/s) in eci at the epoch, from the elements (Vallado Alg. 10).

    ``p = a (1 - e^2)``, ``r_pqw = p / (1 + e cos nu) (cos nu, sin nu, 0)``,
    ``v_pqw = sqrt(mu / p) (-sin nu, e + cos nu, 0)``, rotated by ``R3(-raan) R1(-i) R3(-argp)``.
    """
    _check(el)
    p_semi = el.a * (1.0 - el.e**2)
    c, s = math.cos(el.nu0), math.sin(el.nu0)
    rad = p_semi / (1.0 + el.e * c)
    vs = math.sqrt(mu / p_semi)
    p, q = _pq(el.raan, el.i, el.argp)
    r = rad * (c * p + s * q)
    v = vs * (-s * p + (el.e + c) * q)
    return r, v


def true_to_mean_anomaly(nu: float, e: float) -> float:
    """Mean anomaly of the true anomaly ``nu`` on an ellipse (via the eccentric anomaly)."""
    big_e = 2.0 * math.atan2(math.sqrt(1.0 - e) * math.sin(0.5 * nu), math.sqrt(1.0 + e) * math.cos(0.5 * nu))
    return big_e - e * math.sin(big_e)


def solve_kepler(mean_anomaly: ArrayLike, e: float) -> Array:
    """Eccentric anomaly ``E`` with ``E - e sin E = M``, by Newton's method to machine precision.

    Vectorised; ``M`` is reduced to (-pi, pi] first, the result is in the same branch.  Starting
    value ``E0 = M + 0.85 e sign(sin M)`` (Danby), which converges for every ``0 <= e < 1``;
    iterations stop when the residual ``|E - e sin E - M|`` is at the rounding level of ``M``.
    """
    m = np.asarray(mean_anomaly, dtype=float)
    m_red = np.remainder(m + np.pi, 2.0 * np.pi) - np.pi
    big_e = m_red + 0.85 * e * np.sign(np.sin(m_red))
    eps = np.finfo(float).eps
    for _ in range(60):
        f = big_e - e * np.sin(big_e) - m_red
        d = f / (1.0 - e * np.cos(big_e))
        big_e = big_e - d
        # converged where the step is at the rounding level of E, or the residual at that of M
        # (near perigee of a very eccentric orbit 1 - e cos E is small and steps of a few ulp of M
        # divided by it can keep alternating).
        if np.all(
            (np.abs(d) <= 4.0 * eps * np.maximum(1.0, np.abs(big_e))) | (np.abs(f) <= 2.0 * eps * np.pi)
        ):
            break
    else:  # pragma: no cover - Newton from Danby's start always converges for e < 1
        raise RuntimeError("Kepler's equation did not converge")
    return big_e + (m - m_red)


def propagate(
    el: KeplerElements, t: ArrayLike, mu: float = MU_EARTH, *, j2: bool = False
) -> tuple[Array, Array]:
    """Two-body position (N, 3) m and velocity (N, 3) m/s in eci at times ``t`` (s since epoch).

    Kepler's equation is solved by :func:`solve_kepler`; the state comes from the eccentric anomaly
    (Vallado Alg. 8 without the ``f, g`` functions): ``r_pqw = a (cos E - e, sqrt(1-e^2) sin E)``,
    ``v_pqw = sqrt(mu a) / r (-sin E, sqrt(1-e^2) cos E)``.  With ``j2=True`` the node, perigee and
    mean anomaly drift at the first-order secular rates of :func:`j2_secular_rates` (osculating
    shape unchanged -- a "secular J2" ephemeris, not a J2 integration).  A scalar ``t`` gives (3,).
    """
    _check(el)
    t_arr = np.asarray(t, dtype=float)
    scalar = t_arr.ndim == 0
    tt = np.atleast_1d(t_arr).ravel()
    n = math.sqrt(mu / el.a**3)
    m0 = true_to_mean_anomaly(el.nu0, el.e)
    if j2:
        raan_dot, argp_dot, m_dot = j2_secular_rates(el, mu)
    else:
        raan_dot = argp_dot = m_dot = 0.0
    big_e = solve_kepler(m0 + (n + m_dot) * tt, el.e)
    ce, se = np.cos(big_e), np.sin(big_e)
    b = math.sqrt(1.0 - el.e**2)
    rad = el.a * (1.0 - el.e * ce)
    if j2:
        p, q = _pq(el.raan + raan_dot * tt, el.i, el.argp + argp_dot * tt)
    else:
        p, q = _pq(el.raan, el.i, el.argp)
        p, q = p[None, :], q[None, :]
    xp, yp = el.a * (ce - el.e), el.a * b * se
    k = math.sqrt(mu * el.a) / rad
    vxp, vyp = -k * se, k * b * ce
    r = xp[:, None] * p + yp[:, None] * q
    v = vxp[:, None] * p + vyp[:, None] * q
    if scalar:
        return r[0], v[0]
    return r.reshape(t_arr.shape + (3,)), v.reshape(t_arr.shape + (3,))
