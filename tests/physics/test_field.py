"""Geomagnetic field: IGRF against published values and ppigrf, dipole closed forms, frames."""

from __future__ import annotations

import datetime as dt
import warnings

import erfa
import numpy as np
import ppigrf
import ppigrf.ppigrf as ppigrf_impl
import pytest

from spacecraft_sim.constants import DEG
from spacecraft_sim.field import (
    IGRF_REFERENCE_RADIUS,
    dipole_coefficients,
    dipole_field_ecef,
    dipole_field_eci,
    dipole_moment_ecef,
    dipole_vector_ecef,
    igrf_field_ecef,
    igrf_field_eci,
)
from spacecraft_sim.frames import eci_to_ecef_matrix, geodetic_to_ecef
from spacecraft_sim.timescales import parse_epoch

NT = 1e-9
EPOCH = parse_epoch("2026-03-20T03:00:00Z")


def _ned_basis(lat, lon):
    north = np.array([-np.sin(lat) * np.cos(lon), -np.sin(lat) * np.sin(lon), np.cos(lat)])
    east = np.array([-np.sin(lon), np.cos(lon), 0.0])
    down = -np.array([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)])
    return north, east, down


def _fibonacci_sphere(n):
    k = np.arange(n) + 0.5
    z = 1 - 2 * k / n
    lon = np.pi * (1 + 5**0.5) * k
    s = np.sqrt(1 - z * z)
    return np.stack((s * np.cos(lon), s * np.sin(lon), z), axis=1)


# WMM2025 official test values (NOAA NCEI / BGS, "WMM2025_TEST_VALUES.txt" distributed with the
# WMM2025 software, https://www.ncei.noaa.gov/products/world-magnetic-model): decimal year,
# height above WGS-84 (km), geodetic latitude, longitude (deg), X north, Y east, Z down (nT).
# WMM2025 and IGRF-14 are independent main-field models fitted to the same satellite data; over
# these points they differ by <= 10 nT, so 25 nT per component is a model-difference tolerance.
WMM2025_TEST_VALUES = [
    ("2025-01-01T00:00:00Z", 100.0, 80.0, 0.0, 6216.0, 92.4, 52598.8),
    ("2025-01-01T00:00:00Z", 100.0, 0.0, 120.0, 37688.6, -96.2, -10152.1),
    ("2025-01-01T00:00:00Z", 100.0, -80.0, 240.0, 5907.6, 14780.3, -49540.7),
    ("2025-01-01T00:00:00Z", 0.0, 0.0, 120.0, 39677.8, -109.6, -10580.2),
    ("2027-07-02T12:00:00Z", 100.0, 80.0, 0.0, 6196.7, 233.8, 52670.5),  # 2027.5
    ("2027-07-02T12:00:00Z", 100.0, 0.0, 120.0, 37711.5, -148.7, -9969.8),
    ("2027-07-02T12:00:00Z", 100.0, -80.0, 240.0, 5984.0, 14760.1, -49317.7),
]


@pytest.mark.parametrize("when,h_km,lat,lon,x,y,z", WMM2025_TEST_VALUES)
def test_igrf_eci_against_wmm2025_test_values(when, h_km, lat, lon, x, y, z):
    """The whole chain: geodetic point -> ecef -> eci, IGRF in eci, back to local NED."""
    epoch = parse_epoch(when)
    lat, lon = lat * DEG, lon * DEG
    m = eci_to_ecef_matrix(epoch, 0.0)
    r_eci = m.T @ geodetic_to_ecef(lat, lon, h_km * 1e3)
    b_ecef = m @ igrf_field_eci(r_eci, 0.0, epoch)
    ned = np.array([b_ecef @ e for e in _ned_basis(lat, lon)])
    np.testing.assert_allclose(ned / NT, [x, y, z], atol=25.0)


