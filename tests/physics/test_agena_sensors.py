"""Agena sensors (seed 002): horizon roll/pitch, gimbal pick-offs, sun-sensor yaw; noise and rates."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spacecraft_sim.agena import AgenaPlant, table2_typical
from spacecraft_sim.agena.plant import body_from_orbit
from spacecraft_sim.agena.sensors import SensorSpec, horizon_roll_pitch, sample, sun_sensor_yaw
from spacecraft_sim.sensors.horizon import roll_pitch_from_nadir


def states(n: int, seed: int = 0) -> np.ndarray:
    plant = AgenaPlant(table2_typical(300))
    rng = np.random.default_rng(seed)
    angles = rng.normal(0, 0.05, (n, 3))
    return np.stack([plant.state_from_angles(0.0, *a, sigma=rng.normal(0, 0.05, 2)) for a in angles]), angles


def test_horizon_reads_roll_and_pitch_not_yaw():
    x, angles = states(50)
    rp = horizon_roll_pitch(x)
    assert rp == pytest.approx(angles[:, :2], abs=1e-14)
    assert sun_sensor_yaw(x) == pytest.approx(angles[:, 2], abs=1e-14)
    # the same as the project's horizon sensor geometry, row by row
    nadir = body_from_orbit(x[:, :4])[:, :, 2]
    assert rp == pytest.approx(np.array([roll_pitch_from_nadir(n) for n in nadir]), abs=1e-15)


def test_noise_and_sample_rates():
    x, _ = states(3001, seed=1)
    t = np.arange(3001) * 10.0
    horizon = SensorSpec(math.radians(0.05), 30.0)
    gimbal = SensorSpec(math.radians(0.02), 30.0)
    yaw = SensorSpec(math.radians(0.1), 600.0)
    tel = sample(t, x, np.random.default_rng(5), horizon, gimbal, yaw)
    assert np.diff(tel.t) == pytest.approx(30.0) and len(tel.t) == 1001
    assert np.diff(tel.t_yaw) == pytest.approx(600.0) and len(tel.t_yaw) == 51
    ideal = sample(t, x, None, horizon, gimbal, yaw)
    err_roll = tel.roll - ideal.roll
    err_sig = tel.sigma - ideal.sigma
    # sample standard deviations within 3 standard errors of the spec (N = 1001, 2002, 51)
    assert np.std(err_roll) == pytest.approx(horizon.noise_std, rel=3 / math.sqrt(2 * 1001))
    assert np.std(err_sig) == pytest.approx(gimbal.noise_std, rel=3 / math.sqrt(2 * 2002))
    assert np.std(tel.yaw - ideal.yaw) == pytest.approx(yaw.noise_std, rel=3 / math.sqrt(2 * 51))
    assert abs(np.mean(err_roll)) < 3 * horizon.noise_std / math.sqrt(1001)
