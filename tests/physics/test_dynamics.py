"""Rigid body: conservation laws and the closed-form torque-free axisymmetric motion."""

import functools

import numpy as np
import pytest

from spacecraft_sim import quaternion as quat
from spacecraft_sim.constants import ARCSEC, RPM, SLUG_FT2
from spacecraft_sim.dynamics import AxisymmetricFreeMotion, RigidBody, constant_torque, linear_torque, state

ARRS_INERTIA = np.diag([54.2, 65.0, 54.2]) * SLUG_FT2
ZERO = constant_torque([0.0, 0.0, 0.0])


def test_torque_free_full_tensor_conserves_momentum_and_energy_over_45_minutes():
    """Inertial angular momentum and energy conserved over 45 min at 0.1 s: RK4 achieves 4.8e-13
    and 8e-15 relative."""
    inertia = ARRS_INERTIA.copy()
    inertia[0, 1] = inertia[1, 0] = 0.4
    inertia[0, 2] = inertia[2, 0] = -0.3
    inertia[1, 2] = inertia[2, 1] = 0.2
    body = RigidBody(inertia)
    x = state(quat.from_axis_angle([1, 2, 3], 0.4), [0.01, 3 * RPM, 0.004])
    h0, e0 = body.angular_momentum_inertial(x), body.kinetic_energy(x)
    for _ in range(27000):
        x = body.rk4_step(x, 0.1, ZERO)
    h1, e1 = body.angular_momentum_inertial(x), body.kinetic_energy(x)
    assert np.linalg.norm(h1 - h0) / np.linalg.norm(h0) < 5e-12
    assert abs(e1 - e0) / e0 < 1e-13


