"""Sun ephemeris against published equinox/solstice/apsis times; shadow models; pressure."""

from __future__ import annotations

import math

import erfa
import numpy as np
import pytest

from spacecraft_sim.constants import ARCSEC, AU, R_EARTH, R_SUN, SOLAR_CONSTANT, SPEED_OF_LIGHT
from spacecraft_sim.sun import (
    illumination,
    shadow_conical,
    shadow_cylindrical,
    solar_pressure,
    sun_direction,
    sun_position_eci,
)
from spacecraft_sim.timescales import parse_epoch

# USNO Astronomical Applications, "Earth's Seasons and Apsides" for 2026 (UT, to the minute):
MARCH_EQUINOX_2026 = "2026-03-20T14:46:00Z"
JUNE_SOLSTICE_2026 = "2026-06-21T08:24:00Z"
PERIHELION_2026 = "2026-01-03T17:16:00Z"
APHELION_2026 = "2026-07-06T17:31:00Z"
ABERRATION = 20.496 * ARCSEC  # constant of annual aberration: geometric sun leads the apparent one


def _true_of_date(epoch, vec):
    """GCRS vector into the true equator and equinox of date (erfa.pnm06a)."""
    return erfa.pnm06a(*epoch.jd_tt(0.0)) @ vec


def test_march_equinox_2026():
    """At the published equinox the apparent sun crosses the true equator at RA 0; the geometric
    sun computed here is ahead by the aberration (20.5 arcsec in longitude: RA = 18.8 arcsec,
    dec = 8.2 arcsec).  In eci (GCRS, J2000 axes) it is within 0.5 deg of +X (0.14 deg of
    precession since J2000 shows up as declination)."""
    epoch = parse_epoch(MARCH_EQUINOX_2026)
    s = sun_position_eci(0.0, epoch)
    s_tod = _true_of_date(epoch, s)
    ra = math.atan2(s_tod[1], s_tod[0])
    dec = math.asin(s_tod[2] / np.linalg.norm(s_tod))
    eps = erfa.obl06(*epoch.jd_tt(0.0))
    # the minute rounding of the published time is worth 2.5 arcsec in RA, 1 arcsec in dec
    assert ra == pytest.approx(ABERRATION * math.cos(eps), abs=4 * ARCSEC)
    assert dec == pytest.approx(ABERRATION * math.sin(eps), abs=2 * ARCSEC)
    u = s / np.linalg.norm(s)
    assert math.degrees(math.acos(u[0])) < 0.5


def test_june_solstice_2026_declination():
    """At the solstice the declination equals the obliquity of date, 23.436 deg (IAU 2006)."""
    epoch = parse_epoch(JUNE_SOLSTICE_2026)
    s = sun_position_eci(0.0, epoch)
    eps = erfa.obl06(*epoch.jd_tt(0.0))
    s_tod = _true_of_date(epoch, s)
    assert math.asin(s_tod[2] / np.linalg.norm(s_tod)) == pytest.approx(eps, abs=10 * ARCSEC)  # +nutation
    assert math.degrees(math.asin(s[2] / np.linalg.norm(s))) == pytest.approx(23.44, abs=0.01)
    assert math.degrees(math.atan2(s_tod[1], s_tod[0])) == pytest.approx(90.0, abs=0.01)


