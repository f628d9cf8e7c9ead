"""Identification and compensation of seed 002 (first paper, Eqs. 14-24) on simulated telemetry."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from spacecraft_sim.agena import AgenaPlant, table2_typical
from spacecraft_sim.agena.environment import EnvironmentTorque, OrbitEnvironment
from spacecraft_sim.agena.identification import (
    ModelRunner,
    compensating_moments,
    fourier_design,
    fourier_eval,
    fourier_fit,
    gyro_parameters,
    gyro_parameters_from_telemetry,
    identify,
    initial_state_from_telemetry,
)
from spacecraft_sim.agena.sensors import SensorSpec, sample

STEP = 10.0
INTERVAL = 30.0
NOISE = math.radians(0.05)
DP = np.array([5.0, 5.0, 5.0, 20.0, 20.0, 20.0])


class Flight:
    """One (or more) simulated orbits of the Table 2 craft from the nominal state."""

    def __init__(self, altitude_nmi: float, orbits: int = 1, craft=None):
        self.craft = craft or table2_typical(altitude_nmi)
        self.plant = AgenaPlant(self.craft)
        per_orbit = math.ceil(self.craft.orbit.period / INTERVAL)
        n = round(orbits * per_orbit * INTERVAL / STEP)
        self.env = OrbitEnvironment.build(self.plant, n * STEP + 100.0, 0.5 * STEP)
        self.x0 = self.plant.nominal_state()
        self.ts, self.xs = self.plant.propagate(0.0, self.x0, STEP, n, EnvironmentTorque(self.craft, self.env))
        self.p_true = np.concatenate([self.craft.magnetic_moment, self.craft.area_moment])

    def telemetry(self, rng=None):
        spec = SensorSpec(NOISE, INTERVAL)
        return sample(self.ts, self.xs, rng, spec, spec)

    def runner(self, tel):
        return ModelRunner(self.craft, self.env, self.x0, tel.t, step=STEP)


@pytest.fixture(scope="module")
def flight300():
    return Flight(300.0)


def test_fourier_series_with_its_own_ramp_coefficient():
    """Eq. (17) as corrected: the ramp has its own coefficient; the printed form (ramp coefficient
    a0) cannot fit a biased, drifting channel."""
    w0 = 1.1e-3
    t = np.arange(0.0, 2 * math.pi / w0, 30.0)
    coeffs = np.r_[0.3, [0.1, -0.2, 0.05, 0.0, 0.01], [0.02, 0.0, -0.07, 0.03, 0.0], -0.4][:, None]
    y = fourier_design(t, w0) @ coeffs
    assert fourier_fit(t, y, w0) == pytest.approx(coeffs, abs=1e-12)
    fine = np.linspace(0.0, 600.0, 6001)
    y_fine = fourier_eval(coeffs, fine, w0)[:, 0]
    assert fourier_eval(coeffs, fine, w0, derivative=True)[1:-1, 0] == pytest.approx(
        np.gradient(y_fine, fine)[1:-1], abs=1e-8 * w0)
    printed = fourier_design(t, w0)[:, :-1]
    printed[:, 0] += w0 * t / (2 * math.pi)  # a0 (1 + w0 t / 2 pi)
    c, *_ = np.linalg.lstsq(printed, y, rcond=None)
    assert np.sqrt(np.mean((printed @ c - y) ** 2)) > 0.02  # the corrected form fits to 1e-13


def test_gyro_parameters_from_exact_data(flight300):
    f = flight300
    sigma_dot = np.array([f.plant.gimbal_rates(t, x) for t, x in zip(f.ts, f.xs, strict=True)])
    d, tau = gyro_parameters(f.xs[:, 7:], sigma_dot, f.xs[:, 5], f.plant.h, f.plant.beta)
    assert d == pytest.approx(f.plant.damping, rel=1e-3)  # achieved ~1e-14
    assert tau == pytest.approx(f.plant.tau_nominal, rel=1e-3)
    # the printed right side of Eq. (14), w_y h s(sigma1 - sigma2), does not give the gyros back
    s = f.xs[:, 7:]
    c1, c2 = np.cos(f.plant.beta[0] - s[:, 0]), np.cos(f.plant.beta[1] - s[:, 1])
    big_f = np.column_stack([sigma_dot[:, 0] * c2, sigma_dot[:, 1] * c1, -c2, -c1])
    printed, *_ = np.linalg.lstsq(big_f, f.xs[:, 5] * f.plant.h[0] * np.sin(s[:, 0] - s[:, 1]), rcond=None)
    assert np.abs(printed[:2] / f.plant.damping - 1).max() > 0.5


def test_gyro_damping_from_noisy_telemetry():
    """0.05 deg noise on pitch and gimbal pick-offs, two orbits at 30 s: D within 5 % for each of 10 seeds."""
    f = Flight(300.0, orbits=2)
    errs = []
    for seed in range(10):
        tel = f.telemetry(np.random.default_rng(seed))
        d, _ = gyro_parameters_from_telemetry(f.plant, tel.t, tel.pitch, tel.sigma)
        errs.append(d / f.plant.damping - 1)
    assert np.abs(errs).max() < 0.05  # achieved 2.9 % worst, 1.6 % rms


def test_moments_from_one_noise_free_orbit(flight300):
    f = flight300
    tel = f.telemetry()
    p0 = np.r_[np.zeros(3), f.craft.area_moment]
    est = identify(f.runner(tel), tel.channels(), p0, DP)
    m = np.array(est.values[:3])
    assert m == pytest.approx(f.p_true[:3], rel=1e-2)  # achieved ~1e-6
    assert est.value("a_z") == pytest.approx(f.p_true[5], rel=1e-2)
    assert est.rms_history[-1] < 1e-4 * est.rms_history[0]


def test_moments_from_noisy_orbit_are_unbiased(flight300):
    """0.05 deg noise, 20 seeds: the mean relative error of each magnetic moment is < 2 %."""
    f = flight300
    data = np.stack([f.telemetry(np.random.default_rng(seed)).channels() for seed in range(20)])
    tel = f.telemetry()
    p0 = np.r_[np.zeros(3), f.craft.area_moment]
    est = identify(f.runner(tel), data, p0, DP, iterations=2)
    rel = est.p_full[:, :3] / f.p_true[:3] - 1
    assert np.abs(rel.mean(axis=0)).max() < 0.02
    # the spread agrees with the predicted standard error (within a factor 2)
    predicted = np.array(est.std[:3]) / f.p_true[:3]
    assert np.all(rel.std(axis=0) < 2 * predicted) and np.all(rel.std(axis=0) > 0.5 * predicted)


def test_area_moments_unobservable_where_the_air_is_thin():
    """At 500 nmi the drag torques of a_x and a_z are below the sensor noise: reported, not estimated;
    the magnetic moments are still recovered."""
    f = Flight(500.0)
    tel = f.telemetry()
    est = identify(f.runner(tel), tel.channels(), np.r_[np.zeros(3), f.craft.area_moment], DP)
    assert est.value("a_x") is None and "not observable" in est.reasons["a_x"]
    assert est.value("a_z") is None and "a_z" in est.reasons
    assert np.array(est.values[:3]) == pytest.approx(f.p_true[:3], rel=1e-2)


def test_compensation_of_a_purely_magnetic_disturbance_is_minus_m():
    """Circular orbit, no air, no solar torque: the magnets that null the librations are -m
    (Eq. 23 solved with the corrected sign, alpha = -(X^T X)^-1 X^T x_n)."""
    c = table2_typical(500)
    c = c.with_(orbit=replace(c.orbit, e=0.0), area_moment=np.zeros(3),
                solar=replace(c.solar, c0=np.zeros(3), cos=np.zeros((3, 3)), sin=np.zeros((3, 3))))
    f = Flight(500.0, craft=c)
    t = f.ts[::3]
    runner = ModelRunner(c, f.env, f.x0, t, step=STEP)
    dm, history = compensating_moments(runner, f.p_true, per_orbit=len(t) - 1)
    assert dm == pytest.approx(-c.magnetic_moment, rel=1e-2)
    assert history[-1] < 1e-2 * history[0]


def test_moments_with_the_initial_state_from_telemetry():
    """The whole processing chain on a craft already librating (3 orbits after switch-on): gyro
    parameters (Eqs. 14-16), the initial state from the filtered telemetry with w_z from Eq. (12), and
    the moments with the unobserved initial yaw as a seventh parameter; noise-free, 10 s telemetry."""
    craft = table2_typical(300)
    plant = AgenaPlant(craft)
    per_orbit = math.ceil(craft.orbit.period / INTERVAL)
    n1, n_warm = 3 * per_orbit, 9 * per_orbit
    env = OrbitEnvironment.build(plant, (n_warm + n1) * STEP + 200.0, 0.5 * STEP)
    torque = EnvironmentTorque(craft, env)
    _, xw = plant.propagate(0.0, plant.nominal_state(), STEP, n_warm, torque, every=n_warm)
    ts, xs = plant.propagate(n_warm * STEP, xw[-1], STEP, n1, torque)
    spec = SensorSpec(NOISE, 10.0)
    tel = sample(ts, xs, None, spec, spec)
    d, tau = gyro_parameters_from_telemetry(plant, tel.t, tel.pitch, tel.sigma)
    x_est = initial_state_from_telemetry(plant, tel.t, tel.roll, tel.pitch, tel.sigma, d, tau)
    runner = ModelRunner(craft, env, x_est, tel.t, step=STEP, t_start=n_warm * STEP, yaw_parameter=True)
    est = identify(runner, tel.channels(), np.r_[np.zeros(3), craft.area_moment, 0.0], np.r_[DP, math.radians(2)])
    true_m = craft.magnetic_moment
    assert np.array(est.values[:3]) == pytest.approx(true_m, rel=0.025)  # achieved 0.7, 0.25, 1.05 %
    assert math.degrees(est.value("yaw0")) == pytest.approx(math.degrees(plant.angles(xs[0])[2]), abs=0.02)
