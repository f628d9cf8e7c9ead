"""Horizon sensors against the geometry: LVLH roll/pitch of a 3-axis craft, spin-axis roll error."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spacecraft_sim import quaternion as quat
from spacecraft_sim.constants import ARCSEC, DEG, MU_EARTH, R_EARTH
from spacecraft_sim.sensors import (
    HorizonSensor,
    SpinnerHorizonSensor,
    attitude_from_lvlh_euler321,
    earth_angular_radius,
    earth_chord_half_width,
    lvlh_matrix,
    nadir_angle_from_chord,
)


def random_orbit_state(rng: np.random.Generator, altitude: float = 500e3):
    """Position and velocity (eci) on a circular orbit of random orientation and phase."""
    r = R_EARTH + altitude
    axes = quat.dcm(quat.normalize(rng.standard_normal(4)))
    v = math.sqrt(MU_EARTH / r)
    return r * axes[:, 0], v * axes[:, 1]


def attitude_321(r, v, yaw, pitch, roll):
    """Body = LVLH turned by yaw about z, then pitch about the new y, then roll about the new x."""
    q_lvlh = quat.from_dcm(lvlh_matrix(r, v))
    q = quat.multiply(q_lvlh, quat.from_axis_angle([0, 0, 1], yaw))
    q = quat.multiply(q, quat.from_axis_angle([0, 1, 0], pitch))
    return quat.multiply(q, quat.from_axis_angle([1, 0, 0], roll))


def test_lvlh_frame_of_circular_orbit():
    r = np.array([7e6, 0.0, 0.0])
    v = np.array([0.0, 7.5e3, 0.0])
    m = lvlh_matrix(r, v)
    np.testing.assert_allclose(m[:, 0], [0, 1, 0], atol=1e-15)  # along-track = velocity
    np.testing.assert_allclose(m[:, 1], [0, 0, -1], atol=1e-15)  # minus orbit normal
    np.testing.assert_allclose(m[:, 2], [-1, 0, 0], atol=1e-15)  # nadir
    np.testing.assert_allclose(m.T @ m, np.eye(3), atol=1e-15)
    assert np.linalg.det(m) == pytest.approx(1.0)


def test_ideal_reads_constructed_roll_and_pitch_for_any_yaw():
    rng = np.random.default_rng(1)
    sensor = HorizonSensor(rng=np.random.default_rng(0))
    for _ in range(200):
        r, v = random_orbit_state(rng)
        yaw = rng.uniform(-np.pi, np.pi)
        pitch, roll = rng.uniform(-15 * DEG, 15 * DEG, 2)
        reading = sensor.ideal(attitude_321(r, v, yaw, pitch, roll), r, v)
        assert reading.valid
        assert abs(reading.roll - roll) < 1e-12
        assert abs(reading.pitch - pitch) < 1e-12


def test_ideal_with_other_sensor_axes_and_large_angles():
    """Boresight body -x looking at nadir, roll axis body +z; angles up to +-80 deg."""
    rng = np.random.default_rng(2)
    sensor = HorizonSensor(rng=rng, boresight=[-1, 0, 0], roll_axis=[0, 0, 1])
    for _ in range(100):
        r, v = random_orbit_state(rng)
        yaw, pitch, roll = rng.uniform(-np.pi, np.pi), *rng.uniform(-80 * DEG, 80 * DEG, 2)
        q = attitude_from_lvlh_euler321(r, v, roll, pitch, yaw, axes=sensor.axes)
        reading = sensor.ideal(q, r, v)
        assert abs(reading.roll - roll) < 1e-12
        assert abs(reading.pitch - pitch) < 1e-12
    # the helper agrees with the intrinsic-rotation construction for the default axes
    r, v = random_orbit_state(rng)
    q1 = attitude_from_lvlh_euler321(r, v, 0.1, -0.2, 0.3)
    q2 = quat.normalize(attitude_321(r, v, 0.3, -0.2, 0.1))
    np.testing.assert_allclose(q1, q2, atol=1e-14)


def test_noise_statistics_and_bias():
    rng = np.random.default_rng(3)
    r, v = random_orbit_state(rng)
    roll, pitch = 2 * DEG, -1 * DEG
    q = attitude_321(r, v, 0.4, pitch, roll)
    sigma = np.array([0.05 * DEG, 0.1 * DEG])
    bias = np.array([0.01 * DEG, -0.02 * DEG])
    sensor = HorizonSensor(rng=np.random.default_rng(4), noise_std=sigma, bias=bias)
    n = 4000
    readings = np.array([[(m := sensor.measure(q, r, v)).roll, m.pitch] for _ in range(n)])
    err = readings - [roll, pitch]
    # sample std of n normal draws: relative standard error 1/sqrt(2n) = 1.1 %; allow 5 of them
    np.testing.assert_allclose(err.std(axis=0, ddof=1), sigma, rtol=5 / math.sqrt(2 * n))
    np.testing.assert_allclose(err.mean(axis=0), bias, atol=5 * sigma.max() / math.sqrt(n))


def test_misalignment_about_roll_axis_shifts_roll():
    rng = np.random.default_rng(5)
    r, v = random_orbit_state(rng)
    q = attitude_321(r, v, 0.0, 0.0, 0.0)
    eps = 30 * ARCSEC
    sensor = HorizonSensor(rng=rng, misalignment=[eps, 0, 0])
    # sensor frame mounted rolled by +eps about the roll axis: it reads the craft's zero roll as +eps
    assert sensor.measure(q, r, v).roll == pytest.approx(eps, abs=1e-13)
    assert sensor.measure(q, r, v).pitch == pytest.approx(0.0, abs=1e-13)
    assert sensor.ideal(q, r, v).roll == pytest.approx(0.0, abs=1e-13)


def test_linear_range_invalidates():
    rng = np.random.default_rng(6)
    r, v = random_orbit_state(rng)
    sensor = HorizonSensor(rng=rng, max_angle=10 * DEG)
    assert sensor.measure(attitude_321(r, v, 0, 0, 5 * DEG), r, v).valid
    bad = sensor.measure(attitude_321(r, v, 0, 0, 20 * DEG), r, v)
    assert not bad.valid and math.isnan(bad.roll)


def test_determinism_same_seed_same_readings():
    rng = np.random.default_rng(7)
    r, v = random_orbit_state(rng)
    q = attitude_321(r, v, 0.1, 0.02, -0.03)
    a = HorizonSensor(rng=np.random.default_rng(42), noise_std=1e-3)
    b = HorizonSensor(rng=np.random.default_rng(42), noise_std=1e-3)
    assert [a.measure(q, r, v) for _ in range(20)] == [b.measure(q, r, v) for _ in range(20)]


# --- spinner ------------------------------------------------------------------------------------


def spinner_attitude(r, v, roll, yaw, phase, spin_axis=(0.0, 1.0, 0.0)):
    """Attitude whose spin axis = orbit normal tilted by ``roll`` toward nadir and ``yaw`` along-track."""
    m = lvlh_matrix(r, v)
    x_o, y_o, z_o = m[:, 0], m[:, 1], m[:, 2]
    normal = -y_o
    s = math.cos(roll) * (math.cos(yaw) * normal + math.sin(yaw) * x_o) + math.sin(roll) * z_o
    b = np.asarray(spin_axis, float)
    axis = np.cross(b, s)
    q_align = (
        quat.from_axis_angle(axis, math.acos(np.clip(b @ s, -1, 1)))
        if np.linalg.norm(axis) > 0
        else [1, 0, 0, 0]
    )
    return quat.multiply(q_align, quat.from_axis_angle(b, phase)), s


def test_spinner_roll_error_is_ninety_minus_nadir_angle():
    rng = np.random.default_rng(8)
    sensor = SpinnerHorizonSensor(rng=rng)
    for _ in range(200):
        r, v = random_orbit_state(rng, altitude=rng.uniform(300e3, 3000e3))
        roll = rng.uniform(-20 * DEG, 20 * DEG)
        q, s = spinner_attitude(r, v, roll, rng.uniform(-0.3, 0.3), rng.uniform(0, 2 * np.pi))
        np.testing.assert_allclose(quat.rotate(q, [0, 1, 0]), s, atol=1e-14)
        reading = sensor.ideal(q, r, v)
        assert reading.valid
        assert abs(reading.roll - roll) < 1e-12
        assert abs(reading.nadir_angle - (math.pi / 2 - roll)) < 1e-12


def test_spinner_noise_bias_and_determinism():
    rng = np.random.default_rng(9)
    r, v = random_orbit_state(rng)
    q, _ = spinner_attitude(r, v, 1 * DEG, 0.0, 0.3)
    sigma, bias, n = 0.1 * DEG, 0.05 * DEG, 4000
    a = SpinnerHorizonSensor(rng=np.random.default_rng(10), noise_std=sigma, bias=bias)
    err = np.array([a.measure(q, r).roll for _ in range(n)]) - 1 * DEG
    assert err.std(ddof=1) == pytest.approx(sigma, rel=5 / math.sqrt(2 * n))
    assert err.mean() == pytest.approx(bias, abs=5 * sigma / math.sqrt(n))
    b = SpinnerHorizonSensor(rng=np.random.default_rng(10), noise_std=sigma, bias=bias)
    a2 = SpinnerHorizonSensor(rng=np.random.default_rng(10), noise_std=sigma, bias=bias)
    assert [a2.measure(q, r) for _ in range(10)] == [b.measure(q, r) for _ in range(10)]


def test_scanner_chord_geometry_round_trip():
    """Earth chord of a canted scanner, and its inversion to the nadir angle."""
    r = np.array([R_EARTH + 800e3, 0, 0])
    rho = earth_angular_radius(r)
    assert rho == pytest.approx(math.asin(R_EARTH / (R_EARTH + 800e3)))
    gamma = 80 * DEG
    for eta in np.linspace(60 * DEG, 120 * DEG, 13):
        lam = earth_chord_half_width(eta, gamma, rho)
        # the horizon point at spin phase lam from the nadir azimuth is at angle rho from nadir
        s = np.array([0.0, 0.0, 1.0])
        nadir = np.array([math.sin(eta), 0.0, math.cos(eta)])
        los = np.array([math.sin(gamma) * math.cos(lam), math.sin(gamma) * math.sin(lam), math.cos(gamma)])
        assert math.acos(los @ nadir) == pytest.approx(rho, abs=1e-12)
        assert math.acos(los @ s) == pytest.approx(gamma, abs=1e-12)
        assert min(abs(e - eta) for e in nadir_angle_from_chord(lam, gamma, rho)) < 1e-9
    # the scan cone misses the Earth when |eta - gamma| > rho
    assert math.isnan(earth_chord_half_width(gamma + rho + 0.01, gamma, rho))


def test_spinner_invalid_when_scan_cone_misses_earth():
    rng = np.random.default_rng(11)
    r, v = random_orbit_state(rng, altitude=30000e3)  # rho = 8.4 deg
    sensor = SpinnerHorizonSensor(rng=rng)
    q, _ = spinner_attitude(r, v, 15 * DEG, 0.0, 0.0)
    assert not sensor.ideal(q, r).valid and not sensor.measure(q, r).valid
    q, _ = spinner_attitude(r, v, 5 * DEG, 0.0, 0.0)
    assert sensor.ideal(q, r).valid
