"""Solar radiation pressure torque (seed 000, Eqs. 6-8): textbook plates, symmetric bodies, the paper's
panel closed form, the circular wall's closed form, shadows against an independent facet model, the
ARRS magnitude and the fast mode (one spin cycle tabulated) over an orbit."""

from __future__ import annotations

import math
import os
import time

import numpy as np
import pytest

from spacecraft_sim.constants import DEG, FT, FT_LBF, LBF, MINUTE, RPM
from spacecraft_sim.surfaces import (
    Cylinder,
    Disk,
    FlatPanel,
    Optics,
    PanelRing,
    SurfaceModel,
    arrs_surface_model,
)
from spacecraft_sim.torques.solar_pressure import (
    SolarTorqueTable,
    solar_pressure_force_torque,
    solar_pressure_torque,
)
from tests.support.facets import (
    check_directions,
    facet_force_torque,
    facet_solar_pressure_torque,
    tessellate,
    tessellation_noise,
)

P_PAPER = 1e-7 * LBF / FT**2
"""Seed 000's radiation pressure, 1e-7 lb/ft^2 = 4.788e-6 Pa."""
FULL = os.environ.get("SCSIM_FULL") == "1"

MIXED = [Optics(1.0, 0.0, 0.0), Optics(0.0, 1.0, 0.0), Optics(0.0, 0.0, 1.0), Optics(0.55, 0.3, 0.15)]


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def sun(elevation, azimuth):
    """Sun direction in the ARRS body frame: elevation above the spin plane, azimuth from +x to -z."""
    return np.array([math.cos(elevation) * math.cos(azimuth), math.sin(elevation),
                     -math.cos(elevation) * math.sin(azimuth)])


# ------------------------------------------------------------------------------------------------
# textbook cases
# ------------------------------------------------------------------------------------------------


def test_radiation_pressure_of_the_paper():
    assert P_PAPER == pytest.approx(4.788e-6, rel=1e-3)


@pytest.mark.parametrize("optics", MIXED, ids=["absorbing", "specular", "diffuse", "mixed"])
def test_flat_plate_gets_the_textbook_force_and_torque(optics):
    """Absorbing: F = -P A cos(a) s; specular: F = -2 P A cos^2(a) n; diffuse: -P A cos(a) (s + 2/3 n);
    the torque is r x F about the centre of mass (the plate's centre at r)."""
    n = unit([0.3, 0.9, -0.2])
    r = np.array([0.2, -0.5, 0.7])
    plate = SurfaceModel((FlatPanel(0.4, 0.3, centre=r, normal=n, front_optics=optics, two_sided=False),))
    A = 0.4 * 0.3
    rng = np.random.default_rng(1)
    for _ in range(20):
        s = unit(rng.standard_normal(3))
        c = float(n @ s)
        if c <= 0:
            s, c = -s, -c
        F_expect = -P_PAPER * A * c * ((1 - optics.specular) * s
                                       + (2 * optics.specular * c + 2 / 3 * optics.diffuse) * n)
        F, T = solar_pressure_force_torque(s, P_PAPER, plate)
        assert F == pytest.approx(F_expect, rel=1e-12, abs=1e-24)
        assert T == pytest.approx(np.cross(r, F_expect), rel=1e-12, abs=1e-24)
        Ff, Tf = facet_force_torque(plate, s, P_PAPER, n_facets=2000)
        assert Ff == pytest.approx(F_expect, rel=5e-13, abs=0)  # measured: 5.2e-14 (worst component)
        # (approx's default abs=1e-12 is 1e-5 of 1e-7 N)
        assert Tf == pytest.approx(np.cross(r, F_expect), rel=5e-13, abs=0)
        # one-sided: nothing from behind
        assert np.all(solar_pressure_torque(-s, P_PAPER, plate) == 0.0)


def test_eclipse_gives_no_torque():
    m = arrs_surface_model()
    assert np.all(solar_pressure_torque(sun(0.7, 0.3), 0.0, m) == 0.0)
    assert np.all(SolarTorqueTable(m, 0.7, 16)(sun(0.7, 0.3), 0.0) == 0.0)


