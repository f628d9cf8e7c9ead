"""Orbiting electromagnet, seed 001 first note: closed forms, invariants, Figs. 4-5, Eqs. (6)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spacecraft_sim import electromagnet as em
from spacecraft_sim import quaternion as quat
from spacecraft_sim.constants import DEG, GAUSS
from spacecraft_sim.frames import orbit_normal
from spacecraft_sim.orbit import period, propagate

KGF_M = 9.80665  # N m per kilogram-force metre (the note's "kg-m")
STEP = 4.0  # s; about 45 steps per swing (changing it to 2 s moves the figures below by < 1e-4)

FRAME = em.OrbitFrame.from_elements(em.note_orbit())
ORBIT_PERIOD = 2.0 * math.pi / FRAME.rate
FIELD = FRAME.field_eci(em.simplified_field_orbit)


def run_along_orbit(psi0: float, corotating: bool, orbits: float = 3.0):
    magnet = em.note_magnet(FIELD)
    x0 = em.initial_state(magnet, FRAME, psi0, corotating=corotating)
    t, x = magnet.propagate(x0, orbits * ORBIT_PERIOD, round(orbits * ORBIT_PERIOD / STEP))
    psi = em.misalignment(x, magnet.moment, np.array([FIELD(ti) for ti in t]))
    return magnet, x0, em.oscillation(t, psi)


def swing_frequencies(osc: em.Oscillation) -> tuple[np.ndarray, np.ndarray]:
    """Each swing's angular frequency (psi peaks twice a swing) and its mid-swing time."""
    start, end = osc.peak_times[:-2], osc.peak_times[2:]
    return 2.0 * math.pi / (end - start), 0.5 * (start + end)


def local_frequency(t_mid: np.ndarray) -> np.ndarray:
    return np.array([em.natural_frequency(em.DIPOLE_MOMENT, np.linalg.norm(FIELD(t))) for t in t_mid])


@pytest.fixture(scope="module")
def large_case():
    """Fig. 4: sin(psi0) = 0.927, zero angular momentum relative to the orbit frame."""
    return run_along_orbit(math.asin(0.927), corotating=True)


@pytest.fixture(scope="module", params=[True, False], ids=["corotating", "inertial_rest"])
def aligned_case(request):
    """Fig. 5: sin(psi0) = 0.00267, both readings of "zero initial angular momentum"."""
    return request.param, run_along_orbit(math.asin(0.00267), corotating=request.param)


# --- the note's numbers ------------------------------------------------------------------------


def test_vehicle_numbers():
    assert em.DIPOLE_MOMENT == pytest.approx(3.3e6, rel=1e-12)  # 3.3e9 abA cm^2
    assert em.MASS == pytest.approx(6.8e4, rel=0.01)  # 150,000 lb
    # Radii of gyration of Eq. (2): 1.7 m across, 7 ft (2.13 m) along the dipole.
    assert math.sqrt(em.TRANSVERSE_INERTIA / em.MASS) == pytest.approx(1.7, abs=0.03)  # 1.68 m
    assert math.sqrt(em.AXIAL_INERTIA / em.MASS) == pytest.approx(7.0 * 0.3048, abs=0.01)
    # M = B V / 4 pi in cgs: 66 kG, 2 m diameter (pi 1e4 cm^2), 20 cm thick.
    assert 6.6e4 * math.pi * 1e4 * 20.0 / (4.0 * math.pi) * em.ABAMPERE_CM2 == pytest.approx(em.DIPOLE_MOMENT)


def test_simplified_field_eq1():
    b = em.simplified_field_orbit([0.0, 0.5 * math.pi, math.pi]) / GAUSS
    s, c = math.sin(em.INCLINATION), math.cos(em.INCLINATION)
    np.testing.assert_allclose(b[0], [0.0, -0.7 * (1.0 - s), 0.4 * c], rtol=1e-15)  # maximum latitude
    np.testing.assert_allclose(b[1], [0.0, -0.7, 0.4], rtol=1e-15, atol=1e-16)  # equator crossing
    np.testing.assert_allclose(b[2], b[0], rtol=1e-15, atol=1e-16)  # second harmonic: period pi
    magnitude = np.linalg.norm(b, axis=-1)
    assert magnitude[0] == pytest.approx(0.5429, abs=1e-4)
    assert magnitude[1] == pytest.approx(0.8062, abs=1e-4)


def test_note_frequencies_and_hold_torque():
    # omega_1 = 3.2e-2 rad/s lies inside the range Eq. (1) gives along the orbit (0.60 G).
    field = np.linalg.norm(em.simplified_field_orbit(np.linspace(0.0, math.pi, 181)), axis=-1)
    omega1 = [em.natural_frequency(em.DIPOLE_MOMENT, b) for b in (field.min(), field.max())]
    assert omega1[0] < 3.2e-2 < omega1[1]
    assert em.natural_frequency(em.DIPOLE_MOMENT, 0.5958 * GAUSS) == pytest.approx(3.2e-2, rel=1e-3)
    # omega_o: the note's 2 pi / 5400 s against the Keplerian 250 nmi orbit.
    assert period(em.note_orbit()) == pytest.approx(5631.2, abs=0.1)
    assert FRAME.rate == pytest.approx(1.116e-3, rel=1e-3)
    # "23 kg-m/rad": M |H_y| at its 0.7 G scale, in kilogram-force metres.
    assert em.hold_stiffness(em.DIPOLE_MOMENT, 0.7 * GAUSS) / KGF_M == pytest.approx(23.0, rel=0.03)


