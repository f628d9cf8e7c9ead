"""Subsatellite on a massless extensible tether, in the orbit plane (seed 001, second note: Eades).

A station ``m1`` on a circular orbit of radius ``r1`` and rate ``phi1_dot``; a subsatellite ``m2``
at ``l = l (cos theta e_x + sin theta e_y)`` from it, ``e_x`` the local vertical (up), ``e_y``
along-track, the tether tension ``F`` along ``l``.  Dimensionless, with the orbit angle
``phi = phi1_dot t`` as the independent variable (primes are ``d/dphi``)::

    lambda = l / r1,   sigma = l / l_max = lambda / lambda_m,   tau = F / (m~ r1 phi1_dot^2),
    tau_sigma = tau / lambda_m = F / (m~ phi1_dot^2 l_max),     m~ = m1 m2 / (m1 + m2).

The model state is ``x = [sigma, theta, sigma', theta']``; it is integrated by the classical
fixed-step RK4 of :func:`spacecraft_sim.dynamics.rk4_step` (deterministic: the same inputs give the same bits).

The closed forms (7)-(10) hold ``theta`` fixed to first order in ``lambda``.  Applied to the full
Eqs. (3), the tension law (8) keeps a reel-out on the law (its errors are of order ``lambda_m``
and decay) while a reel-in drifts away from it exponentially: see :class:`AngleHold`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .dynamics import rk4_step

Array = NDArray[np.float64]
def reduced_mass(m1: float, m2: float) -> float:
    """``m~ = m1 m2 / (m1 + m2)``, kg."""
    return m1 * m2 / (m1 + m2)


def gravity_gradient_parameter(lam: ArrayLike, theta: ArrayLike) -> Array:
    """``Delta = [1 + 2 lambda cos(theta) + lambda^2]^(1/2)`` = ``|r2| / r1``, Eq. (2)."""
    lam = np.asarray(lam, dtype=float)
    return np.sqrt(1.0 + 2.0 * lam * np.cos(theta) + lam * lam)


def _one_minus_inverse_cube(lam: float, theta: float) -> float:
    """``1 - Delta^-3`` without the cancellation of ``1 - (1 + 3 lambda cos theta ...)``."""
    return -math.expm1(-1.5 * math.log1p(lam * (2.0 * math.cos(theta) + lam)))


def equations_of_motion(x: Array, tau_sigma: float, lambda_max: float) -> Array:
    """``x' = [sigma', theta', sigma'', theta'']`` from Eqs. (3) (with ``lambda = lambda_m sigma``)::

        lambda''       = lambda (1 + theta')^2 + (1 - Delta^-3) cos(theta) - lambda Delta^-3 - tau  (3a)
        lambda theta'' = -2 lambda' (1 + theta') - (1 - Delta^-3) sin(theta)                       (3b)

    Re-derived from Eq. (1) in polar coordinates turning with ``e_x`` at ``phi1_dot``: the
    printed forms are right (the label (3b) is lost).  Here (3a) is evaluated as
    ``sigma (2 theta' + theta'^2) + (1 - Delta^-3)(cos(theta) / lambda_m + sigma) - tau_sigma``,
    the same sum without the cancellation of ``lambda`` against ``lambda Delta^-3``.
    """
    sigma, theta, d_sigma, d_theta = x
    g = _one_minus_inverse_cube(lambda_max * sigma, theta)
    dd_sigma = sigma * d_theta * (2.0 + d_theta) + g * (math.cos(theta) / lambda_max + sigma) - tau_sigma
    dd_theta = (-2.0 * d_sigma * (1.0 + d_theta) - g * math.sin(theta) / lambda_max) / sigma
    return np.array([d_sigma, d_theta, dd_sigma, dd_theta])


# --- the closed forms, Eqs. (5)-(10) -----------------------------------------------------------


def k_sigma(theta: ArrayLike) -> Array:
    """``K_sigma = -(3/4) sin(2 theta)``, Eq. (7): the length's growth rate per radian of orbit.

    From Eq. (4b), ``lambda' = -(1 - Delta^-3) sin(theta) / 2`` (the printed ``(sin theta / 2)``
    is ``sin(theta) / 2``, not ``sin(theta / 2)``), with ``Delta^-3 ~ 1 - 3 lambda cos(theta)``:
    Eq. (5a) ``lambda' = -(3/4) lambda sin(2 theta)``.  Eq. (10)'s ``K_theta`` is this constant.
    """
    return -0.75 * np.sin(2.0 * np.asarray(theta, dtype=float))


def k_tau(theta: ArrayLike) -> Array:
    """``K_tau = (3/2)(1 + cos 2 theta) - K_sigma^2 = cos^2(theta) (3 - (9/4) sin^2(theta))``, Eq. (8).

    Positive for every ``theta`` off 90 deg, so the law never asks the tether to push.
    """
    theta = np.asarray(theta, dtype=float)
    return 1.5 * (1.0 + np.cos(2.0 * theta)) - k_sigma(theta) ** 2


def length_law(phi: ArrayLike, sigma0: float, theta: float) -> Array:
    """``sigma = sigma0 exp(K_sigma phi)``, Eq. (7) (``phi`` from the start, rad)."""
    return sigma0 * np.exp(k_sigma(theta) * np.asarray(phi, dtype=float))


def tension_law(sigma: ArrayLike, theta: float) -> Array:
    """``tau_sigma = K_tau sigma``, Eq. (8): the tension that holds ``theta`` (to first order)."""
    return k_tau(theta) * np.asarray(sigma, dtype=float)


def length_rate(sigma: ArrayLike, theta: float) -> Array:
    """``sigma' = -(3/4) sigma sin(2 theta) = K_sigma sigma``, Eq. (10) (printed ``K_theta``)."""
    return k_sigma(theta) * np.asarray(sigma, dtype=float)


