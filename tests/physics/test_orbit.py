"""Two-body orbit: textbook case, conservation laws, closed forms, J2 secular drift."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from spacecraft_sim.constants import DEG, MU_EARTH, R_EARTH
from spacecraft_sim.orbit import (
    KeplerElements,
    circular,
    elements_to_state,
    j2_secular_rates,
    period,
    propagate,
    solve_kepler,
)

MU_VALLADO = 398600.4418e9  # m^3/s^2, the value Vallado's examples use
SIDEREAL_YEAR_RATE = 2.0 * math.pi / (365.2422 * 86400.0)  # rad/s, sun-synchronous node rate


def test_vallado_example_2_6_coe2rv():
    """Vallado, Fundamentals of Astrodynamics and Applications, 4th ed., Example 2-6 (COE2RV).

    p = 11067.790 km, e = 0.83285, i = 87.87 deg, raan = 227.89 deg, argp = 53.38 deg,
    nu = 92.335 deg  ->  r = (6525.368, 6861.532, 6449.119) km,
    v = (4.902279, 5.533140, -1.975710) km/s (printed to 1 m and 1 mm/s).
    """
    p, e = 11067.790e3, 0.83285
    el = KeplerElements(p / (1 - e * e), e, 87.87 * DEG, 227.89 * DEG, 53.38 * DEG, 92.335 * DEG)
    r, v = elements_to_state(el, MU_VALLADO)
    np.testing.assert_allclose(r, [6525.368e3, 6861.532e3, 6449.119e3], atol=1.0)  # 1 m
    np.testing.assert_allclose(v, [4902.279, 5533.140, -1975.710], atol=1e-3)  # 1 mm/s


def test_propagate_at_epoch_equals_elements_to_state():
    el = KeplerElements(9000e3, 0.3, 40 * DEG, 10 * DEG, 70 * DEG, 200 * DEG)
    r0, v0 = elements_to_state(el)
    r, v = propagate(el, 0.0)
    np.testing.assert_allclose(r, r0, rtol=0, atol=2e-8)  # measured: 2.6e-9 m (1 ulp of 1.5e6 m)
    np.testing.assert_allclose(v, v0, rtol=0, atol=1e-11)  # measured: 1.4e-12 m/s
    rs, vs = propagate(el, np.array([0.0, 1.0]))
    assert rs.shape == (2, 3) and vs.shape == (2, 3)


@pytest.mark.parametrize("e", [0.0, 0.01, 0.3, 0.7, 0.95])
def test_energy_and_angular_momentum_conserved(e):
    el = KeplerElements(12000e3, e, 63.4 * DEG, 30 * DEG, 270 * DEG, 0.5)
    t = np.linspace(0.0, 5.0 * period(el), 4001)
    r, v = propagate(el, t)
    energy = 0.5 * np.sum(v * v, axis=1) - MU_EARTH / np.linalg.norm(r, axis=1)
    h = np.cross(r, v)
    # measured: energy 0.9-5.8e-15 relative up to e = 0.7, 1.7e-13 at e = 0.95 (v^2/2 - mu/r cancels
    # at perigee); momentum <= 2.7e-15; |h| against sqrt(mu p) <= 4.6e-16
    energy_tol = 2e-12 if e > 0.9 else 6e-14
    assert np.max(np.abs(energy - (-MU_EARTH / (2 * el.a)))) < energy_tol * MU_EARTH / (2 * el.a)
    assert np.max(np.linalg.norm(h - h[0], axis=1)) < 3e-14 * np.linalg.norm(h[0])
    # h = sqrt(mu p)
    assert abs(np.linalg.norm(h[0]) - math.sqrt(MU_EARTH * el.a * (1 - e * e))) < 5e-15 * np.linalg.norm(h[0])


def test_period_returns_the_state():
    el = KeplerElements(8000e3, 0.2, 98 * DEG, 45 * DEG, 10 * DEG, 1.0)
    tp = period(el)
    assert tp == pytest.approx(2 * math.pi * math.sqrt(el.a**3 / MU_EARTH), rel=1e-15)
    r, v = propagate(el, np.array([0.0, tp, 10 * tp]))
    assert np.max(np.linalg.norm(r - r[0], axis=1)) < 2e-7  # measured: 1.6e-8 m after 10 revolutions
    assert np.max(np.linalg.norm(v - v[0], axis=1)) < 2e-10  # measured: 1.6e-11 m/s


def test_circular_speed_and_radius():
    el = circular(500e3, 97.38 * DEG, 45 * DEG, 187 * DEG)
    assert el.a == R_EARTH + 500e3
    r, v = propagate(el, np.linspace(0, period(el), 500))
    rn, vn = np.linalg.norm(r, axis=1), np.linalg.norm(v, axis=1)
    np.testing.assert_allclose(rn, el.a, rtol=1e-13)
    np.testing.assert_allclose(vn, math.sqrt(MU_EARTH / el.a), rtol=1e-13)  # 7612.6 m/s
    np.testing.assert_allclose(np.sum(r * v, axis=1), 0.0, atol=1e-12 * el.a * vn[0])
    assert period(el) / 60 == pytest.approx(94.62, abs=0.01)  # min


def test_matches_numerical_integration():
    """Kepler solution vs a DOP853 integration of r'' = -mu r / |r|^3 over two revolutions."""
    el = KeplerElements(7500e3, 0.1, 51.6 * DEG, 120 * DEG, 30 * DEG, 0.3)
    r0, v0 = elements_to_state(el)
    t_end = 2 * period(el)

    def rhs(_t, y):
        r = y[:3]
        return np.concatenate((y[3:], -MU_EARTH * r / np.linalg.norm(r) ** 3))

    t = np.linspace(0, t_end, 50)
    sol = solve_ivp(
        rhs, (0, t_end), np.concatenate((r0, v0)), method="DOP853", rtol=1e-12, atol=1e-6, t_eval=t
    )
    r, v = propagate(el, t)
    assert np.max(np.linalg.norm(sol.y[:3].T - r, axis=1)) < 0.05  # 5 cm
    assert np.max(np.linalg.norm(sol.y[3:].T - v, axis=1)) < 1e-4


def test_kepler_equation_machine_precision():
    m = np.linspace(-20.0, 20.0, 4001)
    for e in (0.0, 0.1, 0.5, 0.9, 0.99, 0.999):
        big_e = solve_kepler(m, e)
        assert np.max(np.abs(big_e - e * np.sin(big_e) - m)) < 1e-13


def test_rejects_non_elliptic():
    for e in (1.0, 1.5, -0.1):
        with pytest.raises(ValueError):
            propagate(KeplerElements(7000e3, e, 0, 0, 0, 0), 0.0)
    with pytest.raises(ValueError):
        elements_to_state(KeplerElements(-7000e3, 0.5, 0, 0, 0, 0))


def test_arrs_orbit_is_sun_synchronous():
    """Seed 000 Table 1: 500 km circular at 97.38 deg.  The J2 node rate equals the sun's mean
    rate (360 deg per 365.2422 d) within 0.5 %; the 97.83 deg printed in the text would not be."""
    raan_dot, _, _ = j2_secular_rates(circular(500e3, 97.38 * DEG, 45 * DEG))
    assert raan_dot == pytest.approx(SIDEREAL_YEAR_RATE, rel=5e-3)
    raan_dot_typo, _, _ = j2_secular_rates(circular(500e3, 97.83 * DEG, 45 * DEG))
    assert abs(raan_dot_typo / SIDEREAL_YEAR_RATE - 1) > 0.05


def test_j2_option_drifts_the_node():
    el = circular(500e3, 97.38 * DEG, 45 * DEG)
    raan_dot, _, _ = j2_secular_rates(el)
    day = 86400.0
    r, v = propagate(el, np.array([0.0, day]), j2=True)
    h = np.cross(r, v)
    # ascending node from h = |h| (sin i sin raan, -sin i cos raan, cos i)
    node = np.degrees(np.arctan2(h[:, 0], -h[:, 1]))
    assert node[0] == pytest.approx(45.0, abs=1e-9)
    assert node[1] - node[0] == pytest.approx(np.degrees(raan_dot * day), abs=1e-9)
    # the shape is still Keplerian: energy unchanged
    energy = 0.5 * np.sum(v * v, axis=1) - MU_EARTH / np.linalg.norm(r, axis=1)
    np.testing.assert_allclose(energy, -MU_EARTH / (2 * el.a), rtol=1e-13)