def test_igrf_matches_ppigrf_geodetic():
    """Our geocentric path (erfa WGS-84 conversion, ppigrf.igrf_gc, local->ecef rotation) agrees with
    ppigrf's own geodetic ``igrf`` (its series conversion) to 1e-3 nT."""
    lats = np.array([-75.0, -30.0, 0.0, 12.5, 45.0, 60.39299, 89.0])
    lons = np.array([-170.0, -60.0, 0.0, 5.32415, 77.0, 140.0, 200.0])
    h_km = 500.0
    date = dt.datetime(2026, 3, 20, 3)
    be, bn, bu = ppigrf.igrf(lons, lats, h_km, date)
    r_ecef = geodetic_to_ecef(lats * DEG, lons * DEG, h_km * 1e3)
    b = igrf_field_ecef(r_ecef, np.zeros(len(lats)), EPOCH)
    for k in range(len(lats)):
        north, east, down = _ned_basis(lats[k] * DEG, lons[k] * DEG)
        np.testing.assert_allclose(
            [b[k] @ east, b[k] @ north, -(b[k] @ down)],
            [be[0, k] * NT, bn[0, k] * NT, bu[0, k] * NT],
            atol=1e-3 * NT,
        )


def test_igrf_is_minus_gradient_of_ppigrf_potential():
    """Sign and frame check: B = -grad V with V from ppigrf's igrf_V (nT km), central differences."""
    rng = np.random.default_rng(1)
    dirs = rng.normal(size=(5, 3))
    r = 6878e3 * dirs / np.linalg.norm(dirs, axis=1, keepdims=True)
    date = dt.datetime(2026, 3, 20, 3)
    step = 100.0  # m

    def potential(p):  # V in T m
        rad = np.linalg.norm(p, axis=1)
        colat = np.degrees(np.arccos(p[:, 2] / rad))
        lon = np.degrees(np.arctan2(p[:, 1], p[:, 0]))
        return ppigrf_impl.igrf_V(rad * 1e-3, colat, lon, date)[0] * NT * 1e3

    grad = np.zeros_like(r)
    for j in range(3):
        dp = np.zeros(3)
        dp[j] = step
        grad[:, j] = (potential(r + dp) - potential(r - dp)) / (2 * step)
    b = igrf_field_ecef(r, np.zeros(len(r)), EPOCH)
    np.testing.assert_allclose(b, -grad, atol=0.05 * NT)


def test_surface_intensity_range():
    """Total intensity on the reference sphere lies within the known 22-67 uT range (South Atlantic
    anomaly minimum to the south magnetic pole region maximum)."""
    r = IGRF_REFERENCE_RADIUS * _fibonacci_sphere(2000)
    f = np.linalg.norm(igrf_field_ecef(r, np.zeros(len(r)), EPOCH), axis=1)
    assert 21e-6 < f.min() < 24e-6
    assert 64e-6 < f.max() < 68e-6


def test_degree_one_igrf_is_the_tilted_dipole():
    r = 6878e3 * _fibonacci_sphere(200)
    t = np.zeros(len(r))
    b1 = igrf_field_ecef(r, t, EPOCH, max_degree=1)
    np.testing.assert_allclose(dipole_field_ecef(r, t, EPOCH, "tilted"), b1, atol=1e-6 * NT)


def test_dipole_coefficients_2025():
    """IGRF-14 at 2025.0: g10 = -29350.0, g11 = -1410.3, h11 = 4545.5 nT."""
    g = dipole_coefficients(parse_epoch("2025-01-01T00:00:00Z")) / NT
    np.testing.assert_allclose(g, [-29350.0, -1410.3, 4545.5], atol=1e-6)
    # interpolated to 2026.2 the secular variation (~ +12.6 nT/yr in g10) is visible
    g26 = dipole_coefficients(EPOCH) / NT
    assert g26[0] - g[0] == pytest.approx(12.6 * 1.214, abs=1.0)
    m = np.linalg.norm(dipole_moment_ecef(EPOCH))
    assert 7.6e22 < m < 7.8e22  # A m^2
    assert dipole_moment_ecef(EPOCH)[2] < 0  # points to geographic south