@pytest.mark.parametrize("sides", [0, 6, 8])
def test_closed_symmetric_body_at_the_centre_of_mass_feels_no_torque(sides):
    """A closed cylinder centred at the centre of mass: central symmetry cancels the torque of every
    optics law (absorbed: Int r (n.s) = V s / 2 over the lit half of a closed surface; reflected: n x r
    cancels in pairs on the wall and integrates to zero on each cap)."""
    rng = np.random.default_rng(sides)
    for optics in MIXED:
        body = SurfaceModel((Cylinder(0.7, 1.3, axis=unit([0.2, 1.0, 0.1]), sides=sides, optics=optics),))
        for _ in range(25):
            s = unit(rng.standard_normal(3))
            F, T = solar_pressure_force_torque(s, P_PAPER, body)
            assert np.linalg.norm(T) < 1e-15 * P_PAPER * 10.0
            assert np.linalg.norm(F) > 0.5 * P_PAPER  # it does push


def test_papers_panel_closed_form_eq_6_to_8():
    """Seed 000: for panels of total area S at L2 facing +y, always fully lit,
    m+ = (-c0 b0 L2 S, 0, a0 b0 L2 S), m- = 0, and T = P [(1 - eps0) m+ + eps0 m-]."""
    eps0, L2 = 0.35, 0.62
    ring = PanelRing(0.6, 0.5, 0.9, centre=(0, L2, 0), front_optics=Optics.from_reflection_coefficient(eps0))
    m = SurfaceModel((ring,))
    S = ring.area
    for el, az in [(0.3, 0.1), (0.8, 2.0), (1.2, -0.7)]:
        a0, b0, c0 = sun(el, az)
        m_plus = np.array([-c0 * b0 * L2 * S, 0.0, a0 * b0 * L2 * S])
        # abs: 1e-14 of the 1.5e-6 N m torque, for its zero y component (approx's default abs=1e-12
        # would make rel=1e-12 a 7e-6 tolerance here)
        want = P_PAPER * (1 - eps0) * m_plus
        assert solar_pressure_torque(sun(el, az), P_PAPER, m) == pytest.approx(want, rel=1e-12, abs=1e-20)


@pytest.mark.parametrize("yc", [0.0, -0.4, 0.25])
def test_unshadowed_circular_wall_in_closed_form(yc):
    """The paper's cylinder integrals without shadows (Phi1, Phi2 = phi_s -/+ pi/2, full length):
    absorbing  T = P sigma R L [(pi/2) R s_a - 2 sigma y_c] (a x h),
    specular   T = P (8/3) R L y_c sigma^2 (h x a),
    with sigma = |s_h|, h = s_h / sigma, for a wall of radius R, length L centred at y_c on the axis."""
    R, L = 0.6, 1.1
    a = np.array([0.0, 1.0, 0.0])
    for el, az in [(0.4, 0.3), (-0.9, 2.5), (0.05, -1.0)]:
        s = sun(el, az)
        sa, sh = s[1], s - s[1] * a
        sig = np.linalg.norm(sh)
        h = sh / sig
        wall = SurfaceModel((Cylinder(R, L, centre=(0, yc, 0), caps=False, optics=Optics(1, 0, 0)),))
        expect = P_PAPER * sig * R * L * (0.5 * math.pi * R * sa - 2 * sig * yc) * np.cross(a, h)
        assert solar_pressure_torque(s, P_PAPER, wall) == pytest.approx(expect, rel=1e-12, abs=1e-12 * P_PAPER)
        wall = SurfaceModel((Cylinder(R, L, centre=(0, yc, 0), caps=False, optics=Optics(0, 1, 0)),))
        expect = P_PAPER * 8 / 3 * R * L * yc * sig**2 * np.cross(h, a)
        assert solar_pressure_torque(s, P_PAPER, wall) == pytest.approx(expect, rel=1e-12, abs=1e-12 * P_PAPER)


def test_two_round_parts_are_left_to_the_facets():
    m = SurfaceModel((Cylinder(0.5, 1.0), Disk(0.3, centre=(0, 1.0, 0))))
    with pytest.raises(NotImplementedError, match="facets"):
        solar_pressure_torque(sun(0.5, 0.5), P_PAPER, m)
    assert np.linalg.norm(facet_solar_pressure_torque(sun(0.5, 0.5), P_PAPER, m, n_facets=5000)) >= 0.0


# ------------------------------------------------------------------------------------------------
# against the facets
# ------------------------------------------------------------------------------------------------


