"""Extensible tether, seed 001 second note: Eqs. (3) under the law (7)-(10), reel-out and reel-in."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from spacecraft_sim import tether as te
from spacecraft_sim.constants import DEG, MU_EARTH, R_EARTH

STEPS_PER_RADIAN = 64
LAMBDA_MAX = 1.0e-3  # l_max / r1: 6.8 km from a 463 km orbit


def reel(
    theta_set: float,
    sigma0: float,
    sigma1: float,
    lambda_max: float = LAMBDA_MAX,
    steps_per_radian: int = STEPS_PER_RADIAN,
):
    """Eqs. (3) under the law (8), from the law's state at ``sigma0``, for as long as Eq. (7)
    takes to reach ``sigma1``."""
    phi_end = math.log(sigma1 / sigma0) / float(te.k_sigma(theta_set))
    hold = te.AngleHold(lambda_max, theta_set)
    return hold.propagate(te.law_state(sigma0, theta_set), phi_end, round(phi_end * steps_per_radian))


# --- the closed forms --------------------------------------------------------------------------


def test_closed_form_constants():
    assert float(te.k_sigma(45.0 * DEG)) == pytest.approx(-0.75, abs=1e-15)
    assert float(te.k_tau(45.0 * DEG)) == pytest.approx(1.5 - 0.5625, abs=1e-15)
    theta = np.linspace(-math.pi, math.pi, 721)
    factored = np.cos(theta) ** 2 * (3.0 - 2.25 * np.sin(theta) ** 2)
    np.testing.assert_allclose(te.k_tau(theta), factored, atol=1e-15)
    assert np.all(te.k_tau(theta) >= -1e-15)  # the law never pushes


def test_eqs3_are_eq1_in_the_turning_frame():
    """Polar accelerations from Eqs. (3) plus the frame's Coriolis and centripetal terms give the
    inertial acceleration of Eq. (1): (1 - Delta^-3) e_x - Delta^-3 l - tau l_hat (phi1_dot = 1)."""
    sigma, theta, d_sigma, d_theta, tau_sigma = 0.7, 0.6, 0.1, -0.05, 0.3
    x = np.array([sigma, theta, d_sigma, d_theta])
    _, _, dd_sigma, dd_theta = te.equations_of_motion(x, tau_sigma, LAMBDA_MAX)
    lam, d_lam, dd_lam = (LAMBDA_MAX * v for v in (sigma, d_sigma, dd_sigma))
    e_r, e_t = np.array([math.cos(theta), math.sin(theta)]), np.array([-math.sin(theta), math.cos(theta)])
    a_rel = (dd_lam - lam * d_theta**2) * e_r + (lam * dd_theta + 2.0 * d_lam * d_theta) * e_t
    v_rel = d_lam * e_r + lam * d_theta * e_t
    frame_terms = 2.0 * np.array([-v_rel[1], v_rel[0]]) - lam * e_r  # 2 Omega x v + Omega x (Omega x l)
    inv_cube = float(te.gravity_gradient_parameter(lam, theta)) ** -3
    eq1 = (1.0 - inv_cube) * np.array([1.0, 0.0]) - inv_cube * lam * e_r - LAMBDA_MAX * tau_sigma * e_r
    np.testing.assert_allclose(a_rel + frame_terms, eq1, rtol=0.0, atol=1e-12 * LAMBDA_MAX)


def test_eq10_is_the_rate_of_eq7_and_eq9_inverts_it():
    theta, sigma0, rate = -30.0 * DEG, 0.05, 1.1e-3
    phi = np.linspace(0.0, 3.0, 7)
    h = 1e-6
    derivative = (te.length_law(phi + h, sigma0, theta) - te.length_law(phi - h, sigma0, theta)) / (2.0 * h)
    eq10 = te.length_rate(te.length_law(phi, sigma0, theta), theta)
    np.testing.assert_allclose(derivative, eq10, rtol=3e-9)  # measured: 2.7e-10 (the difference's rounding)
    sigma = te.length_law(phi[1:], sigma0, theta)
    np.testing.assert_allclose(rate * te.time_to_length(sigma, sigma0, theta, rate), phi[1:], rtol=1e-14)


def test_radial_tether_tension_is_three_m_n2_l():
    """theta = 0, length held: Eq. (8) gives the gravity-gradient tension F = 3 m~ n^2 l."""
    m_red = te.reduced_mass(2.0e5, 500.0)
    n = math.sqrt(MU_EARTH / (R_EARTH + 463.0e3) ** 3)
    l_max, sigma = 10.0e3, 0.6
    force = te.tension_force(te.tension_law(sigma, 0.0), m_red, n, l_max)
    assert force == pytest.approx(3.0 * m_red * n * n * sigma * l_max, rel=1e-15)
    assert te.reel_direction(0.0) == 0


@pytest.mark.parametrize(
    ("theta_deg", "direction"),
    [(30, -1), (120, 1), (210, -1), (300, 1), (-60, 1), (-150, -1), (90, 0), (180, 0)],
)
def test_quadrant_rule(theta_deg, direction):
    """Reel-in only in the first and third quadrants, reel-out in the second and fourth."""
    theta = theta_deg * DEG
    assert te.reel_direction(theta) == direction
    if direction:
        _, x = te.AngleHold(LAMBDA_MAX, theta).propagate(te.law_state(0.5, theta), 0.2, 13)
        assert np.sign(x[-1, 0] - 0.5) == direction


# --- reel-out: the law holds --------------------------------------------------------------------


@pytest.mark.parametrize("theta_deg", [-45.0, 135.0])
def test_reel_out_follows_the_law(theta_deg):
    """lambda_max = 1e-3, sigma 0.01 -> 1 (an orbit): Eq. (7) within 0.1 %, theta within 0.05 deg."""
    theta = theta_deg * DEG
    phi, x = reel(theta, 0.01, 1.0)
    law = te.length_law(phi, 0.01, theta)
    assert np.abs(x[:, 0] / law - 1.0).max() < 1e-3  # measured: 6.4e-4
    assert np.abs(x[:, 1] - theta).max() < 0.05 * DEG  # measured: 0.021 deg
    # Eq. (9): the time to full length, from where sigma crosses 1 (at the last sample).
    assert phi[-1] == pytest.approx(float(np.log(1.0 / 0.01) / te.k_sigma(theta)), rel=1e-12)
    assert x[-1, 0] == pytest.approx(1.0, rel=1e-3)


@pytest.mark.parametrize("theta_deg", [-45.0, 135.0, -20.0, 160.0, -70.0, 100.0])
def test_reel_out_deviation_is_the_first_order_term(theta_deg):
    """The law's errors are the next order of Delta^-3: theta - theta_set = a lambda and
    ln(sigma / sigma_law) = b (lambda - lambda_0), predicted by first_order_deviation."""
    theta = theta_deg * DEG
    phi, x = reel(theta, 0.01, 1.0)
    a, b = te.first_order_deviation(theta)
    lam = LAMBDA_MAX * x[-1, 0]
    assert x[-1, 1] - theta == pytest.approx(a * lam, rel=0.01)  # measured: <= 0.45 %
    if abs(b) > 0.5:  # near 90 deg the length error is below the start's transient
        log_error = math.log(x[-1, 0] / float(te.length_law(phi[-1], 0.01, theta)))
        assert log_error == pytest.approx(b * (lam - 0.01 * LAMBDA_MAX), rel=0.02)  # measured: <= 0.64 %


def test_rk4_matches_solve_ivp():
    theta = -45.0 * DEG
    phi, x = reel(theta, 0.01, 1.0)
    hold = te.AngleHold(LAMBDA_MAX, theta)
    ref = solve_ivp(hold.derivative, (0.0, phi[-1]), x[0], method="DOP853", rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(x[-1], ref.y[:, -1], rtol=1e-9, atol=1e-12)


# --- reel-in: the law drifts away ---------------------------------------------------------------


def test_reel_in_drifts_away_from_the_law():
    """theta = 45 deg, sigma 1 -> 0.01: the law is unstable, the drift is seeded by O(lambda) terms.

    Starting on the law, theta first moves as theta'' = (3/2) lambda_0 (5 cos^2 - 1) sin(theta)
    (> 0 here), then the unstable deviation (roots 1.5 and 0.75 +- 1.85i per radian) takes over:
    by sigma = 0.1 theta is 0.9 deg off (reel-out: 0.02 deg), twice as far for twice lambda_max.
    """
    theta = 45.0 * DEG
    phi, x = reel(theta, 1.0, 0.01)
    _, x_half = reel(theta, 1.0, 0.01, lambda_max=0.5 * LAMBDA_MAX)
    drift, drift_half = x[:, 1] - theta, x_half[:, 1] - theta
    early = np.searchsorted(phi, 0.2)
    theta_dd = 1.5 * LAMBDA_MAX * (5.0 * math.cos(theta) ** 2 - 1.0) * math.sin(theta)
    assert drift[early] == pytest.approx(0.5 * theta_dd * phi[early] ** 2, rel=0.05)  # measured: 0.9 %
    at_tenth = np.searchsorted(phi, math.log(0.1) / float(te.k_sigma(theta)))
    assert drift[at_tenth] < -0.5 * DEG  # measured: -0.90 deg
    assert drift[at_tenth] / drift_half[at_tenth] == pytest.approx(2.0, rel=0.02)  # measured: 2.0006
    # The length lags the law: the subsatellite comes in slower than Eq. (7).
    assert x[-1, 0] > 1.25 * float(te.length_law(phi[-1], 1.0, theta))  # measured: 1.57


@pytest.mark.parametrize("theta_deg", [45.0, 30.0])
def test_reel_in_drift_grows_at_the_unstable_root(theta_deg):
    """In the linear range (lambda_max = 1e-6), |theta - theta_set| grows as exp(p phi), p the
    largest real root of the deviation cubic (1.5 at 45 deg, 1.30 at 30 deg)."""
    theta = theta_deg * DEG
    phi, x = reel(theta, 1.0, 1e-4, lambda_max=1e-6)
    i, j = np.searchsorted(phi, [6.5, 9.0])
    rate = math.log(abs((x[j, 1] - theta) / (x[i, 1] - theta))) / (phi[j] - phi[i])
    assert rate == pytest.approx(te.deviation_roots(theta).real.max(), rel=0.05)  # measured: <= 0.7 %


def test_reel_in_ends_as_a_reel_out_at_the_mirror_angle():
    """K_tau is even in theta: once the drift is large the tether settles on the reel-out law of
    -theta_set (same tension, K_sigma reversed) and the length grows again."""
    theta = 45.0 * DEG
    _, x = reel(theta, 1.0, 1e-4)
    assert x[-1, 1] == pytest.approx(-theta, abs=0.5 * DEG)  # measured: 0.002 deg
    growth = x[-1, 2] / x[-1, 0]
    assert growth == pytest.approx(-float(te.k_sigma(theta)), rel=0.01)  # measured: 5e-5


# --- the integrator -----------------------------------------------------------------------------


def test_halving_the_step_changes_the_figures_by_less_than_0_1_percent():
    """Reel-out's end length and angle error, reel-in's angle drift and length at sigma_law = 0.1."""
    figures = []
    for steps in (STEPS_PER_RADIAN, 2 * STEPS_PER_RADIAN):
        _, out = reel(-45.0 * DEG, 0.01, 1.0, steps_per_radian=steps)
        _, into = reel(45.0 * DEG, 1.0, 0.1, steps_per_radian=steps)
        figures.append(np.array([out[-1, 0], out[-1, 1] + 45.0 * DEG, into[-1, 1] - 45.0 * DEG, into[-1, 0]]))
    np.testing.assert_allclose(figures[1], figures[0], rtol=1e-3)
    np.testing.assert_allclose(figures[1], figures[0], rtol=1e-7)  # measured: ~1e-9