def time_to_length(sigma: ArrayLike, sigma0: float, theta: float, orbit_rate: float) -> Array:
    """``t = ln(sigma / sigma0) / (K_sigma phi1_dot)``, s, Eq. (9).

    Printed ``1 / (K_sigma phi)``: from ``phi = phi1_dot t`` and Eq. (7) the divisor is the orbit
    *rate* ``phi1_dot`` (rad/s), not the angle.
    """
    return np.log(np.asarray(sigma, dtype=float) / sigma0) / (k_sigma(theta) * orbit_rate)


def reel_direction(theta: float) -> int:
    """Quadrant rule (Discussion): -1 reel-in (first and third quadrants of ``theta``), +1 reel-out
    (second and fourth), 0 on the axes (``sin 2 theta = 0``: the length is held)."""
    s = -math.sin(2.0 * theta)
    return 0 if abs(s) < 1e-12 else int(math.copysign(1.0, s))


def tension_force(tau_sigma: ArrayLike, reduced_mass_kg: float, orbit_rate: float, l_max: float) -> Array:
    """Tether tension ``F = m~ phi1_dot^2 l_max tau_sigma``, N, Eq. (6b)."""
    return reduced_mass_kg * orbit_rate**2 * l_max * np.asarray(tau_sigma, dtype=float)


def law_state(sigma0: float, theta: float) -> Array:
    """The state on the law at its start: ``[sigma0, theta, K_sigma sigma0, 0]``."""
    return np.array([sigma0, theta, float(k_sigma(theta)) * sigma0, 0.0])