def _compare(model, directions, n_facets, samples, pressure=P_PAPER):
    """max over directions of |dT| / (1 % |T| + noise / 4): <= 1 passes.

    ``noise`` (tessellation_noise) is an upper estimate of one standard deviation of the facet model's
    error from facets straddling shadow edges (all face edges counted as shadow edges, the largest
    lever arm); the errors measured on the ARRS stay below 0.12 noise, so noise / 4 leaves a margin
    of two, and the 1 % term covers the rest."""
    f = tessellate(model, n_facets, samples)
    sig = tessellation_noise(model, f, pressure)
    worst, rel = 0.0, []
    for s in directions:
        T = solar_pressure_torque(s, pressure, model)
        Tf = facet_force_torque(model, s, pressure, facets=f)[1]
        e = float(np.linalg.norm(T - Tf))
        worst = max(worst, e / (0.01 * np.linalg.norm(T) + 0.25 * sig))
        rel.append(e / np.linalg.norm(T))
    return worst, float(np.median(rel)), f


@pytest.mark.slow
@pytest.mark.parametrize("circular", [False, True], ids=["hexagonal", "circular"])
def test_closed_form_agrees_with_facets(circular):
    """200 sun directions (half on the panel side, where the panels shade the cylinder); the full check
    (SCSIM_FULL=1) uses 1.6 million facets with 4 shadow samples each instead of 60 000 x 1."""
    m = arrs_surface_model(circular=circular)
    dirs = check_directions(np.random.default_rng(11 + circular), 200)
    n, k = (1_600_000, 4) if FULL else (60_000, 1)
    worst, med, f = _compare(m, dirs, n, k)
    assert worst <= 1.0
    assert med < (2e-4 if FULL else 2e-3)
    # the shaded directions do exercise the shadows: without them the torque is off by more than 5 %
    shaded = dirs[:100]
    off = [np.linalg.norm(facet_force_torque(m, s, P_PAPER, facets=f, shadows=False)[1]
                          - solar_pressure_torque(s, P_PAPER, m)) / np.linalg.norm(solar_pressure_torque(s, P_PAPER, m))
           for s in shaded]
    assert np.median(off) > 0.05


@pytest.mark.parametrize(
    "model",
    [
        SurfaceModel((Cylinder(0.75, 1.2, sides=6, optics=MIXED[3]),
                      PanelRing(0.65, 0.6, 0.9, centre=(0, 0.6, 0), tilt=20 * DEG, front_optics=MIXED[1],
                                back_optics=MIXED[2]))),
        SurfaceModel((Cylinder(0.7, 1.0, centre=(0, -0.1, 0), optics=MIXED[3], cap_optics=MIXED[1]),
                      PanelRing(0.7, 0.5, 0.8, centre=(0, 0.4, 0), tilt=-15 * DEG, phase=0.2,
                                front_optics=MIXED[2], back_optics=MIXED[0]))),
        SurfaceModel((Cylinder(0.5, 1.0, centre=(0.05, 0, 0.02), sides=6, optics=MIXED[3]),
                      Disk(0.6, centre=(0, 0.9, 0), normal=(0.2, 1, 0.1), optics=MIXED[2]),
                      FlatPanel(0.4, 1.5, centre=(0, 0, 1.3), normal=(0, 0, 1), width_direction=(1, 0, 0),
                                front_optics=MIXED[1]),
                      FlatPanel(0.3, 0.3, centre=(0.9, -0.3, 0), normal=(1, 1, 0), two_sided=False))),
        SurfaceModel((Cylinder(0.5, 1.2, centre=(0, 0, 0.1), optics=MIXED[3]),
                      FlatPanel(0.4, 1.5, centre=(0, 0.5, 1.1), normal=(0, 1, 0.3), front_optics=MIXED[1]),
                      FlatPanel(0.3, 0.8, centre=(0.9, 0.1, 0), normal=(0, 0, 1), width_direction=(0, 1, 0)),
                      PanelRing(0.8, 0.3, 0.6, centre=(0, -0.2, 0), n=4, front_optics=MIXED[2]))),
        SurfaceModel((Cylinder(0.6, 1.0, centre=(0, 0.1, 0), sides=8, phase=0.3, optics=MIXED[3]),
                      PanelRing(0.56, 0.4, 0.7, centre=(0, 0.6, 0), n=5, front_optics=MIXED[1]))),
    ],
    ids=["tilted-up-ring-hexagon", "tilted-down-ring-circular", "disk-and-plates", "plate-plane-cuts-cylinder",
         "octagon-five-panels"],
)
def test_other_layouts_agree_with_facets(model):
    """Tilted panels shading one another, a disk's elliptic shadow, plates whose plane cuts a round body."""
    dirs = check_directions(np.random.default_rng(5), 24)
    worst, _, _ = _compare(model, dirs, 100_000, 1)
    assert worst <= 1.0