@pytest.mark.parametrize("kind", ["tilted", "centred"])
def test_dipole_equator_and_pole(kind):
    """|B| = B0 (a/r)^3 on the dipole equator, 2 B0 (a/r)^3 on its axis; the field points down
    (into the Earth) at the northern pole and northward (along -g) at the equator."""
    g = dipole_vector_ecef(EPOCH, 0.0, kind)
    b0 = np.linalg.norm(g)
    axis_north = -g / b0
    eq = np.cross(axis_north, [1.0, 0.0, 0.0])
    eq /= np.linalg.norm(eq)
    for rad in (IGRF_REFERENCE_RADIUS, 6878e3, 42164e3):
        k = (IGRF_REFERENCE_RADIUS / rad) ** 3
        b_pole = dipole_field_ecef(rad * axis_north, 0.0, EPOCH, kind)
        b_eq = dipole_field_ecef(rad * eq, 0.0, EPOCH, kind)
        np.testing.assert_allclose(b_pole, -2 * b0 * k * axis_north, rtol=1e-12, atol=1e-20)
        np.testing.assert_allclose(b_eq, b0 * k * axis_north, rtol=1e-12, atol=1e-20)


def test_dipole_is_minus_gradient_of_potential():
    g = dipole_vector_ecef(EPOCH, 0.0, "tilted")
    a = IGRF_REFERENCE_RADIUS

    def v(p):
        return a**3 * (p @ g) / np.linalg.norm(p) ** 3

    p = np.array([3.1e6, -4.2e6, 4.4e6])
    h = 10.0
    grad = np.array([(v(p + h * e) - v(p - h * e)) / (2 * h) for e in np.eye(3)])
    np.testing.assert_allclose(dipole_field_ecef(p, 0.0, EPOCH), -grad, atol=1e-6 * NT)


def _lowes_spectrum(date, radius):
    """Lowes-Mauersberger spectrum R_n(r) = (n+1) (a/r)^(2n+4) sum_m (g_nm^2 + h_nm^2), nT^2, from
    ppigrf's coefficient file interpolated (linearly in time, as ppigrf does) to ``date``."""
    g, h = ppigrf_impl.read_shc(ppigrf_impl.shc_fn)
    index = g.index.union([date])
    gi = g.reindex(index).interpolate(method="time").loc[date]
    hi = h.reindex(index).interpolate(method="time").loc[date]
    spectrum = {}
    for (n, m), value in gi.items():
        term = (n + 1) * (IGRF_REFERENCE_RADIUS / radius) ** (2 * n + 4) * (value**2 + hi[(n, m)] ** 2)
        spectrum[n] = spectrum.get(n, 0.0) + term
    return spectrum


def test_tilted_dipole_error_is_the_non_dipole_power_at_500km():
    """Mean of |B|^2 over a sphere is the sum of the Lowes-Mauersberger spectrum, and the mean of
    |B - B_dipole|^2 its non-dipole part (orthogonality of the spherical harmonics); checked to
    1e-4 with a 3000-point Fibonacci grid.  At 500 km the non-dipole part is 24 % of the rms
    field (|B| itself differs by 21 % rms, the direction by 11 deg rms): the tilted dipole is
    NOT within 10 % rms of IGRF; it is better than the axial one."""
    radius = 6378137.0 + 500e3
    r_ecef = radius * _fibonacci_sphere(3000)
    t = np.zeros(len(r_ecef))
    b = igrf_field_ecef(r_ecef, t, EPOCH) / NT
    d_tilted = dipole_field_ecef(r_ecef, t, EPOCH, "tilted") / NT
    d_centred = dipole_field_ecef(r_ecef, t, EPOCH, "centred") / NT
    spectrum = _lowes_spectrum(dt.datetime(2026, 3, 20, 3), radius)
    total = sum(spectrum.values())
    non_dipole = total - spectrum[1]
    assert np.mean(np.sum(b * b, axis=1)) == pytest.approx(total, rel=1e-4)
    assert np.mean(np.sum((b - d_tilted) ** 2, axis=1)) == pytest.approx(non_dipole, rel=1e-4)
    rel_rms_tilted = np.sqrt(non_dipole / total)
    assert 0.22 < rel_rms_tilted < 0.26
    err_centred = np.sqrt(np.mean(np.sum((b - d_centred) ** 2, axis=1)) / total)
    assert err_centred > rel_rms_tilted


