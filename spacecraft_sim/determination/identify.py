"""Transit measurement model and star identification against the catalogue.

Measurement (one scalar per transit).  A star of eci direction ``u`` is on slit ``k`` (body normal
``n_k``) when ``g = n_k . (C(q)^T u) = 0``.  A transit reported at ``t_m`` with timing noise ``e``
happened at ``t_m - e``, so the filter's predicted ``g(t_m)`` is ``g_dot * e`` to first order:
the measurement is ``z = 0`` with the prediction ``g(x(t_m))`` and variance ``(g_dot sigma_t)^2``,
``g_dot = n_k . (u_b x omega)`` (``u_b = C^T u`` turns as ``-omega x u_b`` in the body).  The
timing innovation is ``-g / g_dot`` (s).  The Jacobian in the body error angle ``dtheta`` of the
multiplicative error state: ``C_true^T u = u_b + u_b x dtheta``, so ``dg/d dtheta = (n_k x u_b)^T``.

Identification.  Without being told the star, every catalogue star (brighter than the limiting
magnitude plus four magnitude sigmas) is tried: the transit's innovation ``nu`` and predicted
variance ``S = H P H^T + R`` and the magnitude residual give a two-degree-of-freedom distance
``d^2 = nu^2/S + dm^2/sigma_m^2``; candidates must also lie in the slit's field (along-slit angle
within the half length plus three sigma of the predicted pointing) and not deep behind the Earth.
The transit is **identified** when exactly one candidate has ``d^2`` inside the gate
(``chi2.ppf(1 - gate_probability, 2)``) and every other candidate lies beyond ``ambiguity_factor``
times the gate; otherwise it is **unidentified** (no candidate) or **ambiguous** (several), is
reported, and is not used.  The Sun's transits have one candidate, the Sun, and the one-degree
gate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.stats import chi2

from .. import quaternion as quat
from ..constants import R_EARTH
from ..sensors import StarCatalogue
from ..sensors.transit import Slit

Array = NDArray[np.float64]

IDENTIFIED, UNIDENTIFIED, AMBIGUOUS, REJECTED = "identified", "unidentified", "ambiguous", "rejected"


@dataclass(frozen=True)
class Candidate:
    """The chosen match of a transit: ``index`` into the catalogue (-1 for the Sun), the
    innovation ``nu`` (rad of ``g``), its variance ``s``, ``g_dot`` (rad/s), the Jacobian row
    ``h_theta`` (body error angle) and the measurement variance ``r``."""

    index: int
    nu: float
    s: float
    g_dot: float
    h_theta: Array
    r: float
    distance2: float


@dataclass(frozen=True)
class Gates:
    """``gate_probability``: the chance a true match falls outside the gate; ``ambiguity_factor``:
    how far beyond the gate every other candidate must lie."""

    gate_probability: float = 1e-5
    ambiguity_factor: float = 4.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "star", float(chi2.ppf(1.0 - self.gate_probability, 2)))
        object.__setattr__(self, "sun", float(chi2.ppf(1.0 - self.gate_probability, 1)))


def slit_terms(u_eci: Array, q: Array, omega: Array, slit: Slit) -> tuple[Array, Array, Array, Array]:
    """``g``, ``g_dot``, along-slit angle and the Jacobian rows ``(n x u_b)`` for directions
    ``u_eci`` (N, 3) on ``slit`` at attitude ``q`` and body rate ``omega``."""
    u_b = u_eci @ quat.dcm(q)  # rows C^T u
    n = slit.normal
    g = u_b @ n
    g_dot = _cross(u_b, omega) @ n
    alpha = np.arctan2(u_b @ slit.along, u_b @ slit.boresight)
    return g, g_dot, alpha, _cross(n, u_b)


def _cross(a: Array, b: Array) -> Array:
    """``a x b`` over the last axis (numpy's formula, without its per-call axis handling)."""
    x = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    y = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    z = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return np.stack((x, y, z), axis=-1)


def match_star(catalogue: StarCatalogue, slit: Slit, magnitude: float, q: Array, omega: Array,
               p_theta: Array, sigma_t: float, sigma_mag: float, r_eci: Array | None,
               gates: Gates) -> tuple[str, Candidate | None, int]:
    """Identify one star transit (module doc).  ``p_theta`` is the predicted covariance of the
    body error angle (3x3) at the transit time.  Returns (status, candidate or None, number of
    candidates in the gate)."""
    # Screen: d2 >= g^2 / s and s <= trace(P) + (sigma_t |omega|)^2 (|n x u_b| <= 1, |g_dot| <= |omega|),
    # so a star with g^2 above ambiguity_factor * gate times that bound can be neither the match nor
    # a rival: only the few others are scored (the same decisions, ~10x less work per transit).
    u = catalogue.unit_vectors
    g_all = (u @ quat.dcm(q)) @ slit.normal
    s_max = float(np.trace(p_theta)) + (sigma_t * float(np.linalg.norm(omega))) ** 2
    near = np.flatnonzero(g_all * g_all <= gates.ambiguity_factor * gates.star * s_max * (1.0 + 1e-9))
    if near.size == 0:
        return UNIDENTIFIED, None, 0
    g, g_dot, alpha, h = slit_terms(u[near], q, omega, slit)
    r = (g_dot * sigma_t) ** 2
    s = np.einsum("ij,jk,ik->i", h, p_theta, h) + r
    dm = (magnitude - catalogue.magnitudes[near]) / sigma_mag if math.isfinite(magnitude) else 0.0
    d2 = g * g / s + dm * dm
    pointing = 3.0 * math.sqrt(max(float(np.trace(p_theta)), 0.0))
    ok = (np.abs(alpha) <= slit.half_length + pointing) & (np.abs(g_dot) > 0.0)
    if r_eci is not None:
        rn = np.linalg.norm(r_eci)
        rho = math.asin(min(1.0, R_EARTH / rn))
        ok &= u[near] @ (-r_eci / rn) < math.cos(max(0.0, rho - math.radians(2.0)))
    d2 = np.where(ok, d2, np.inf)
    inside = np.flatnonzero(d2 <= gates.star)
    if inside.size == 0:
        return UNIDENTIFIED, None, 0
    best = int(inside[np.argmin(d2[inside])])
    others = np.delete(d2, best)
    if inside.size > 1 or (others.size and np.min(others) <= gates.ambiguity_factor * gates.star):
        return AMBIGUOUS, None, int(np.count_nonzero(d2 <= gates.ambiguity_factor * gates.star))
    cand = Candidate(int(near[best]), float(-g[best]), float(s[best]), float(g_dot[best]), h[best].copy(),
                     float(r[best]), float(d2[best]))
    return IDENTIFIED, cand, 1


def match_sun(sun_eci: Array, slit: Slit, q: Array, omega: Array, p_theta: Array, sigma_t: float,
              gates: Gates) -> tuple[str, Candidate | None, int]:
    """Gate one sun transit (the only candidate is the Sun, unit vector ``sun_eci``)."""
    g, g_dot, alpha, h = slit_terms(sun_eci[None, :], q, omega, slit)
    r = float((g_dot[0] * sigma_t) ** 2)
    s = float(h[0] @ p_theta @ h[0]) + r
    d2 = float(g[0] ** 2 / s)
    if d2 > gates.sun or abs(alpha[0]) > slit.half_length + 0.05:
        return REJECTED, None, 0
    return IDENTIFIED, Candidate(-1, float(-g[0]), s, float(g_dot[0]), h[0].copy(), r, d2), 1