# ------------------------------------------------------------------------------------------------
# the ARRS
# ------------------------------------------------------------------------------------------------


def test_arrs_solar_torque_is_the_papers_constant_magnitude():
    """Seed 000: |T| essentially constant at 2.75e-6 ft lb (3.73e-6 N m).  Sun 45 degrees above the spin
    plane on the panel side (a 3 pm sun-synchronous orbit); the assumed dimensions give 3.76e-6 N m,
    within 2 %, varying by less than +-1 % over a spin (six panels: a six-per-spin ripple)."""
    m = arrs_surface_model()
    mags = np.array([np.linalg.norm(solar_pressure_torque(sun(45 * DEG, az), P_PAPER, m))
                     for az in np.linspace(0, 2 * math.pi, 120, endpoint=False)])
    assert mags.mean() == pytest.approx(2.75e-6 * FT_LBF, rel=0.02)
    assert mags.max() / mags.min() < 1.02
    # the x and z components are cyclic at the spin frequency (the vector turns with the body) ...
    Tx = np.array([solar_pressure_torque(sun(45 * DEG, az), P_PAPER, m)[0] for az in np.linspace(0, 2 * math.pi, 24)])
    assert Tx.max() == pytest.approx(-Tx.min(), rel=0.05)
    # ... and the spin-axis component is small (the paper: 20 times smaller than x)
    Ty = [abs(solar_pressure_torque(sun(45 * DEG, az), P_PAPER, m)[1]) for az in np.linspace(0, 1, 13)]
    assert max(Ty) < mags.mean() / 20


def _orbit_sun_directions(dt: float):
    """Sun in the body over one 94.6 min orbit of the ARRS spinning at 3 rpm, its spin axis coning by
    0.61 degrees (seed 000's initial cone angle) at the body nutation rate (Iy/Ix - 1) * spin."""
    t = np.arange(0.0, 94.6 * MINUTE, dt)
    spin = 3 * RPM
    nut = (65.0 / 54.2 - 1.0) * spin
    el = 45 * DEG + 0.61 * DEG * np.sin(nut * t)
    az = -spin * t + 0.61 * DEG * np.cos(nut * t)
    return t, np.stack([np.cos(el) * np.cos(az), np.sin(el), -np.cos(el) * np.sin(az)], axis=1)


@pytest.mark.slow
def test_fast_mode_against_the_full_model_over_one_orbit(capsys):
    """The paper's fast mode: torque stored over one spin cycle and interpolated.  Largest difference
    over one orbit (step 2 s; 0.1 s with SCSIM_FULL=1), with the table at the mean elevation (the
    paper's) and with a small elevation grid covering the coning."""
    m = arrs_surface_model()
    table1 = SolarTorqueTable(m, 45 * DEG, 360)
    table2 = SolarTorqueTable(m, np.radians([44.0, 44.5, 45.0, 45.5, 46.0]), 360)
    t, dirs = _orbit_sun_directions(0.1 if FULL else 2.0)
    full = np.array([solar_pressure_torque(s, P_PAPER, m) for s in dirs])
    d1 = np.linalg.norm(np.array([table1(s, P_PAPER) for s in dirs]) - full, axis=1)
    d2 = np.linalg.norm(np.array([table2(s, P_PAPER) for s in dirs]) - full, axis=1)
    mag = np.linalg.norm(full, axis=1).mean()
    with capsys.disabled():
        print(f"\n  fast mode over one orbit ({len(t)} steps): |T| {mag:.3e} N m; largest difference "
              f"{d1.max():.2e} N m ({d1.max() / mag:.2%}) with one elevation, "
              f"{d2.max():.2e} N m ({d2.max() / mag:.2%}) with five")
    assert d1.max() < 0.015 * mag  # the 0.61 degree coning the single-elevation table ignores
    assert d2.max() < 0.002 * mag  # interpolation alone


def test_fast_mode_error_report_and_speed():
    m = arrs_surface_model()
    table = SolarTorqueTable(m, 45 * DEG, 360)
    rep = table.error_report(P_PAPER, n_samples=360)
    assert rep.max_torque == pytest.approx(3.79e-6, rel=0.02)
    assert rep.max_relative_error < 2e-3
    s = sun(45 * DEG, 1.234)
    assert table(s, P_PAPER) == pytest.approx(solar_pressure_torque(s, P_PAPER, m), rel=3e-3, abs=1e-9)
    t0 = time.process_time()
    for _ in range(2000):
        table(s, P_PAPER)
    per_call = (time.process_time() - t0) / 2000
    assert per_call < 200e-6