@dataclass(frozen=True)
class AngleHold:
    """Eqs. (3) under the tension law (8), ``tau_sigma = K_tau(theta_set) sigma``.

    With ``Delta^-3 ~ 1 - 3 lambda cos(theta)`` and ``s = ln sigma``, Eqs. (3) under the law read
    ``s'' + s'^2 = 2 theta' + theta'^2 + 3 cos^2(theta) - K_tau`` and
    ``theta'' = -2 s' (1 + theta') - (3/2) sin(2 theta)``: free of the scale, with the law
    ``theta = theta_set``, ``s' = K`` (``K = K_sigma``) as a solution.  Its deviations
    ``d theta``, ``u = d s'`` obey (``S = sin 2 theta_set``, ``C = cos 2 theta_set``)::

        d theta'' + 2 K d theta' + 3 C d theta + 2 u = 0
        u' + 2 K u - 2 d theta' + 3 S d theta        = 0

    with the characteristic cubic::

        p^3 + 4 K p^2 + (4 K^2 + 3 C + 4) p - S (9/2 C + 6) = 0

    Reel-out (``K > 0``) meets every Routh-Hurwitz condition: the law is stable and the
    ``O(lambda_m)`` terms neglected in (7)-(8) leave deviations of order ``lambda_m``.  Reel-in
    (``K < 0``) makes the sum of the roots ``-4 K`` positive: unstable (at 45 deg the roots are
    1.5 and 0.75 +- 1.85i per radian of orbit), so the same small terms grow exponentially.
    """

    lambda_max: float
    theta_set: float

    def tension(self, x: Array) -> float:
        """``tau_sigma`` the law asks for at the state ``x``."""
        return float(tension_law(x[0], self.theta_set))

    def derivative(self, _phi: float, x: Array) -> Array:
        return equations_of_motion(x, self.tension(x), self.lambda_max)

    def propagate(self, x0: ArrayLike, phi_end: float, steps: int) -> tuple[Array, Array]:
        """Fixed-step RK4 over ``phi`` in [0, phi_end]: angles (steps + 1,), states (steps + 1, 4)."""
        h = phi_end / steps
        out = np.empty((steps + 1, 4))
        out[0] = x0
        for i in range(steps):
            out[i + 1] = rk4_step(self.derivative, i * h, out[i], h)
        return h * np.arange(steps + 1), out


def deviation_roots(theta_set: float) -> Array:
    """Roots (per radian of orbit) of :class:`AngleHold`'s characteristic cubic."""
    s, c = math.sin(2.0 * theta_set), math.cos(2.0 * theta_set)
    k = float(k_sigma(theta_set))
    return np.roots([1.0, 4.0 * k, 4.0 * k * k + 3.0 * c + 4.0, -s * (4.5 * c + 6.0)])


def first_order_deviation(theta_set: float) -> tuple[float, float]:
    """``(a, b)``: the full Eqs. (3) leave the law (7)-(8) by ``theta - theta_set = a lambda`` and
    ``ln(sigma / sigma_law) = b (lambda - lambda_0)`` (reel-out, once the start has died away).

    The next term of ``1 - Delta^-3 = 3 lambda c - (3/2) lambda^2 (5 c^2 - 1)`` (``c = cos theta``,
    ``s = sin theta``) leaves on the law the residuals ``r_theta = (3/2)(5 c^2 - 1) s`` in
    ``theta''`` and ``r_s = c (9/2 - (15/2) c^2)`` in ``(ln sigma)'' + (ln sigma)'^2``, each times
    ``lambda = lambda_0 exp(K phi)``.  The deviations' equations of :class:`AngleHold`, forced so,
    have the particular solution ``d theta = a lambda``, ``d (ln sigma)' = u lambda``::

        (3 K^2 + 3 C) a + 2 u   = r_theta
        (3 S - 2 K) a + 3 K u   = r_s,          b = u / K.

    Undefined on the axes (``K = 0``: no reeling).
    """
    if reel_direction(theta_set) == 0:
        raise ValueError("theta_set on an axis: the law holds the length, there is no reel to follow")
    c, s = math.cos(theta_set), math.sin(theta_set)
    big_s, big_c = math.sin(2.0 * theta_set), math.cos(2.0 * theta_set)
    k = float(k_sigma(theta_set))
    r_theta = 1.5 * (5.0 * c * c - 1.0) * s
    r_s = c * (4.5 - 7.5 * c * c)
    matrix = [[3.0 * k * k + 3.0 * big_c, 2.0], [3.0 * big_s - 2.0 * k, 3.0 * k]]
    a, u = np.linalg.solve(matrix, [r_theta, r_s])
    return float(a), float(u / k)
