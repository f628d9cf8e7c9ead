"""Spin-axis EKF on simulated horizon-sensor roll samples: yaw convergence and covariance consistency."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from spacecraft_sim import quaternion as quat
from spacecraft_sim.constants import MU_EARTH
from spacecraft_sim.control.kalman import (
    OrbitGeometry,
    SpinAxisKalmanFilter,
    gnomonic_from_unit,
    roll_from_gnomonic,
    unit_from_gnomonic,
    yaw_from_gnomonic,
)
from spacecraft_sim.orbit import propagate
from spacecraft_sim.scenario_model import Orbit
from spacecraft_sim.sensors import SpinnerHorizonSensor

DEG = math.pi / 180.0
ELEMENTS = Orbit.model_validate({
    "perigee_altitude": "300 km",
    "apogee_altitude": "3000 km",
    "inclination": "80 deg",
    "raan": "0.3 rad",
    "argument_of_perigee": "0.5 rad",
    "true_anomaly": "0 rad",
}).elements()
GEO = OrbitGeometry(ELEMENTS, MU_EARTH)
PERIOD = 2 * math.pi / GEO.n
SIGMA = 0.1 * DEG
DT = 6.0  # one roll sample per spin at 10 rpm


def rot(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, s], [-s, c]])


def truth_history(t, e0, d):
    """Rotating-frame gnomonic state of a spin axis whose inertial gnomonic coordinates drift linearly."""
    f = GEO.true_anomaly(t)
    xin = e0[None, :] + d[None, :] * t[:, None]
    x = np.einsum("nij,nj->ni", np.array([rot(a) for a in f]), xin)
    dr = np.einsum("nij,j->ni", np.array([rot(a) for a in f]), d)
    return np.hstack((x, dr))


def test_orbit_frame_and_roll_match_the_horizon_sensor():
    """The filter's roll model asin(-X/n) is the SpinnerHorizonSensor's roll of the same spin axis."""
    sensor = SpinnerHorizonSensor(rng=np.random.default_rng(0))
    rng = np.random.default_rng(1)
    for t in rng.uniform(0, 2 * PERIOD, 20):
        x, y = rng.normal(0, 0.3, 2)
        f = GEO.true_anomaly(float(t))
        c = GEO.orbit_axes(f)
        s_eci = c.T @ unit_from_gnomonic(x, y)
        r, v = propagate(ELEMENTS, float(t))
        # orbit axes are the radial / along-track / normal triad of r, v
        np.testing.assert_allclose(c[0], r / np.linalg.norm(r), atol=1e-12)
        np.testing.assert_allclose(c[2], np.cross(r, v) / np.linalg.norm(np.cross(r, v)), atol=1e-12)
        # a body whose +y is s_eci
        q = quat.from_dcm(_frame_with_y(s_eci))
        assert sensor.ideal(q, r).roll == pytest.approx(roll_from_gnomonic(x, y), abs=1e-12)
        assert yaw_from_gnomonic(x, y) == pytest.approx(math.asin(s_eci @ c[1]), abs=1e-12)
        assert gnomonic_from_unit(c @ s_eci) == pytest.approx((x, y), abs=1e-12)


def _frame_with_y(y):
    a = np.array([1.0, 0, 0]) if abs(y[0]) < 0.9 else np.array([0, 1.0, 0])
    x = np.cross(y, a)
    x /= np.linalg.norm(x)
    return np.column_stack((x, y, np.cross(x, y)))


def test_true_anomaly_rate_is_h_over_r_squared():
    t = np.linspace(0, PERIOD, 50)
    f = GEO.true_anomaly(t)
    h = 1e-3
    num = (GEO.true_anomaly(t + h) - GEO.true_anomaly(t - h)) / (2 * h)
    np.testing.assert_allclose(num, GEO.f_dot(f), rtol=1e-7)


def run_filter(rng, n_orbits=2.0, e0=None, p0_sig=(0.2, 0.2, 2e-6, 2e-6)):
    t = np.arange(0.0, n_orbits * PERIOD, DT)
    p0 = np.diag(np.square(p0_sig))
    x0_hat = np.zeros(4)
    truth0 = x0_hat + rng.multivariate_normal(np.zeros(4), p0) if e0 is None else e0
    # the truth's inertial initial error and drift
    f0 = GEO.true_anomaly(0.0)
    e_in = rot(-f0) @ truth0[:2]
    d_in = rot(-f0) @ truth0[2:]
    truth = truth_history(t, e_in, d_in)
    kf = SpinAxisKalmanFilter(GEO, 0.0, x0_hat, p0, roll_sigma=SIGMA, q_angle=0.0, q_drift=0.0)
    est = np.empty((t.size, 4))
    cov = np.empty((t.size, 4, 4))
    for k, tk in enumerate(t):
        kf.predict(float(tk))
        roll = roll_from_gnomonic(*truth[k, :2]) + SIGMA * rng.standard_normal()
        kf.update(roll)
        est[k] = kf.x
        cov[k] = kf.P
    return t, truth, est, cov, kf


def test_yaw_estimate_converges_from_20_deg():
    """Yaw 20 deg, unseen at first by the roll sensor, is found as the local vertical turns."""
    rng = np.random.default_rng(7)
    x0 = np.array([math.tan(5 * DEG), math.tan(20 * DEG), 1e-6, -5e-7])
    t, truth, est, cov, _kf = run_filter(rng, 1.5, e0=x0, p0_sig=(0.5, 0.5, 2e-6, 2e-6))
    yaw_true = np.array([yaw_from_gnomonic(*x[:2]) for x in truth])
    yaw_est = np.array([yaw_from_gnomonic(*x[:2]) for x in est])
    sig_y = np.sqrt(cov[:, 1, 1])
    late = t > 0.5 * PERIOD
    err = yaw_est - yaw_true
    # within 3 sigma over the last orbit (and the sigma itself is small: a few roll sigmas)
    assert np.mean(np.abs(err[late]) < 3 * sig_y[late]) > 0.98
    assert np.max(sig_y[late]) < 5 * SIGMA
    assert abs(err[-1]) < 3 * sig_y[-1]
    # the drift rates are found too
    np.testing.assert_allclose(est[-1, 2:], truth[-1, 2:], atol=3 * np.sqrt(np.diag(cov[-1])[2:]).max())


def test_covariance_is_consistent_nees():
    """NEES of the 4-state over many steps and Monte Carlo runs within chi-square bounds.

    The truth is drawn from the filter's prior.  The prior is 3 deg (0.05 rad) wide: with 10 deg
    and more the second-order term ``X Y^2 / 2`` of the roll model (the EKF linearises it away at
    ``Y = 0``) reaches the roll noise, and a filter without process noise never forgets the
    resulting early bias (see docs/magnetic_controller.md, "Filter").
    """
    rng = np.random.default_rng(2026)
    runs = 12
    nees = []
    for _ in range(runs):
        t, truth, est, cov, _kf = run_filter(rng, 1.0, p0_sig=(0.05, 0.05, 2e-6, 2e-6))
        e = truth - est
        nees.append(np.einsum("ni,nij,nj->n", e, np.linalg.inv(cov), e))
    nees = np.array(nees)  # (runs, steps)
    steps = t > 0.1 * PERIOD  # past the initial linearisation transient
    # per-time average over the runs: runs * ANEES ~ chi2(4 runs)
    anees = nees[:, steps].mean(axis=0)
    lo, hi = stats.chi2.ppf([0.005, 0.995], 4 * runs) / runs
    inside = np.mean((anees > lo) & (anees < hi))
    assert inside > 0.95, inside
    # and over everything: the mean NEES is 4 within its (correlated-in-time) sampling spread
    assert 3.0 < nees[:, steps].mean() < 5.0


def test_normalised_innovations_are_chi2_1():
    rng = np.random.default_rng(3)
    t = np.arange(0.0, PERIOD, DT)
    truth = truth_history(t, np.array([0.05, -0.1]), np.array([2e-7, 1e-7]))
    kf = SpinAxisKalmanFilter(
        GEO, 0.0, np.zeros(4), np.diag([0.3**2, 0.3**2, 1e-12, 1e-12]), roll_sigma=SIGMA
    )
    nis = []
    for k, tk in enumerate(t):
        kf.predict(float(tk))
        nis.append(kf.update(roll_from_gnomonic(*truth[k, :2]) + SIGMA * rng.standard_normal()).nis)
    nis = np.array(nis[50:])
    lo, hi = stats.chi2.ppf([0.001, 0.999], nis.size) / nis.size
    assert lo < nis.mean() < hi


def test_known_torque_input_is_propagated():
    """A spin axis precessed by a known inertial torque: the input path keeps the filter on it."""
    rng = np.random.default_rng(11)
    h_spin = 8.0 * 1.0472
    torque = np.array([2e-4, -1e-4, 0.0])  # eci, N m, constant
    s = GEO.orbit_axes(GEO.true_anomaly(0.0)).T @ unit_from_gnomonic(0.1, -0.15)
    kf = SpinAxisKalmanFilter(
        GEO,
        0.0,
        np.array([0.1, -0.15, 0, 0]),
        np.diag([1e-6, 1e-6, 1e-14, 1e-14]),
        roll_sigma=SIGMA,
        q_angle=1e-12,
    )
    t_prev = 0.0
    n_sub = 10
    for tk in np.arange(DT, 0.5 * PERIOD, DT):
        du = GEO.orbit_axes(kf.f) @ (torque / h_spin * (tk - t_prev))
        # truth: ds/dt = T_perp / H, integrated finely
        for _ in range(n_sub):
            s = s + (torque - s * (s @ torque)) / h_spin * (DT / n_sub)
            s /= np.linalg.norm(s)
        kf.predict(float(tk), du)
        c = GEO.orbit_axes(GEO.true_anomaly(float(tk)))
        xt, yt = gnomonic_from_unit(c @ s)
        kf.update(roll_from_gnomonic(xt, yt) + SIGMA * rng.standard_normal())
        t_prev = tk
    assert kf.x[0] == pytest.approx(xt, abs=3 * math.sqrt(kf.P[0, 0]) + 2e-4)
    assert kf.x[1] == pytest.approx(yt, abs=3 * math.sqrt(kf.P[1, 1]) + 2e-4)
    # the precession over the run is large compared with the residual error
    assert math.hypot(xt - 0.1 * 0, yt) > 0.05
