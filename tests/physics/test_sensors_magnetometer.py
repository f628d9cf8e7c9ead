"""Three-axis magnetometer: body-frame field, bias, misalignment, noise, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spacecraft_sim import quaternion as quat
from spacecraft_sim.constants import GAUSS
from spacecraft_sim.sensors import Magnetometer

B_ECI = np.array([2.1e-5, -0.8e-5, 3.5e-5])  # T


def test_ideal_is_field_in_body_axes():
    rng = np.random.default_rng(0)
    mag = Magnetometer(rng=rng, noise_std=1e-7, bias=1e-6)
    for _ in range(100):
        q = quat.normalize(rng.standard_normal(4))
        np.testing.assert_allclose(mag.ideal(q, B_ECI), quat.dcm(q).T @ B_ECI, rtol=0, atol=1e-19)  # 1e-15 nT
        np.testing.assert_allclose(quat.rotate(q, mag.ideal(q, B_ECI)), B_ECI, atol=1e-19)


def test_noise_free_measure_equals_ideal_and_bias_adds():
    q = quat.normalize([0.3, 0.1, -0.7, 0.4])
    bias = np.array([1e-7, -2e-7, 5e-8])
    np.testing.assert_allclose(
        Magnetometer(rng=np.random.default_rng(1)).measure(q, B_ECI),
        quat.dcm(q).T @ B_ECI,
        rtol=0,
        atol=1e-19,
    )
    got = Magnetometer(rng=np.random.default_rng(1), bias=bias).measure(q, B_ECI)
    np.testing.assert_allclose(got, quat.dcm(q).T @ B_ECI + bias, rtol=0, atol=1e-19)


def test_noise_statistics():
    sigma = np.array([1e-8, 2e-8, 5e-9])  # T, per axis
    q = quat.normalize([1.0, 0.2, 0.0, -0.1])
    mag = Magnetometer(rng=np.random.default_rng(2), noise_std=sigma)
    n = 4000
    err = np.array([mag.measure(q, B_ECI) for _ in range(n)]) - mag.ideal(q, B_ECI)
    np.testing.assert_allclose(err.std(axis=0, ddof=1), sigma, rtol=5 / math.sqrt(2 * n))
    assert np.all(np.abs(err.mean(axis=0)) < 5 * sigma / math.sqrt(n))


def test_misalignment_rotates_reading():
    q = quat.normalize([0.6, -0.2, 0.5, 0.1])
    eps = 2e-3
    mag = Magnetometer(rng=np.random.default_rng(3), misalignment=[0.0, eps, 0.0])
    expected = quat.rotate(quat.from_axis_angle([0, 1, 0], -eps), quat.dcm(q).T @ B_ECI)
    np.testing.assert_allclose(mag.measure(q, B_ECI), expected, rtol=0, atol=1e-19)
    assert np.linalg.norm(mag.measure(q, B_ECI)) == pytest.approx(np.linalg.norm(B_ECI), rel=1e-14)
    assert np.linalg.norm(B_ECI) == pytest.approx(0.42 * GAUSS, rel=0.05)


def test_determinism_same_seed_same_readings():
    q = quat.normalize([0.6, -0.2, 0.5, 0.1])
    a = Magnetometer(rng=np.random.default_rng(4), noise_std=1e-8)
    b = Magnetometer(rng=np.random.default_rng(4), noise_std=1e-8)
    c = Magnetometer(rng=np.random.default_rng(5), noise_std=1e-8)
    ra = [a.measure(q, B_ECI) for _ in range(10)]
    assert all(np.array_equal(x, b.measure(q, B_ECI)) for x in ra)
    assert not np.array_equal(ra[0], c.measure(q, B_ECI))


def test_rejects_bad_parameters():
    with pytest.raises(TypeError):
        Magnetometer(rng=np.random.default_rng)  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        Magnetometer(rng=np.random.default_rng(0), noise_std=-1.0)
    with pytest.raises(ValueError):
        Magnetometer(rng=np.random.default_rng(0)).measure([0, 0, 0, 0], B_ECI)
