"""Quaternion algebra and seed 000's 3-1-2 Euler angles."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spacecraft_sim import quaternion as quat
from spacecraft_sim.constants import DEG

angles = st.floats(-3.1, 3.1)


@given(angles, st.floats(-1.5, 1.5), angles)
@settings(max_examples=300, deadline=None)
def test_euler312_round_trip(psi, phi, theta):
    q = quat.quaternion_from_euler312(psi, phi, theta)
    assert np.allclose(quat.euler312_from_quaternion(q), (psi, phi, theta), atol=1e-12)


def test_euler312_sequence_is_z_then_x_then_y():
    """psi about inertial Z, then phi about the displaced x, then theta about the displaced y."""
    psi, phi, theta = 30 * DEG, 10 * DEG, 50 * DEG
    c = quat.body_from_inertial_312(psi, phi, theta)
    # Build the same rotation from axis-angle rotations of the body, in sequence.
    q = quat.from_axis_angle([0, 0, 1], psi)
    q = quat.multiply(q, quat.from_axis_angle([1, 0, 0], phi))
    q = quat.multiply(q, quat.from_axis_angle([0, 1, 0], theta))
    assert np.allclose(quat.dcm(q).T, c, atol=1e-14)
    # theta alone spins the body about its own y axis, which stays where phi and psi put it.
    y_inertial = quat.rotate(q, [0, 1, 0])
    q0 = quat.quaternion_from_euler312(psi, phi, 0.0)
    assert np.allclose(y_inertial, quat.rotate(q0, [0, 1, 0]), atol=1e-14)


@given(st.lists(st.floats(-1, 1), min_size=4, max_size=4), st.lists(st.floats(-10, 10), min_size=3, max_size=3))
@settings(max_examples=200, deadline=None)
def test_rotation_matches_hamilton_product(qv, v):
    if np.linalg.norm(qv) < 1e-3:
        return
    q = quat.normalize(qv)
    p = quat.multiply(quat.multiply(q, np.r_[0.0, v]), quat.conjugate(q))
    assert np.allclose(p[1:], quat.rotate(q, v), atol=1e-12)
    back = quat.from_dcm(quat.dcm(q))
    assert min(np.abs(back - q).max(), np.abs(back + q).max()) < 1e-12  # q and -q are one rotation
    assert np.allclose(quat.rotate_inverse(q, quat.rotate(q, v)), v, atol=1e-12)


def test_kinematics_constant_rate_is_exact_rotation():
    """q_dot = 0.5 q (x) [0, w]: a constant body rate turns the body about w by |w| t."""
    from scipy.integrate import solve_ivp

    w = np.array([0.1, -0.3, 0.2])
    q0 = quat.from_axis_angle([1, 1, 0], 0.7)
    sol = solve_ivp(lambda t, q: quat.derivative(q, w), (0, 10.0), q0, rtol=1e-12, atol=1e-14)
    expected = quat.multiply(q0, quat.from_axis_angle(w, np.linalg.norm(w) * 10.0))
    np.testing.assert_allclose(sol.y[:, -1], expected, rtol=0, atol=2e-12)  # measured: 2.0e-13


def test_wrap_angle():
    assert quat.wrap_angle(3 * np.pi) == pytest.approx(np.pi)
    assert quat.wrap_angle(-0.5) == pytest.approx(-0.5)
