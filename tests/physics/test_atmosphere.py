"""Exponential atmosphere (Vallado 2013, Table 8-4) and the air velocity seen by the spacecraft."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from spacecraft_sim.atmosphere import VALLADO_TABLE_8_4, corotating_air_velocity, exponential_density
from spacecraft_sim.constants import MU_EARTH, OMEGA_EARTH, R_EARTH

KM = 1e3


def test_density_at_500_km_is_the_table_value():
    """Vallado Table 8-4: 500 km base, rho0 = 6.967e-13 kg/m^3, H = 63.822 km."""
    assert exponential_density(500 * KM) == pytest.approx(6.967e-13, rel=1e-12, abs=0)
    assert exponential_density(550 * KM) == pytest.approx(6.967e-13 * math.exp(-50 / 63.822), rel=1e-12, abs=0)
    assert isinstance(exponential_density(500 * KM), float)


def test_every_base_altitude_gives_its_nominal_density():
    h0 = np.array([row[0] for row in VALLADO_TABLE_8_4]) * KM
    rho0 = np.array([row[1] for row in VALLADO_TABLE_8_4])
    np.testing.assert_allclose(exponential_density(h0), rho0, rtol=1e-12)


def test_continuity_at_the_breakpoints():
    """The table's bands nearly join: relative step at each breakpoint < 0.14 % at 25 km (the
    US Standard Atmosphere / CIRA-72 seam) and < 0.01 % everywhere else."""
    steps = {}
    for (h0, rho0, scale), (h1, rho1, _) in itertools.pairwise(VALLADO_TABLE_8_4):
        below = exponential_density(h1 * KM - 1e-6)  # 1 um below the breakpoint
        steps[h1] = abs(below - rho1) / rho1
        assert below == pytest.approx(rho0 * math.exp(-(h1 - h0) / scale), rel=1e-9, abs=0)
    assert steps[25.0] < 1.4e-3
    assert max(v for k, v in steps.items() if k != 25.0) < 1e-4


def test_monotonic_decrease_and_local_scale_height():
    h = np.linspace(-1 * KM, 1500 * KM, 150001)
    rho = exponential_density(h)
    assert np.all(np.diff(rho) < 0)
    # inside a band d(ln rho)/dh = -1/H
    hh = np.array([501.0, 503.0]) * KM
    slope = np.diff(np.log(exponential_density(hh)))[0] / np.diff(hh)[0]
    assert slope == pytest.approx(-1 / (63.822 * KM), rel=1e-12, abs=0)  # measured: 4.4e-14


def test_air_velocity_equatorial_prograde_orbit():
    """Equatorial circular prograde orbit: the co-rotating air is slower by omega r."""
    a = R_EARTH + 500 * KM
    vc = math.sqrt(MU_EARTH / a)
    r = np.array([a, 0.0, 0.0])
    v = np.array([0.0, vc, 0.0])
    air = corotating_air_velocity(r, v)
    np.testing.assert_allclose(air, [0.0, -(vc - OMEGA_EARTH * a), 0.0], atol=1e-9)
    np.testing.assert_allclose(corotating_air_velocity(r, v, corotate=False), -v)


def test_air_velocity_polar_orbit_vectorised():
    """Polar orbit at the equator crossing: a cross-wind omega r (~ 500 m/s) perpendicular to v."""
    a = R_EARTH + 500 * KM
    vc = math.sqrt(MU_EARTH / a)
    r = np.array([[a, 0.0, 0.0], [0.0, 0.0, a]])
    v = np.array([[0.0, 0.0, vc], [-vc, 0.0, 0.0]])
    air = corotating_air_velocity(r, v)
    np.testing.assert_allclose(air[0], [0.0, OMEGA_EARTH * a, -vc], atol=1e-9)
    np.testing.assert_allclose(air[1], [vc, 0.0, 0.0], atol=1e-9)  # over the pole: no co-rotation
    axis = np.array([0.0, math.sin(0.01), math.cos(0.01)])
    tilted = corotating_air_velocity(r[0], v[0], spin_axis=axis)
    np.testing.assert_allclose(tilted, -(v[0] - OMEGA_EARTH * np.cross(axis, r[0])), atol=1e-9)
