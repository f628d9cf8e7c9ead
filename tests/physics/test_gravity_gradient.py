"""Gravity-gradient torque, seed 000 Eqs. (9), (10)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.integrate import solve_ivp

from spacecraft_sim import quaternion as quat
from spacecraft_sim.constants import FT_LBF, MU_EARTH, R_EARTH, SLUG_FT2
from spacecraft_sim.torques.gravity_gradient import gravity_gradient_torque

R_ORBIT = R_EARTH + 500e3  # seed 000: 500 km circular orbit
# Seed 000, Table 1: I_y = 65, I_x = I_z = 54.2 slug ft^2.
ARRS_INERTIA = np.diag([54.2, 65.0, 54.2]) * SLUG_FT2
# An asymmetric principal inertia, so that every component of Eq. (10) is exercised.
TRIAXIAL = np.diag([90.0, 70.0, 50.0])

unit_like = arrays(np.float64, 3, elements=st.floats(-1.0, 1.0)).filter(lambda v: np.linalg.norm(v) > 1e-3)
quaternions = arrays(np.float64, 4, elements=st.floats(-1.0, 1.0)).filter(lambda v: np.linalg.norm(v) > 1e-3)
moments = arrays(np.float64, 3, elements=st.floats(1.0, 200.0))


def _random_inertia(rng: np.random.Generator) -> np.ndarray:
    """A physical inertia (triangle inequality holds) in rotated axes."""
    principal = rng.uniform(40.0, 100.0, size=3)
    rot = quat.dcm(quat.normalize(rng.normal(size=4)))
    return rot @ np.diag(principal) @ rot.T


def test_hand_worked_pitch_attitude():
    # r_hat = (sin a, 0, cos a): I.r_hat = (I_x sin a, 0, I_z cos a), and
    # r_hat x (I.r_hat) = (0, cos a I_x sin a - sin a I_z cos a, 0) = (0, (I_x - I_z) sin a cos a, 0).
    a = np.radians(20.0)
    r = R_ORBIT * np.array([np.sin(a), 0.0, np.cos(a)])
    expected_y = 3.0 * MU_EARTH / R_ORBIT**3 * (90.0 - 50.0) * np.sin(a) * np.cos(a)
    torque = gravity_gradient_torque(MU_EARTH, r, TRIAXIAL)
    np.testing.assert_allclose(torque, [0.0, expected_y, 0.0], rtol=1e-13, atol=1e-13 * abs(expected_y))
    # The torque turns the long (minimum-inertia) axis z towards the vertical: for a > 0 the
    # vertical lies at +a about y from z, and T_y > 0 rotates z that way.
    assert torque[1] > 0.0
    # Magnitude check: 3 n^2 (I_x - I_z) sin a cos a with n^2 = mu / R^3, about 4.7e-5 N m here.
    assert torque[1] == pytest.approx(4.72e-5, rel=1e-2)


@given(unit_like, moments)
def test_principal_axes_form_eq10(direction, principal):
    r_hat = direction / np.linalg.norm(direction)
    ix, iy, iz = principal
    rx, ry, rz = r_hat
    coeff = 3.0 * MU_EARTH / R_ORBIT**3
    expected = coeff * np.array([(iz - iy) * ry * rz, (ix - iz) * rz * rx, (iy - ix) * rx * ry])
    torque = gravity_gradient_torque(MU_EARTH, R_ORBIT * r_hat, np.diag(principal))
    np.testing.assert_allclose(torque, expected, rtol=1e-12, atol=1e-13 * coeff * principal.max())


def test_zero_when_radius_along_a_principal_axis():
    rng = np.random.default_rng(1)
    for _ in range(20):
        inertia = _random_inertia(rng)
        _, axes = np.linalg.eigh(inertia)
        for k in range(3):
            for sign in (1.0, -1.0):
                torque = gravity_gradient_torque(MU_EARTH, sign * R_ORBIT * axes[:, k], inertia)
                assert np.linalg.norm(torque) <= 1e-13 * 3.0 * MU_EARTH / R_ORBIT**3 * 100.0


@given(unit_like, st.floats(1.0, 1e4))
def test_zero_for_spherical_inertia(direction, moment):
    torque = gravity_gradient_torque(
        MU_EARTH, R_ORBIT * direction / np.linalg.norm(direction), moment * np.eye(3)
    )
    assert np.linalg.norm(torque) <= 1e-14 * 3.0 * MU_EARTH / R_ORBIT**3 * moment


@settings(max_examples=200)
@given(quaternions, unit_like, st.integers(0, 2**32 - 1))
def test_frame_covariance(q, direction, seed):
    # Rotating the body (inertia and radius together) rotates the torque: T(C I C^T, C r) = C T(I, r).
    c = quat.dcm(quat.normalize(q))
    inertia = _random_inertia(np.random.default_rng(seed))
    r = R_ORBIT * direction / np.linalg.norm(direction)
    lhs = gravity_gradient_torque(MU_EARTH, c @ r, c @ inertia @ c.T)
    rhs = c @ gravity_gradient_torque(MU_EARTH, r, inertia)
    scale = 3.0 * MU_EARTH / R_ORBIT**3 * 100.0
    np.testing.assert_allclose(lhs, rhs, rtol=0.0, atol=1e-12 * scale)


@given(unit_like)
def test_even_in_r_perpendicular_to_r_and_inverse_cube(direction):
    inertia = _random_inertia(np.random.default_rng(7))
    r = R_ORBIT * direction / np.linalg.norm(direction)
    torque = gravity_gradient_torque(MU_EARTH, r, inertia)
    scale = 3.0 * MU_EARTH / R_ORBIT**3 * 100.0
    np.testing.assert_allclose(
        gravity_gradient_torque(MU_EARTH, -r, inertia), torque, rtol=0, atol=1e-13 * scale
    )
    assert abs(torque @ r) / R_ORBIT <= 1e-13 * scale
    np.testing.assert_allclose(
        gravity_gradient_torque(MU_EARTH, 2.0 * r, inertia), torque / 8.0, rtol=1e-12, atol=1e-14 * scale
    )


def test_vectorized_over_leading_axis():
    rng = np.random.default_rng(3)
    r = R_ORBIT * rng.normal(size=(40, 3))
    inertias = np.stack([_random_inertia(rng) for _ in range(40)])
    batch = gravity_gradient_torque(MU_EARTH, r, ARRS_INERTIA)
    batch_i = gravity_gradient_torque(MU_EARTH, r, inertias)
    assert batch.shape == batch_i.shape == (40, 3)
    for k in range(40):
        np.testing.assert_allclose(
            batch[k], gravity_gradient_torque(MU_EARTH, r[k], ARRS_INERTIA), rtol=1e-15
        )
        np.testing.assert_allclose(
            batch_i[k], gravity_gradient_torque(MU_EARTH, r[k], inertias[k]), rtol=1e-15
        )


def test_arrs_torque_is_about_the_papers_magnitude():
    # Seed 000: |T_G| = 4.65e-6 ft lb for the ARRS (I_x = I_z, so T_y = 0), spin axis y about
    # 7.5 deg off the orbit normal.  With r_hat at 90 - 7.5 deg from y (in the y-z plane) Eq. (10)
    # gives T = (3 n^2 (I_z - I_y) r_y r_z, 0, 0): 5.1e-6 ft lb; the paper's 4.65e-6 ft lb is the
    # same for a 6.8 deg tilt (its exact geometry is not given).
    tilt = np.radians(7.5)
    r = R_ORBIT * np.array([0.0, np.sin(tilt), np.cos(tilt)])
    torque = gravity_gradient_torque(MU_EARTH, r, ARRS_INERTIA)
    expected = 3.0 * MU_EARTH / R_ORBIT**3 * (54.2 - 65.0) * SLUG_FT2 * np.sin(tilt) * np.cos(tilt)
    np.testing.assert_allclose(torque, [expected, 0.0, 0.0], rtol=1e-12, atol=1e-20)
    assert np.linalg.norm(torque) / FT_LBF == pytest.approx(4.65e-6, rel=0.15)


def test_small_pitch_libration_frequency():
    # Circular orbit in the inertial x-z plane, orbit normal +y: r(t) = R (sin nt, 0, cos nt).
    # The body turns about y by theta (body-to-inertial R_y(theta)), so r_body = R (sin(nt - theta),
    # 0, cos(nt - theta)).  With beta = theta - n t the pitch from the local vertical,
    # I_y beta'' = -3 n^2 (I_x - I_z) sin(beta) cos(beta): for I_x > I_z, small beta oscillates at
    # w_lib = sqrt(3 mu / R^3 (I_x - I_z) / I_y).
    n = np.sqrt(MU_EARTH / R_ORBIT**3)
    iy = TRIAXIAL[1, 1]

    def rhs(t, y):
        theta, rate = y
        r_body = R_ORBIT * np.array([np.sin(n * t - theta), 0.0, np.cos(n * t - theta)])
        return [rate, gravity_gradient_torque(MU_EARTH, r_body, TRIAXIAL)[1] / iy]

    w_lib = np.sqrt(3.0 * MU_EARTH / R_ORBIT**3 * (TRIAXIAL[0, 0] - TRIAXIAL[2, 2]) / iy)
    period = 2.0 * np.pi / w_lib
    beta0 = 1e-3  # rad; the amplitude shifts the frequency by about beta0^2 / 4 = 2.5e-7 relative
    sol = solve_ivp(rhs, (0.0, 6.0 * period), [beta0, n], rtol=1e-12, atol=1e-15, dense_output=True)
    assert sol.success
    t = np.linspace(0.0, 6.0 * period, 200001)
    beta = sol.sol(t)[0] - n * t
    # Upward zero crossings, refined linearly: their spacing is the libration period.
    k = np.nonzero((beta[:-1] < 0.0) & (beta[1:] >= 0.0))[0]
    crossings = t[k] - beta[k] * (t[k + 1] - t[k]) / (beta[k + 1] - beta[k])
    measured = np.mean(np.diff(crossings))
    assert len(crossings) >= 5
    # A pendulum in 2 beta of amplitude 2 beta0: T = T0 (1 + (2 beta0)^2 / 16 + O(beta0^4)).
    assert measured == pytest.approx(period * (1.0 + beta0**2 / 4.0), rel=2e-9)  # measured: -1.5e-10
    # The amplitude is conserved (no dissipation in the gravity gradient): the swings after the
    # start (where beta = beta0 by construction) reach beta0 to the grid's sampling (2e-8).
    assert np.max(np.abs(beta[t > period / 2])) == pytest.approx(beta0, rel=2e-7)  # measured: -3e-9
