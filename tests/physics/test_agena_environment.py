"""Environment of the Agena (seed 002): Harris-Priester, area-moment aerodynamics, solar series,
magnetic torque with compensation, and the compiled torque against the pure functions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spacecraft_sim import quaternion as quat
from spacecraft_sim.agena import AgenaPlant, table2_typical
from spacecraft_sim.agena.environment import (
    BULGE_LAG,
    EnvironmentTorque,
    OrbitEnvironment,
    SwitchOn,
    aerodynamic_torque,
    harris_priester_density,
    magnetic_torque,
    ramp_factor,
    solar_torque,
)
from spacecraft_sim.constants import FT_LBF

SUN = np.array([1.0, 0.0, 0.0])
APEX = np.array([math.cos(BULGE_LAG), math.sin(BULGE_LAG), 0.0])


def test_harris_priester_table_nodes_apex_and_antapex():
    # Montenbruck & Gill Table 3.8 at 300 km: 17.08 / 35.26 g/km^3
    assert harris_priester_density(300e3, APEX, SUN) == pytest.approx(3.526e-11, rel=1e-12, abs=0)
    assert harris_priester_density(300e3, -APEX, SUN) == pytest.approx(1.708e-11, rel=1e-12, abs=0)
    # 90 deg from the apex: cos^n(45 deg) = 2^(-n/2)
    side = np.array([-math.sin(BULGE_LAG), math.cos(BULGE_LAG), 0.0])
    for n in (2.0, 6.0):
        blend = 1.708e-11 + (3.526e-11 - 1.708e-11) * 2.0 ** (-n / 2)
        assert harris_priester_density(300e3, side, SUN, n) == pytest.approx(blend, rel=1e-12, abs=0)


def test_harris_priester_is_exponential_between_nodes():
    """Halfway between 500 and 520 km the density is the geometric mean of the nodes."""
    assert harris_priester_density(510e3, -APEX, SUN) == pytest.approx(math.sqrt(3.916e-13 * 2.819e-13),
                                                                       rel=1e-12, abs=0)
    h = np.linspace(100e3, 1000e3, 4001)
    rho = harris_priester_density(h, -APEX, SUN)
    assert np.all(np.diff(rho) < 0)
    with pytest.raises(ValueError):
        harris_priester_density(1001e3, APEX, SUN)


def test_aerodynamic_torque_of_area_moments():
    """Flow along -x: M = 1/2 C_D rho V^2 a x (-x) = 1/2 C_D rho V^2 (0, -a_z, a_y)."""
    a = np.array([1000.0, 60.0, 600.0]) * 0.3048**3
    rho, v = 2e-12, 7600.0
    m = aerodynamic_torque(a, [-v, 0.0, 0.0], rho, 2.0)
    q = rho * v * v
    assert m == pytest.approx([0.0, -q * a[2], q * a[1]], rel=1e-13)


def test_solar_series_table2_at_quarter_orbits():
    """Table 2 at w0 t = 0 and pi/2 (hand evaluation of the printed series)."""
    c = table2_typical(300)
    w0 = c.orbit.mean_motion
    unit = 1e-5 * FT_LBF
    m0 = solar_torque(c.solar, w0, 0.0)
    assert m0 == pytest.approx(np.array([1.2 - 15 - 3 - 0.5, -2 - 1.5 - 10 + 0.8, 0.8 + 3 - 0.2]) * unit, rel=1e-12)
    m1 = solar_torque(c.solar, w0, 0.5 * math.pi / w0)
    assert m1 == pytest.approx(np.array([1.2 + 3 - 5, -2 + 10 + 12, 0.8 - 3]) * unit, rel=1e-12, abs=1e-18)


def test_magnetic_torque_with_compensation_cancels():
    m = np.array([5.4, 5.4, 5.4])
    b = np.array([2e-5, -1e-5, 3e-5])
    assert magnetic_torque(m, np.zeros(3), b) == pytest.approx(np.cross(m, b), rel=1e-14)
    assert np.all(magnetic_torque(m, -m, b) == 0.0)


def test_compiled_environment_torque_equals_pure_functions():
    craft = table2_typical(300)
    plant = AgenaPlant(craft)
    env = OrbitEnvironment.build(plant, 1200.0, 5.0, field="dipole")
    rng = np.random.default_rng(2)
    x = np.stack([np.concatenate([quat.normalize([1, *rng.normal(0, 0.05, 3)]), np.zeros(5)]) for _ in range(3)])
    moments = rng.normal(0, 5, (3, 3))
    areas = rng.normal(0, 20, (3, 3))
    tq = EnvironmentTorque(craft, env, magnetic_moment=moments, area_moment=areas, compensating_moment=[1.0, -2.0, 0.5])
    for t in (0.0, 505.0, 775.0):  # grid times (between them the table is interpolated linearly)
        assert tq(t, x) == pytest.approx(tq.reference(t, x), rel=1e-12, abs=1e-18)


def test_ramp_is_a_raised_cosine_with_zero_rate_at_both_ends():
    """The switch-on of the compensating moment (controller.ramp): 0 before t_on, (1 - cos(pi u)) / 2
    for u = (t - t_on) / T in [0, 1] -- 1/2 at mid-ramp, sin^2(pi/8) at a quarter --, 1 after; its
    rate is zero at both ends (a half-sine pulse, no step in the torque's rate); T = 0: a step."""
    t_on, T = 1000.0, 600.0
    assert ramp_factor(999.9, t_on, T) == 0.0 and ramp_factor(t_on, t_on, T) == 0.0
    assert ramp_factor(t_on + 0.5 * T, t_on, T) == pytest.approx(0.5, abs=1e-15)
    assert ramp_factor(t_on + 0.25 * T, t_on, T) == pytest.approx(math.sin(math.pi / 8) ** 2, rel=1e-14)
    assert ramp_factor(t_on + T, t_on, T) == 1.0 and ramp_factor(1e9, t_on, T) == 1.0
    h = 1e-3
    assert abs(ramp_factor(t_on + h, t_on, T) - ramp_factor(t_on, t_on, T)) / h < 1e-7  # O(h) slope ~ 0
    assert abs(ramp_factor(t_on + T, t_on, T) - ramp_factor(t_on + T - h, t_on, T)) / h < 1e-7
    mid = (ramp_factor(t_on + 0.5 * T + h, t_on, T) - ramp_factor(t_on + 0.5 * T - h, t_on, T)) / (2 * h)
    assert mid == pytest.approx(math.pi / (2 * T), rel=1e-6)  # the peak rate of the half-sine
    assert ramp_factor(t_on - 1e-9, t_on, 0.0) == 0.0 and ramp_factor(t_on, t_on, 0.0) == 1.0


def test_ramped_compensating_moment_scales_its_torque_only():
    """With a ramp, the torque is the uncompensated one plus the ramp's share of the compensating
    moment's m x B (the magnetic torque is linear in the moment), in the compiled and pure paths."""
    craft = table2_typical(500)
    plant = AgenaPlant(craft)
    env = OrbitEnvironment.build(plant, 1200.0, 5.0, field="dipole")
    x = plant.nominal_state()[None, :]
    comp = np.array([3.0, -4.0, 2.0])
    off = EnvironmentTorque(craft, env)
    full = EnvironmentTorque(craft, env, compensating_moment=comp)
    ramped = EnvironmentTorque(craft, env, compensating_moment=comp, ramp=(200.0, 600.0))
    for t in (100.0, 200.0, 350.0, 500.0, 800.0, 1000.0):
        f = ramp_factor(t, 200.0, 600.0)
        expect = off(t, x) + f * (full(t, x) - off(t, x))
        assert ramped(t, x) == pytest.approx(expect, rel=1e-12, abs=1e-20)
        assert ramped.reference(t, x) == pytest.approx(expect, rel=1e-12, abs=1e-20)


def test_switch_on_pulses_are_half_overlapping_and_sum_to_one_inside():
    """K sin^2 pulses of width 2 span / K every span / K: sin^2 + cos^2 = 1 wherever two overlap, so
    their sum is 1 over [t_on + span/K, t_on + span], each pulse peaks (1) at its centre and is zero at
    its edges; the constant moment's column is the ramp's."""
    k, span, t_on = 4, 6000.0, 500.0
    sw = SwitchOn(t_on, 600.0, k, span)
    assert sw.size == 3 + 3 * k
    for t in np.linspace(t_on + span / k, t_on + span, 17):
        g = sw.basis(t)
        assert g[0, 3::3].sum() == pytest.approx(1.0, abs=1e-12)
        assert g[1, 4::3].sum() == pytest.approx(1.0, abs=1e-12) and np.all(g[1, 3::3] == 0.0)
        assert np.allclose(g[:, 0:3], np.eye(3) * ramp_factor(t, t_on, 600.0), rtol=0, atol=0)
    for i in range(k):
        centre = t_on + (i + 1) * span / k
        assert sw.basis(centre)[2, 5 + 3 * i] == pytest.approx(1.0, abs=1e-15)
    assert np.all(sw.basis(t_on)[:, 3:] == 0.0) and np.all(sw.basis(t_on + span * (1 + 1 / k))[:, 3:] == 0.0)
    theta = np.arange(sw.size, dtype=float)
    assert sw.moment(t_on + 1e5, theta) == pytest.approx(theta[0:3], rel=0, abs=0)  # after: the moment alone


def test_orbit_environment_magnitudes():
    """300 nmi, polar: air speed ~7.6 km/s nearly along -X0 with the Earth's rotation across it
    (<= 0.5 km/s); the field at 556 km is 20-55 uT; the Harris-Priester density lies between the
    antapex and apex values of the heights flown."""
    plant = AgenaPlant(table2_typical(300))
    env = OrbitEnvironment.build(plant, plant.craft.orbit.period, 20.0)
    speed = np.linalg.norm(env.air_orbit, axis=1)
    assert np.all((speed > 7.0e3) & (speed < 8.2e3))
    assert np.all(env.air_orbit[:, 0] < -0.99 * speed)
    b = np.linalg.norm(env.b_orbit, axis=1)
    assert b.min() > 18e-6 and b.max() < 56e-6
    assert env.density.min() > 0.5 * 1.488e-13 and env.density.max() < 1.005e-12 * 2
