"""Aerodynamic pressure torque (seed 000, Eqs. 11-12): the weathervane sign, the textbook plate, both
shadow regimes of Fig. 7 against facets, the dissipative term against the exact per-facet law, and the
ARRS peak over an orbit."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from spacecraft_sim.constants import DEG, FT_LBF, MU_EARTH, R_EARTH, RPM
from spacecraft_sim.surfaces import FlatPanel, Optics, SurfaceModel, arrs_surface_model
from spacecraft_sim.torques.aerodynamic import (
    AerodynamicTorqueTable,
    aerodynamic_force_torque,
    aerodynamic_torque,
)
from tests.support.facets import (
    check_directions,
    facet_aerodynamic_torque,
    facet_force_torque,
    tessellate,
    tessellation_noise,
)

FULL = os.environ.get("SCSIM_FULL") == "1"
RHO_500 = 6.967e-13
"""kg/m^3 at 500 km, the exponential model (Vallado's table, as spacecraft_sim.atmosphere)."""
V_500 = math.sqrt(MU_EARTH / (R_EARTH + 500e3))
"""Circular speed at 500 km, 7612.6 m/s."""
Q_500 = 0.5 * 2.0 * RHO_500 * V_500**2


def flow(alpha, azimuth, V=V_500):
    """Air velocity relative to the ARRS (body frame) when it flies at angle of attack ``alpha`` above
    its spin plane (towards +y) in the direction of ``azimuth`` (from +x to -z)."""
    e_v = np.array([math.cos(alpha) * math.cos(azimuth), math.sin(alpha), -math.cos(alpha) * math.sin(azimuth)])
    return -V * e_v


def test_no_air_no_torque():
    m = arrs_surface_model()
    assert np.all(aerodynamic_torque(flow(0.1, 0.2), 0.0, m) == 0.0)
    assert np.all(aerodynamic_torque(np.zeros(3), RHO_500, m) == 0.0)
    with pytest.raises(ValueError, match="omega_body"):
        aerodynamic_torque(flow(0.1, 0.2), RHO_500, m, dissipative=True)


def test_plate_behind_the_centre_of_mass_is_a_weathervane():
    """Flying towards -y with a plate at +d y (behind the centre of mass, facing the flow), a small
    angle alpha between the velocity and -y (towards +x) gives T_z = q A d sin(alpha) cos(alpha) > 0:
    a rotation about +z turns -y towards the velocity -- restoring."""
    d, A = 1.5, 0.5 * 0.4
    m = SurfaceModel((FlatPanel(0.5, 0.4, centre=(0, d, 0), normal=(0, -1, 0), two_sided=False),), 2.0)
    for alpha in (2 * DEG, 10 * DEG, -5 * DEG):
        e_v = np.array([math.sin(alpha), -math.cos(alpha), 0.0])
        F, T = aerodynamic_force_torque(-V_500 * e_v, RHO_500, m)
        assert F == pytest.approx(-Q_500 * A * math.cos(alpha) * e_v, rel=1e-12, abs=1e-25)  # drag along the flow
        assert T == pytest.approx([0, 0, Q_500 * A * d * math.sin(alpha) * math.cos(alpha)], rel=1e-12, abs=1e-25)
        assert T[2] * alpha > 0  # restoring
        # turning the body by +T_z's sense reduces the angle between -y and the velocity
        turn = 1e-3 * np.sign(T[2])
        y_new = np.array([-math.sin(turn), math.cos(turn), 0.0])
        assert math.acos(-y_new @ e_v) < abs(alpha)


def test_flat_plate_drag_is_absorbing_whatever_its_optics():
    m = SurfaceModel((FlatPanel(0.3, 0.2, centre=(0.1, 0.2, -0.3), normal=(0, 0, 1),
                                front_optics=Optics(0, 1, 0), two_sided=False),), 2.4)
    e_v = np.array([0.3, -0.2, 0.9]) / np.linalg.norm([0.3, -0.2, 0.9])
    F, T = aerodynamic_force_torque(-V_500 * e_v, RHO_500, m)
    q = 0.5 * 2.4 * RHO_500 * V_500**2
    F_expect = -q * 0.06 * e_v[2] * e_v
    assert F == pytest.approx(F_expect, rel=1e-12, abs=1e-25)
    assert T == pytest.approx(np.cross([0.1, 0.2, -0.3], F_expect), rel=1e-12, abs=1e-25)


@pytest.mark.slow
@pytest.mark.parametrize("circular", [False, True], ids=["hexagonal", "circular"])
def test_both_shadow_regimes_agree_with_facets(circular):
    """200 flow directions, half within 15 degrees of the spin plane on either side (Fig. 7: from the
    panel side the panels shield part of the cylinder; from the other side the body shields part of the
    panels).  Tolerance as for the solar torque: 1 % of |T| + a quarter of the tessellation noise."""
    m = arrs_surface_model(circular=circular)
    dirs = check_directions(np.random.default_rng(21 + circular), 200, aerodynamic=True)
    n, k = (1_600_000, 4) if FULL else (60_000, 1)
    f = tessellate(m, n, k)
    sig = tessellation_noise(m, f, Q_500)
    rel, off = [], []
    for e_v in dirs:
        T = aerodynamic_torque(-V_500 * e_v, RHO_500, m)
        Tf = facet_aerodynamic_torque(-V_500 * e_v, RHO_500, m, facets=f)
        dT = np.linalg.norm(T - Tf)
        assert dT <= 0.01 * np.linalg.norm(T) + 0.25 * sig
        rel.append(dT / np.linalg.norm(T))
        if abs(e_v[1]) < math.sin(15 * DEG) and abs(e_v[1]) > math.sin(2 * DEG):
            free = facet_force_torque(m, e_v, Q_500, absorbing=True, facets=f, shadows=False)[1]
            off.append(np.linalg.norm(free - T) / np.linalg.norm(T))
    assert np.median(rel) < (2e-4 if FULL else 3e-3)
    assert np.median(off) > 0.05  # the shadows matter at these angles


def test_dissipative_term_is_the_first_order_of_the_exact_law():
    """Eq. (11)'s second term equals the first order in |w x r| / V of the Newtonian force on each
    element moving with w x r: against the facets' exact law at a 100 times exaggerated rate."""
    m = arrs_surface_model()
    f = tessellate(m, 150_000)
    rng = np.random.default_rng(4)
    for _ in range(4):
        e_v = rng.standard_normal(3)
        e_v /= np.linalg.norm(e_v)
        om = 30 * RPM * rng.standard_normal(3)
        u = -V_500 * e_v
        T0 = aerodynamic_torque(u, RHO_500, m)
        Td = aerodynamic_torque(u, RHO_500, m, om, dissipative=True) - T0
        # the same integrals on facets
        Td_f = (facet_aerodynamic_torque(u, RHO_500, m, om, True, facets=f)
                - facet_aerodynamic_torque(u, RHO_500, m, facets=f))
        assert np.linalg.norm(Td - Td_f) < 2e-3 * np.linalg.norm(Td)
        # the exact law: the difference is of second order (|w r| / V ~ 6e-4 here)
        Tx = (facet_aerodynamic_torque(u, RHO_500, m, om, exact=True, facets=f)
              - facet_aerodynamic_torque(u, RHO_500, m, facets=f))
        assert np.linalg.norm(Tx - Td) < 0.02 * np.linalg.norm(Td)


def test_dissipative_torque_damps_the_spin_and_is_small():
    """Seed 000: the dissipative torque is about 1e-4 of the pressure torque (here 4e-4 of the peak at
    5 degrees angle of attack); it opposes the spin."""
    m = arrs_surface_model()
    om = np.array([0.0, 3 * RPM, 0.0])
    peak = np.linalg.norm(aerodynamic_torque(flow(-5 * DEG, 0.0), RHO_500, m))
    for alpha in (0.0, 1 * DEG, 5 * DEG, -4 * DEG):
        for az in (0.0, 0.4):
            u = flow(alpha, az)
            T0 = aerodynamic_torque(u, RHO_500, m)
            Td = aerodynamic_torque(u, RHO_500, m, om, dissipative=True) - T0
            assert Td @ om < 0
            assert np.linalg.norm(Td) < 1e-3 * peak


def test_arrs_aerodynamic_torque_over_an_orbit():
    """Seed 000, Fig. 8: |T| from 0 to 3.0e-6 ft lb over an orbit, nulls when the angle of attack is
    near zero, no spin-axis component (the paper's solid-disk panels; the six real panels, partly
    shadowed by the body, give a small one that averages out over a spin, as the paper remarks).  The
    flow lies in the orbit plane; with the spin axis 5 degrees off the orbit normal (Table 1's limit)
    the angle of attack swings +-5 degrees over the orbit.
    500 km: rho = 6.967e-13 kg/m^3 (exponential model), V = 7612.6 m/s, C = 2."""
    m = arrs_surface_model()
    tilt = 5 * DEG
    spin = 3 * RPM
    n_orbit = math.sqrt(MU_EARTH / (R_EARTH + 500e3) ** 3)
    t = np.linspace(0, 2 * math.pi / n_orbit, 400)
    mags, Ty = [], []
    for tk in t:
        # velocity direction in the orbit frame, spin axis tilted by 5 degrees about the orbit x axis
        nu = n_orbit * tk
        e_orbit = np.array([-math.sin(nu), math.cos(nu), 0.0])
        # body: y along the tilted orbit normal, spinning about it
        yb = np.array([0.0, math.sin(tilt), math.cos(tilt)])
        xb0 = np.array([1.0, 0.0, 0.0])
        zb0 = np.cross(xb0, yb)
        ps = spin * tk
        xb = math.cos(ps) * xb0 - math.sin(ps) * zb0
        zb = np.cross(xb, yb)
        e_body = np.array([e_orbit @ xb, e_orbit @ yb, e_orbit @ zb])
        T = aerodynamic_torque(-V_500 * e_body, RHO_500, m)
        mags.append(np.linalg.norm(T))
        Ty.append(T[1])
    mags = np.array(mags)
    assert mags.max() == pytest.approx(3.0e-6 * FT_LBF, rel=0.03)
    assert mags.min() < 0.02 * mags.max()  # the nulls at zero angle of attack
    Ty = np.array(Ty)
    assert np.abs(Ty).max() < 0.1 * mags.max()
    assert abs(Ty.mean()) < 0.1 * np.abs(Ty).max()


def test_fast_mode_table_over_angles_of_attack():
    """The spin-cycle table over a grid of angles of attack (cubic in the angle, never across 0 where
    the panels turn their other face to the flow): within 0.5 % of the peak torque; outside the grid
    the full model answers."""
    m = arrs_surface_model()
    table = AerodynamicTorqueTable(m, np.radians(np.arange(-6.0, 6.01, 0.5)), 120)
    peak = 4.03e-6
    rng = np.random.default_rng(8)
    errs = []
    for _ in range(150):
        u = flow(math.radians(rng.uniform(-6, 6)), rng.uniform(0, 2 * math.pi))
        errs.append(np.linalg.norm(table(u, RHO_500) - aerodynamic_torque(u, RHO_500, m)))
    assert max(errs) < 5e-3 * peak
    u = flow(9 * DEG, 0.3)
    assert table(u, RHO_500) == pytest.approx(aerodynamic_torque(u, RHO_500, m), rel=1e-12, abs=1e-25)
    assert table.table.outside == 1
    assert np.all(table(np.zeros(3), RHO_500) == 0.0)