@pytest.mark.parametrize(
    "when,distance,extremum", [(PERIHELION_2026, 0.98330, np.argmin), (APHELION_2026, 1.01664, np.argmax)]
)
def test_sun_distance_at_apsides(when, distance, extremum):
    """USNO: perihelion 2026 Jan 3 17:16 UT at 0.98330 AU, aphelion Jul 6 17:31 UT at 1.01664 AU.
    The distance is extremal within a day of the published times."""
    epoch = parse_epoch(when)
    t = np.arange(-4.0, 4.01, 0.25) * 86400.0
    d = np.linalg.norm(sun_position_eci(t, epoch), axis=1) / AU
    assert d[len(t) // 2] == pytest.approx(distance, abs=2e-5)
    assert abs(t[extremum(d)]) <= 86400.0


def test_interpolated_ephemeris_matches_epv00():
    epoch = parse_epoch("2026-03-20T03:00:00Z")
    t = np.linspace(0.0, 6 * 3600.0, 2001)
    exact = sun_position_eci(t, epoch)
    fast = sun_position_eci(t, epoch, interpolate=True)
    assert np.max(np.linalg.norm(exact - fast, axis=1)) < 500.0  # m, of 1.5e11 m
    assert sun_position_eci(np.zeros((2, 3)), epoch).shape == (2, 3, 3)


R_SUN_FAR = np.array([AU, 0.0, 0.0])


def test_cylindrical_shadow():
    r = 7000e3
    assert shadow_cylindrical(np.array([-r, 0, 0]), R_SUN_FAR) == 0.0  # directly behind Earth
    assert shadow_cylindrical(np.array([r, 0, 0]), R_SUN_FAR) == 1.0  # sun side
    assert shadow_cylindrical(np.array([0, r, 0]), R_SUN_FAR) == 1.0  # terminator, above the limb
    assert shadow_cylindrical(np.array([-r, 0.99 * R_EARTH, 0]), R_SUN_FAR) == 0.0
    assert shadow_cylindrical(np.array([-r, 1.01 * R_EARTH, 0]), R_SUN_FAR) == 1.0
    pts = np.array([[-r, 0, 0], [r, 0, 0]])
    np.testing.assert_array_equal(shadow_cylindrical(pts, np.tile(R_SUN_FAR, (2, 1))), [0.0, 1.0])


def test_conical_shadow_umbra_penumbra_light():
    x = -7000e3
    assert shadow_conical(np.array([x, 0, 0]), R_SUN_FAR) == 0.0
    assert shadow_conical(np.array([-x, 0, 0]), R_SUN_FAR) == 1.0
    # walk across the shadow boundary behind the Earth
    y = np.linspace(R_EARTH - 150e3, R_EARTH + 150e3, 3001)
    pts = np.stack((np.full_like(y, x), y, np.zeros_like(y)), axis=1)
    nu = shadow_conical(pts, np.tile(R_SUN_FAR, (len(y), 1)))
    assert np.all((nu >= 0) & (nu <= 1))
    assert np.all(np.diff(nu) >= -1e-12)  # monotone
    assert nu[0] == 0.0 and nu[-1] == 1.0
    pen = y[(nu > 0) & (nu < 1)]
    # penumbra width ~ 2 * (R_sun / AU) * distance behind the limb (|x|, here), about 65 km
    assert 2 * R_SUN / AU * abs(x) * 0.8 < pen.max() - pen.min() < 2 * R_SUN / AU * abs(x) * 1.2


def test_conical_half_light_with_sun_centre_on_the_limb():
    """With the sun's centre on the Earth's limb (c = b) about half the disc shows (the limb's
    curvature across the 0.27 deg solar disc is worth < 1 %)."""
    rad = 7000e3
    b = math.asin(R_EARTH / rad)
    # spacecraft at rad, placed so that the angle between -r and the sun direction equals b
    theta = math.pi - b  # angle between r and the sun direction (sun far away)
    p = rad * np.array([math.cos(theta), math.sin(theta), 0.0])
    sun = 1e6 * AU * np.array([1.0, 0.0, 0.0])  # far sun, so the parallax is negligible
    nu = shadow_conical(p, sun, r_sun_radius=R_SUN * 1e6)
    assert nu == pytest.approx(0.5, abs=0.01)


def test_conical_tends_to_cylindrical_for_a_point_sun():
    rng = np.random.default_rng(3)
    pts = rng.normal(size=(2000, 3))
    pts = 7000e3 * pts / np.linalg.norm(pts, axis=1, keepdims=True)
    sun = np.tile(1e6 * AU * np.array([0.3, -0.8, 0.52]), (len(pts), 1))
    np.testing.assert_array_equal(shadow_conical(pts, sun, r_sun_radius=1.0), shadow_cylindrical(pts, sun))


def test_solar_pressure():
    p1 = solar_pressure(np.zeros(3), R_SUN_FAR)
    assert p1 == pytest.approx(SOLAR_CONSTANT / SPEED_OF_LIGHT, rel=1e-12)  # 4.657e-6 Pa at 1 AU
    assert solar_pressure(np.array([-7000e3, 0, 0]), R_SUN_FAR) == 0.0
    assert solar_pressure(np.array([-7000e3, 0, 0]), R_SUN_FAR, shadow="none") > 0.0
    assert solar_pressure(np.zeros(3), 2 * R_SUN_FAR, solar_constant=1361.0) == pytest.approx(
        1361.0 / SPEED_OF_LIGHT / 4, rel=1e-12
    )
    # perihelion / aphelion ratio
    d_p = np.linalg.norm(sun_position_eci(0.0, PERIHELION_2026))
    d_a = np.linalg.norm(sun_position_eci(0.0, APHELION_2026))
    ratio = solar_pressure(np.zeros(3), [d_p, 0, 0]) / solar_pressure(np.zeros(3), [d_a, 0, 0])
    assert ratio == pytest.approx((1.01664 / 0.98330) ** 2, rel=1e-4)
    with pytest.raises(ValueError):
        illumination(np.zeros(3), R_SUN_FAR, shadow="fuzzy")


def test_sun_direction_unit_and_parallax():
    r_sc = np.array([0.0, 7000e3, 0.0])
    u = sun_direction(r_sc, R_SUN_FAR)
    assert np.linalg.norm(u) == pytest.approx(1.0, abs=1e-15)
    assert math.atan2(-u[1], u[0]) == pytest.approx(7000e3 / AU, rel=1e-6)  # 9.7 arcsec of parallax
    assert math.degrees(math.acos(u[0])) < 0.01
