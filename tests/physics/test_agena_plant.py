"""Agena CMG plant (seed 002, first paper, Eqs. 1-13): parameters, conservation laws, rest."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from spacecraft_sim import quaternion as quat
from spacecraft_sim.agena import AgenaPlant, table1_agena_a, table2_typical, table3_agena_b
from spacecraft_sim.constants import DEG, FT_LBF, GAUSS, SLUG_FT2
from spacecraft_sim.dynamics import rk4_step


def circular(craft):
    return craft.with_(orbit=replace(craft.orbit, e=0.0))


def test_tables_in_si():
    c2 = table2_typical(300)
    assert np.diag(c2.inertia) == pytest.approx(np.array([7300, 8300, 1400]) * SLUG_FT2, rel=1e-12)
    # 0.0004 ft-lb/oersted = 5423 UPC (the paper's own conversion); 1 UPC = 1e-3 A m^2
    assert c2.magnetic_moment == pytest.approx([5.423] * 3, rel=2e-4)
    assert c2.magnetic_moment[0] == pytest.approx(0.0004 * FT_LBF / GAUSS, rel=1e-12)
    assert c2.orbit.a - 6378137.0 == pytest.approx(300 * 1852.0)
    # Table 2 pitch solar series: sin(2 w0 t) carries -2 - 6 (both printed terms)
    assert c2.solar.sin[1, 1] == pytest.approx(-8e-5 * FT_LBF, rel=1e-12)
    c3 = table3_agena_b()
    assert c3.inertia[0, 1] == pytest.approx(-100 * SLUG_FT2) and c3.inertia[1, 2] == pytest.approx(-260 * SLUG_FT2)
    assert [c.beta / DEG for c in c3.cmgs] == pytest.approx([22, 22, 38, 38])
    assert table3_agena_b("total").cmgs[2].tau == pytest.approx(-6.8e-4 * FT_LBF)
    w0, cmg = c3.orbit.mean_motion, c3.cmgs[2]
    assert cmg.tau == pytest.approx(-6.8e-4 * FT_LBF - w0 * cmg.h * math.sin(cmg.beta))
    # Table 3's m_x = 5.1e-4 ft-lb/Oe is "6900 UPC"
    assert c3.magnetic_moment[0] == pytest.approx(6.9, rel=3e-3)  # printed to 2 figures
    # Tables 1 and 3: omega_0 = 0.0011 rad/s
    assert table1_agena_a().orbit.mean_motion == pytest.approx(0.0011, rel=1e-12)


@pytest.mark.parametrize("craft", [table2_typical(300), table3_agena_b()], ids=["table2", "table3"])
def test_compiled_derivative_equals_numpy_reference(craft):
    plant = AgenaPlant(craft)
    rng = np.random.default_rng(3)
    x = np.concatenate([quat.normalize(rng.normal(size=4)), rng.normal(0, 2e-3, 3), rng.normal(0, 0.2, plant.n_cmg)])
    torque = rng.normal(0, 1e-4, 3)
    tau = rng.normal(0, 1e-3, plant.n_cmg)
    fast = plant.derivative(1234.5, x, torque, tau)
    ref = plant.derivative_numpy(1234.5, x, torque, tau)
    assert np.abs(fast - ref).max() <= 1e-14 * np.abs(ref).max()
    x2 = np.concatenate([quat.normalize(rng.normal(size=4)), rng.normal(0, 2e-3, 3), rng.normal(0, 0.2, plant.n_cmg)])
    both = plant.derivative(1234.5, np.stack([x, x2]), torque, tau)  # a batch = the rows one by one
    assert np.array_equal(both[0], fast) and np.array_equal(both[1], plant.derivative(1234.5, x2, torque, tau))
    # the batched quaternion kinematics is the project's quaternion.derivative
    from spacecraft_sim.agena.plant import quaternion_rates
    assert np.allclose(quaternion_rates(x[:4], x[4:7]), quat.derivative(x[:4], x[4:7]), rtol=0, atol=1e-18)


def test_gimbal_equation_is_eq12():
    """Eq. (10) with Eq. (11) reduces to the paper's Eq. (12): D s' + K s = tau - w_y h s(phi) +- w_z h c(phi)."""
    plant = AgenaPlant(table2_typical(300))
    x = plant.nominal_state()
    x[4:7] = [1e-4, -1.2e-3, 3e-4]
    x[7:] = [0.05, -0.03]
    tau = np.array([1e-3, -2e-3])
    sd = plant.gimbal_rates(0.0, x, tau)
    h, d = plant.h[0], plant.damping[0]
    phi = plant.beta - x[7:]
    expected = (tau - x[5] * h * np.sin(phi) + np.array([1, -1]) * x[6] * h * np.cos(phi)) / d
    assert sd == pytest.approx(expected, rel=1e-13)


def test_free_body_conserves_momentum_and_dissipates_by_damping():
    """No orbit, no external torque: total momentum C (I w + sum H_i) is constant (internal gimbal
    torques), and E = w.I.w/2 + sum(K s^2/2 - tau s) falls exactly by the damper work sum D s'^2."""
    craft = table2_typical(300)
    craft = craft.with_(cmgs=tuple(replace(c, spring=0.02) for c in craft.cmgs))
    plant = AgenaPlant(craft, orbit=False)
    rng = np.random.default_rng(7)
    x = np.concatenate([quat.normalize(rng.normal(size=4)), rng.normal(0, 2e-3, 3), rng.normal(0, 0.2, 2)])
    aug = np.concatenate([x, [0.0]])

    def f(t, y):
        xd = plant.derivative(t, y[:-1])
        return np.concatenate([xd, [np.sum(plant.damping * xd[7:] ** 2)]])

    h0, e0 = plant.total_momentum(x), plant.storage_function(x)
    for k in range(4000):
        aug = rk4_step(f, k * 0.5, aug, 0.5)
    x = aug[:-1]
    dissipated = aug[-1]
    assert np.linalg.norm(plant.total_momentum(x) - h0) <= 1e-12 * np.linalg.norm(h0)
    assert dissipated > 0.02 * abs(e0)  # the dampers did real work (5 % of E here)
    # measured: 1.3e-12
    assert plant.storage_function(x) + dissipated == pytest.approx(e0, rel=1e-11, abs=1e-11 * abs(e0))