def test_field_of_an_earth_fixed_point_is_constant_in_ecef():
    """A point fixed on the rotating Earth: the eci field, rotated back to ecef, is constant over
    two hours (to the secular variation, < 0.05 nT in 2 h) while the eci vector turns ~30 deg."""
    t = np.linspace(0.0, 7200.0, 25)
    m = eci_to_ecef_matrix(EPOCH, t)
    r_ecef = geodetic_to_ecef(40 * DEG, -105 * DEG, 500e3)
    r_eci = np.einsum("nji,j->ni", m, r_ecef)
    b_eci = igrf_field_eci(r_eci, t, EPOCH)
    b_ecef = np.einsum("nij,nj->ni", m, b_eci)
    assert np.max(np.linalg.norm(b_ecef - b_ecef[0], axis=1)) < 0.05 * NT
    turn = np.degrees(np.arccos(b_eci[0] @ b_eci[-1] / np.linalg.norm(b_eci[0]) / np.linalg.norm(b_eci[-1])))
    assert turn > 10.0
    # the same for the dipole models
    for kind in ("tilted", "centred"):
        bd = np.einsum("nij,nj->ni", m, dipole_field_eci(r_eci, t, EPOCH, kind))
        assert np.max(np.linalg.norm(bd - bd[0], axis=1)) < 0.05 * NT


def test_batch_time_interpolation_is_exact_and_split_at_model_dates():
    """A batch across the 2025.0 model date (one 5-year segment each side) equals point-by-point
    evaluation at each time's own date to 1e-6 nT."""
    epoch = parse_epoch("2024-12-31T12:00:00Z")
    t = np.linspace(0.0, 86400.0, 7)  # crosses 2025-01-01T00:00 at t = 43200
    r = 6878e3 * _fibonacci_sphere(len(t))
    b_batch = igrf_field_ecef(r, t, epoch)
    for k in range(len(t)):
        np.testing.assert_allclose(igrf_field_ecef(r[k], t[k], epoch), b_batch[k], atol=1e-6 * NT)
        br, bth, bph = ppigrf.igrf_gc(
            np.linalg.norm(r[k]) * 1e-3,
            np.degrees(np.arccos(r[k, 2] / np.linalg.norm(r[k]))),
            np.degrees(np.arctan2(r[k, 1], r[k, 0])),
            epoch.datetime(t[k]).replace(tzinfo=None),
        )
        assert np.linalg.norm(b_batch[k]) == pytest.approx(
            np.sqrt(br[0] ** 2 + bth[0] ** 2 + bph[0] ** 2) * NT, abs=1e-6 * NT
        )


def test_shapes_poles_and_date_range():
    b = igrf_field_ecef(np.array([0.0, 0.0, 6878e3]), 0.0, EPOCH)  # on the polar axis
    assert b.shape == (3,) and np.all(np.isfinite(b))
    assert igrf_field_eci(np.ones((4, 3)) * 4e6, np.arange(4.0), EPOCH).shape == (4, 3)
    with pytest.raises(ValueError), warnings.catch_warnings():
        warnings.simplefilter("ignore", erfa.ErfaWarning)  # 2031 is past ERFA's leap-second table
        igrf_field_ecef(np.array([7e6, 0, 0]), 0.0, parse_epoch("2031-01-01T00:00:00Z"))
    with pytest.raises(ValueError):
        dipole_field_ecef(np.array([7e6, 0, 0]), 0.0, EPOCH, kind="quadrupole")