def test_orbit_frame_axes():
    for t in (0.0, 1234.5, 4000.0):
        r, v = propagate(em.note_orbit(), t)
        axes = FRAME.eci_from_orbit(t)
        np.testing.assert_allclose(axes.T @ axes, np.eye(3), atol=1e-15)
        np.testing.assert_allclose(axes[:, 0], v / np.linalg.norm(v), atol=1e-12)  # along-track
        np.testing.assert_allclose(axes[:, 1], r / np.linalg.norm(r), atol=1e-12)  # up
        np.testing.assert_allclose(axes[:, 2], -orbit_normal(r, v), atol=1e-12)
        # The axes turn at the frame's angular velocity: d(axis)/dt = w x axis.
        h = 1e-2
        rate = (FRAME.eci_from_orbit(t + h) - FRAME.eci_from_orbit(t - h)) / (2.0 * h)
        np.testing.assert_allclose(rate, np.cross(FRAME.angular_velocity(), axes.T).T, atol=1e-12)
    # t = 0 is the point of maximum latitude, where Eq. (1)'s phi starts.
    assert FRAME.eci_from_orbit(0.0)[2, 1] == pytest.approx(math.sin(em.INCLINATION), abs=1e-15)
    assert FRAME.angle(0.0) == pytest.approx(0.0, abs=1e-15)


def test_attitude_helpers_round_trip():
    angles = np.array([0.02, -0.01, 0.03])
    np.testing.assert_allclose(FRAME.small_angles(700.0, FRAME.attitude(700.0, angles)), angles, atol=1e-14)
    b = FIELD(0.0)
    for moment in (em.DIPOLE_MOMENT, -em.DIPOLE_MOMENT):
        q = em.misaligned_attitude(b, 0.3, [1.0, 0.0, 0.0], moment)
        x = np.concatenate((q, np.zeros(3)))
        assert em.misalignment(x, moment, b) == pytest.approx(0.3, abs=1e-14)
        assert em.misalignment(x, -moment, b) == pytest.approx(math.pi - 0.3, abs=1e-14)


def test_oscillation_of_a_synthetic_swing():
    t = np.arange(0.0, 2000.0, 2.0)
    osc = em.oscillation(t, np.abs(0.05 * np.sin(0.033 * t + 0.4)))
    assert osc.frequency == pytest.approx(0.033, rel=1e-5)
    assert osc.amplitude == pytest.approx(0.05, rel=1e-4)


# --- uniform field: exact pendulum and invariants ----------------------------------------------

B_UNIFORM = 0.6 * GAUSS * np.array([0.1, -0.5, 0.3]) / np.linalg.norm([0.1, -0.5, 0.3])


@pytest.mark.parametrize("psi0_deg", [1.0, 68.0])
def test_uniform_field_swing_is_the_pendulum(psi0_deg):
    """At rest, tilted about an axis across the field: a planar pendulum with period 4 K(k) / omega_1."""
    psi0 = psi0_deg * DEG
    magnet = em.note_magnet(em.uniform_field(B_UNIFORM))
    x0 = np.concatenate((em.misaligned_attitude(B_UNIFORM, psi0, [1.0, 0.0, 0.0]), np.zeros(3)))
    t, x = magnet.propagate(x0, 2000.0, 2000)
    osc = em.oscillation(t, em.misalignment(x, magnet.moment, B_UNIFORM))
    omega1 = em.natural_frequency(magnet.moment, np.linalg.norm(B_UNIFORM))
    assert osc.frequency == pytest.approx(omega1 / em.pendulum_factor(psi0), rel=1e-6)  # measured: 1e-8
    np.testing.assert_allclose(osc.peak_values, psi0, atol=1e-6)  # measured: <= 3e-8 rad


def test_uniform_field_invariants():
    """Energy 0.5 w.Iw - M.B, the momentum along B and the spin about the dipole are constants."""
    magnet = em.note_magnet(em.uniform_field(B_UNIFORM))
    omega1 = em.natural_frequency(magnet.moment, np.linalg.norm(B_UNIFORM))
    q0 = em.misaligned_attitude(B_UNIFORM, 30.0 * DEG, [1.0, 0.0, 0.0])
    x0 = np.concatenate((q0, 0.01 * omega1 * np.array([0.3, 1.0, -0.5])))  # tumbling, conical
    scale = magnet.moment * np.linalg.norm(B_UNIFORM)
    b_hat = B_UNIFORM / np.linalg.norm(B_UNIFORM)
    drift = {}
    for step in (0.5, 0.25):
        t, x = magnet.propagate(x0, 600.0, round(600.0 / step))
        energy = np.array([magnet.energy(ti, xi) for ti, xi in zip(t, x, strict=True)])
        h_along_b = np.array([magnet.body.angular_momentum_inertial(xi) @ b_hat for xi in x])
        drift[step] = np.abs(energy - energy[0]).max() / scale
        assert np.abs(h_along_b - h_along_b[0]).max() <= 1e-11 * magnet.body.inertia[0, 0] * omega1
        np.testing.assert_allclose(x[:, 5], x0[5], rtol=0.0, atol=1e-16)
    assert drift[0.25] < 1e-10  # measured: 6.2e-12 (1.1e-10 at 0.5 s)
    assert drift[0.5] / drift[0.25] > 12.0  # measured: 18; the drift is RK4's truncation, not the model


