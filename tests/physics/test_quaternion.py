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


# --- scipy.spatial.transform.Rotation as the outside oracle -------------------------------------
# scipy orders a quaternion scalar last, [x, y, z, w], and its Rotation.apply is the active rotation
# (body vector -> inertial), the direction of quat.rotate; "ZXY" (upper case) is its intrinsic
# sequence: Z, then the displaced X, then the twice-displaced Y, seed 000's 3-1-2.

unit_quats = st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(lambda v: np.linalg.norm(v) > 1e-3)
vectors = st.lists(st.floats(-10, 10), min_size=3, max_size=3)


def _scipy(q):
    from scipy.spatial.transform import Rotation

    q = np.asarray(q, dtype=float)
    return Rotation.from_quat(np.concatenate((q[..., 1:], q[..., :1]), axis=-1))


def test_rotation_direction_and_scalar_order_against_scipy():
    """90 deg about z takes body x to inertial y; the quaternion must be reordered for scipy."""
    from scipy.spatial.transform import Rotation

    q = quat.from_axis_angle([0, 0, 1], 90 * DEG)
    np.testing.assert_allclose(quat.rotate(q, [1, 0, 0]), [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(quat.rotate_inverse(q, [0, 1, 0]), [1, 0, 0], atol=1e-15)
    oracle = Rotation.from_rotvec([0, 0, 90 * DEG])
    np.testing.assert_allclose(oracle.apply([1, 0, 0]), [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(quat.rotation(q).as_quat(), oracle.as_quat(), atol=1e-15)  # [x, y, z, w]
    np.testing.assert_allclose(quat.rotation(q).apply([1, 0, 0]), [0, 1, 0], atol=1e-15)
    # Read scalar first, the same four numbers are another rotation: the order is not a detail.
    assert not np.allclose(Rotation.from_quat(q).apply([1, 0, 0]), [0, 1, 0], atol=1e-3)


@given(unit_quats, unit_quats, vectors)
@settings(max_examples=200, deadline=None)
def test_algebra_matches_scipy(pv, qv, v):
    p, q = quat.normalize(pv), quat.normalize(qv)
    r = _scipy(q)
    np.testing.assert_allclose(quat.dcm(q), r.as_matrix(), atol=1e-14)
    np.testing.assert_allclose(quat.rotate(q, v), r.apply(v), atol=1e-12)
    np.testing.assert_allclose(quat.rotate_inverse(q, v), r.inv().apply(v), atol=1e-12)
    # p (x) q rotates by q first, then by p: scipy's r_p * r_q.
    np.testing.assert_allclose(quat.dcm(quat.multiply(p, q)), (_scipy(p) * r).as_matrix(), atol=1e-14)
    axis, angle = np.asarray(v) + [0.0, 0.0, 11.0], float(np.linalg.norm(pv))
    from scipy.spatial.transform import Rotation

    np.testing.assert_allclose(quat.dcm(quat.from_axis_angle(axis, angle)),
                               Rotation.from_rotvec(axis / np.linalg.norm(axis) * angle).as_matrix(), atol=1e-14)
    np.testing.assert_allclose(quat.dcm(quat.from_dcm(r.as_matrix())), r.as_matrix(), atol=1e-14)


@given(angles, st.floats(-1.5, 1.5), angles)
@settings(max_examples=200, deadline=None)
def test_euler312_matches_scipy_intrinsic_zxy(psi, phi, theta):
    from scipy.spatial.transform import Rotation

    oracle = Rotation.from_euler("ZXY", [psi, phi, theta])
    q = quat.quaternion_from_euler312(psi, phi, theta)
    np.testing.assert_allclose(quat.dcm(q), oracle.as_matrix(), atol=1e-14)
    np.testing.assert_allclose(quat.body_from_inertial_312(psi, phi, theta), oracle.as_matrix().T, atol=1e-14)
    got = quat.euler312_from_quaternion(q)
    want = _scipy(q).as_euler("ZXY")
    assert abs(quat.wrap_angle(got[0] - want[0])) < 1e-12
    assert got[1] == pytest.approx(want[1], abs=1e-12)
    assert abs(quat.wrap_angle(got[2] - want[2])) < 1e-12


def test_vectorised_rotations_and_angles_match_scipy():
    rng = np.random.default_rng(7)
    q = rng.normal(size=(500, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    v = rng.normal(size=(500, 3))
    r = _scipy(q)
    np.testing.assert_allclose(quat.rotate_inverse_many(q, v), r.inv().apply(v), atol=1e-14)
    np.testing.assert_allclose(quat.rotate_many(q, v), r.apply(v), atol=1e-14)
    np.testing.assert_allclose(quat.rotate_many(q, v[0]), r.apply(v[0]), atol=1e-14)  # one vector for all
    # broadcast over leading axes: (n, 1, 4) attitudes against (1, m, 3) directions
    grid = quat.rotate_inverse_many(q[:20, None, :], v[None, :30, :])
    assert grid.shape == (20, 30, 3)
    np.testing.assert_allclose(grid[3, 7], r[3].inv().apply(v[7]), atol=1e-14)
    psi, phi, theta = quat.euler312_from_quaternion(q)
    want = r.as_euler("ZXY")
    np.testing.assert_allclose(quat.wrap_angle(psi - want[:, 0]), 0.0, atol=1e-12)
    np.testing.assert_allclose(phi, want[:, 1], atol=1e-12)
    np.testing.assert_allclose(quat.wrap_angle(theta - want[:, 2]), 0.0, atol=1e-12)