@pytest.mark.parametrize("craft", [table1_agena_a(), circular(table2_typical(300))], ids=["table1", "table2"])
def test_undisturbed_circular_orbit_stays_at_rest(craft):
    """Body on the orbit axes, gimbals at null, Eq. (13) commands: no motion (< 1e-13 deg, 30 orbits;
    achieved: 0 and 3e-15 deg, rounding)."""
    plant = AgenaPlant(craft)
    h = 20.0
    n = math.ceil(30 * craft.orbit.period / h)
    _, xs = plant.propagate(0.0, plant.nominal_state(), h, n, every=50)
    assert np.degrees(np.abs(plant.angles(xs)).max()) < 1e-13
    assert np.degrees(np.abs(xs[:, 7:]).max()) < 1e-13


def test_eccentric_orbit_frame_rate_is_eq8():
    """The orbit frame turns at nu' = w0 (1 + e cos nu)^2 / (1 - e^2)^1.5 (Eq. 8); its first-order form
    w0 (1 + 2 e cos w0 t) holds to O(e^2); k/r^3 = nu'^2 / (1 + e cos nu) (Eq. 9)."""
    plant = AgenaPlant(table2_typical(300))
    e, w0 = 0.005, plant.omega0
    t = np.linspace(0, plant.craft.orbit.period, 4001)
    nu, nudot, r = plant.orbit_states(t)
    num = np.gradient(np.unwrap(nu), t, edge_order=2)
    assert np.abs(num - nudot).max() < 1e-6 * w0
    assert np.abs(nudot - w0 * (1 + 2 * e * np.cos(w0 * t))).max() < 5 * e**2 * w0
    mu = plant.mu
    assert mu / r**3 == pytest.approx(nudot**2 / (1 + e * np.cos(nu)), rel=1e-12)


def test_angles_round_trip():
    plant = AgenaPlant(table2_typical(300))
    x = plant.state_from_angles(0.0, 0.02, -0.03, 0.04)
    assert plant.angles(x) == pytest.approx([0.02, -0.03, 0.04], abs=1e-15)


def test_table3_four_cmgs_with_products_of_inertia_settle():
    """Agena B undisturbed (circular orbit): the unequal vees and products of inertia give a steady
    offset state; the four dampers bring it to rest (rates < 1e-4 of the orbit rate after 10 orbits)."""
    plant = AgenaPlant(table3_agena_b())
    h = 20.0
    n = round(10 * plant.craft.orbit.period / h)
    _, xs = plant.propagate(0.0, plant.nominal_state(), h, n, every=n)
    x = xs[-1]
    rates = plant.derivative(n * h, x)
    assert np.abs(plant.gimbal_rates(n * h, x)).max() < 1e-4 * plant.omega0
    assert np.abs(rates[4:7]).max() < 1e-6 * plant.omega0  # body rate constant (= orbit rate)
    assert np.abs(np.degrees(plant.angles(x))).max() < 10.0