# --- along the orbit, Eq. (1): Figs. 4 and 5 ----------------------------------------------------


def test_large_misalignment_swings_at_the_pendulum_frequency(large_case):
    _, _, osc = large_case
    measured, t_mid = swing_frequencies(osc)
    expected = local_frequency(t_mid) / em.pendulum_factor(math.asin(0.927))
    assert np.abs(measured / expected - 1.0).max() < 0.05  # measured: 1.8 %


def test_large_misalignment_keeps_its_amplitude(large_case):
    """Conclusion 1: the amplitude is the initial misalignment (68 deg), over three orbits."""
    _, _, osc = large_case
    psi0 = math.asin(0.927)
    assert np.abs(osc.peak_values / psi0 - 1.0).max() < 0.15  # measured: 10.2 %


def test_aligned_swings_at_the_small_angle_frequency(aligned_case):
    _, (_, _, osc) = aligned_case
    measured, t_mid = swing_frequencies(osc)
    assert np.abs(measured / local_frequency(t_mid) - 1.0).max() < 0.05  # measured: 0.5 %


def test_aligned_still_swings(aligned_case):
    """Conclusion 2: even aligned (psi0 = 0.15 deg) the dipole swings about the moving field.

    At rest in inertial space, the field sweeps past the dipole at ``|omega_o x d|`` and the
    swing is ``|omega_o x d| / omega_1`` (1.56 deg, "a few degrees"); turning with the orbit
    frame, only the field's slow turning within that frame and the frame's rotation drive it
    (peaks of 0.29 deg).
    """
    corotating, (magnet, x0, osc) = aligned_case
    psi0 = math.asin(0.00267)
    if corotating:
        assert 1.5 * psi0 < osc.amplitude < 0.5 * DEG
    else:
        dipole = quat.rotate(x0[:4], magnet.moment_body) / magnet.moment
        sweep = np.linalg.norm(np.cross(FRAME.angular_velocity(), dipole))
        omega1 = em.natural_frequency(magnet.moment, np.linalg.norm(FIELD(0.0)))
        assert osc.amplitude == pytest.approx(sweep / omega1, rel=0.15)  # measured: 0.3 %
        assert 1.0 * DEG < osc.amplitude < 3.0 * DEG


# --- Eqs. (6) against the nonlinear model --------------------------------------------------------


def linear_against_nonlinear(scale: float) -> tuple[np.ndarray, np.ndarray]:
    """Max |angle difference| and max |angle| over an orbit, dipole down along the field.

    Eq. (1) with ``H_z`` scaled by ``scale`` so that the equilibrium ``alpha = H_z / H_y`` is
    small; start at that equilibrium with ``gamma = 0.4 scale``, zero rates relative to the frame.
    """

    def field_orbit(phi):
        return em.simplified_field_orbit(phi) * np.array([1.0, 1.0, scale])

    moment = -em.DIPOLE_MOMENT  # M H_y > 0: the stable orientation
    magnet = em.note_magnet(FRAME.field_eci(field_orbit), moment)
    linear = em.LinearisedAttitude(FRAME, moment, field_orbit)
    h = field_orbit(0.0)
    angles0 = np.array([h[2] / h[1], 0.0, 0.4 * scale])
    q0 = FRAME.attitude(0.0, angles0)
    steps = round(ORBIT_PERIOD / STEP)
    x0 = np.concatenate((q0, quat.rotate_inverse(q0, FRAME.angular_velocity())))
    t, x = magnet.propagate(x0, ORBIT_PERIOD, steps)
    _, y = linear.propagate(np.concatenate((angles0, np.zeros(3))), ORBIT_PERIOD, steps)
    angles = np.array([FRAME.small_angles(ti, xi[:4]) for ti, xi in zip(t, x, strict=True)])
    return np.abs(angles - y[:, :3]).max(axis=0), np.abs(y[:, :3]).max(axis=0)


def test_linearised_eq6_agrees_at_small_angles():
    error, size = linear_against_nonlinear(0.02)
    assert np.all(error < 0.05 * size)  # measured: 0.5, 0.6, 3.2 % for alpha, beta, gamma
    # The difference is of second order: halving every angle cuts it about four times.
    smaller, _ = linear_against_nonlinear(0.01)
    assert np.all((error / smaller > 3.5) & (error / smaller < 6.0))  # measured: 4.1, 4.0, 4.5