def test_axisymmetric_nutation_matches_closed_form():
    """ARRS inertia, 0.61 deg cone: body rates and the coning of the spin axis about H."""
    it, ia = ARRS_INERTIA[0, 0], ARRS_INERTIA[1, 1]
    wy = 3 * RPM
    wx = np.tan(0.61 * np.pi / 180) * ia * wy / it
    omega0 = np.array([wx, wy, 0.0])
    free = AxisymmetricFreeMotion(it, ia, omega0)
    body = RigidBody(ARRS_INERTIA)
    x = state([1, 0, 0, 0], omega0)
    h = body.angular_momentum_inertial(x)
    h_hat = h / np.linalg.norm(h)
    worst_rate, worst_cone = 0.0, 0.0
    dt, n = 0.1, 6000
    for k in range(1, n + 1):
        x = body.rk4_step(x, dt, ZERO)
        if k % 100 == 0:
            worst_rate = max(worst_rate, np.max(np.abs(x[4:] - free.body_rate(k * dt))))
            spin_axis = quat.rotate(x[:4], [0, 1, 0])
            cone = np.arccos(np.clip(spin_axis @ h_hat, -1, 1))
            worst_cone = max(worst_cone, abs(cone - free.nutation_angle()))
    assert worst_rate < 2e-11  # rad/s; measured: 1.9e-12
    assert worst_cone < 3e-5 * ARCSEC  # measured: 2.7e-6 arcsec
    # The spin axis precesses about H at |H| / I_t: compare its azimuth after 600 s.
    e1 = np.cross(h_hat, [0, 0, 1.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(h_hat, e1)
    y0 = quat.rotate([1, 0, 0, 0], [0, 1, 0])
    y1 = quat.rotate(x[:4], [0, 1, 0])
    az0, az1 = np.arctan2(y0 @ e2, y0 @ e1), np.arctan2(y1 @ e2, y1 @ e1)
    expected = quat.wrap_angle(az0 + free.precession_rate() * n * dt)
    assert abs(quat.wrap_angle(az1 - expected)) < 2e-3 * ARCSEC / np.sin(free.nutation_angle())  # measured: 2.1e-4


def test_constant_torque_about_spin_axis_spins_up_linearly():
    body = RigidBody(ARRS_INERTIA)
    x = state([1, 0, 0, 0], [0, 3 * RPM, 0])
    torque = np.array([0.0, 1e-5, 0.0])
    x = body.propagate(x, 100.0, 1000, constant_torque(torque))
    # the spin-up itself (1.1e-5 rad/s on 0.31), to the rounding of 1000 increments: measured 1.3e-9
    assert x[5] - 3 * RPM == pytest.approx(1e-5 * 100.0 / ARRS_INERTIA[1, 1], rel=1e-8, abs=0)
    assert x[4] == 0.0 and x[6] == 0.0


@functools.cache
def _continuous_law_reference() -> np.ndarray:
    return RigidBody(ARRS_INERTIA).propagate(LOCKSTEP_X0, 20.0, 2000, _inertial_torque)


def _inertial_torque(_s: float, q: np.ndarray) -> np.ndarray:
    return quat.rotate_inverse(q, np.array([1e-3, 0.0, 2e-3]))


LOCKSTEP_X0 = state(quat.from_axis_angle([1, 0, 0], 0.3), [0.01, 3 * RPM, 0.004])


def _lockstep_error(kind: str, exchange: float) -> float:
    """A torque fixed in inertial space (so state dependent in the spinning body) exchanged every
    ``exchange`` s and held by ``kind`` between exchanges, against the same torque evaluated at every
    RK4 stage (the continuous law): the largest body-rate error after 20 s."""
    from spacecraft_sim.dynamics import torque_hold

    body = RigidBody(ARRS_INERTIA)
    x, previous = LOCKSTEP_X0, None
    for _ in range(round(20.0 / exchange)):
        current = (_inertial_torque(0.0, x[:4]), x[:4])
        x = body.propagate(x, exchange, 4, torque_hold(kind, previous, current, exchange))
        previous = current
    return float(np.max(np.abs(x[4:] - _continuous_law_reference()[4:])))


def test_linear_hold_is_second_order():
    """The body-frame linear hold (extrapolated from the last two exchanges) converges to the
    continuous law at order 2: the error falls ~4x per halving of the exchange step (measured
    order 2.06, 2.03); the zero-order hold, for contrast, at order 1 (~2x)."""
    linear = [_lockstep_error("linear", h) for h in (0.5, 0.25, 0.125)]
    order = np.log2(np.array(linear[:-1]) / np.array(linear[1:]))
    assert order == pytest.approx([2.0, 2.0], abs=0.15), order
    zoh = [_lockstep_error("zoh", h) for h in (0.5, 0.25)]
    assert np.log2(zoh[0] / zoh[1]) == pytest.approx(1.0, abs=0.1)
    # the extrapolation itself: T(s) = T_k + (T_k - T_k-1) s / dt
    fn = linear_torque([0.0, 1.0, 0.0], [0.0, 2.0, 0.0], 0.5)
    assert np.allclose(fn(0.25, None), [0.0, 2.5, 0.0])


def test_rejects_non_symmetric_inertia():
    with pytest.raises(ValueError):
        RigidBody(np.array([[1.0, 0.1, 0], [0, 1, 0], [0, 0, 1]]))


def test_inertial_hold_keeps_a_torque_fixed_in_space_exact_while_the_body_spins():
    """A torque fixed in inertial space, sampled in the body at two exchange times: the inertial
    linear hold reproduces it exactly over a long interval; the body-frame hold does not."""
    from spacecraft_sim.dynamics import torque_hold

    body = RigidBody(ARRS_INERTIA)
    tau_inertial = np.array([1e-5, 0.0, 2e-5])
    exact = lambda _s, q: quat.rotate_inverse(q, tau_inertial)  # noqa: E731
    x0 = state(quat.from_axis_angle([0, 0, 1], 0.3), [0.0, 3 * RPM, 0.0])
    x_prev = body.propagate(x0, 2.0, 20, exact)
    x_ref = body.propagate(x_prev, 2.0, 20, exact)
    prev = (quat.rotate_inverse(x0[:4], tau_inertial), x0[:4])
    cur = (quat.rotate_inverse(x_prev[:4], tau_inertial), x_prev[:4])
    x_inertial = body.propagate(x_prev, 2.0, 20, torque_hold("linear_inertial", prev, cur, 2.0))
    x_body = body.propagate(x_prev, 2.0, 20, torque_hold("linear", prev, cur, 2.0))
    assert np.max(np.abs(x_inertial - x_ref)) < 1e-15
    assert np.max(np.abs(x_body[4:] - x_ref[4:])) > 1e-8
