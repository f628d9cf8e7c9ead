"""Environment model (orbit + field + sun + air) and the time scales and frames it rests on."""

from __future__ import annotations

import datetime as dt
import math
import time

import erfa
import numpy as np
import pytest

from spacecraft_sim.atmosphere import exponential_density
from spacecraft_sim.constants import DEG, OMEGA_EARTH, R_EARTH, SOLAR_CONSTANT, SPEED_OF_LIGHT
from spacecraft_sim.environment import EnvironmentConfig, EnvironmentModel, EnvironmentSample
from spacecraft_sim.field import igrf_field_eci
from spacecraft_sim.frames import (
    ecef_to_geocentric,
    ecef_to_geodetic,
    eci_to_ecef_matrix,
    geodetic_to_ecef,
    lvlh_basis,
    orbit_normal,
)
from spacecraft_sim.orbit import circular, period, propagate
from spacecraft_sim.timescales import parse_epoch

EPOCH_TEXT = "2026-03-20T03:00:00Z"
ARRS = circular(500e3, 97.38 * DEG, 45 * DEG, 187 * DEG)  # seed 000 Table 1 (anomaly from the text)
WGS84_B = 6356752.314245  # m, polar semi-axis


@pytest.fixture(scope="module")
def igrf_model():
    return EnvironmentModel(EnvironmentConfig(EPOCH_TEXT, ARRS))


# --- time scales ---------------------------------------------------------------------------------


def test_parse_epoch_forms_agree():
    e = parse_epoch(EPOCH_TEXT)
    assert e.utc1 + e.utc2 == pytest.approx(2461119.625, abs=1e-12)  # JD of 2026-03-20 03:00 UTC
    for other in (
        dt.datetime(2026, 3, 20, 3, tzinfo=dt.UTC),
        dt.datetime(2026, 3, 20, 3),
        "2026-03-20T04:00:00+01:00",
        "2026-03-20 03:00:00",
        e,
    ):
        o = parse_epoch(other)
        assert (o.utc1 + o.utc2) == pytest.approx(e.utc1 + e.utc2, abs=1e-12)
    assert e.iso() == EPOCH_TEXT
    assert e.datetime(3600.5) == dt.datetime(2026, 3, 20, 4, 0, 0, 500000, tzinfo=dt.UTC)


def test_tt_minus_utc_in_2026():
    """TT - UTC = 32.184 s + 37 leap seconds (since 2017-01-01)."""
    e = parse_epoch(EPOCH_TEXT)
    t = np.array([0.0, 86400.0])
    tt1, tt2 = e.jd_tt(t)
    u1, u2 = e.jd_utc(t)
    np.testing.assert_allclose(((tt1 - u1) + (tt2 - u2)) * 86400.0, 69.184, rtol=0, atol=1e-10)  # measured: 1.2e-11 s


def test_leap_second_is_an_elapsed_second():
    """2 SI seconds after 2016-12-31T23:59:59 UTC it is 2017-01-01T00:00:00 (23:59:60 elapsed)."""
    e = parse_epoch("2016-12-31T23:59:59Z")
    assert e.datetime(2.0) == dt.datetime(2017, 1, 1, tzinfo=dt.UTC)
    assert e.datetime(1.0).second == 59  # the leap second itself, clamped


def test_decimal_year():
    assert parse_epoch("2026-07-02T12:00:00Z").decimal_year() == pytest.approx(2026.5, abs=1e-12)
    e = parse_epoch("2024-01-01T00:00:00Z")
    np.testing.assert_allclose(e.decimal_year(np.array([0.0, 183 * 86400.0])), [2024.0, 2024.5], atol=1e-12)


# --- frames --------------------------------------------------------------------------------------


def test_interpolated_c2t_matches_c2t06a():
    e = parse_epoch(EPOCH_TEXT)
    t = np.arange(0.0, 3 * 3600.0, 7.0)
    exact = eci_to_ecef_matrix(e, t)
    fast = eci_to_ecef_matrix(e, t, exact=False)
    assert np.max(np.abs(exact - fast)) < 1e-11  # rad
    eye = np.einsum("nij,nkj->nik", fast, fast)
    np.testing.assert_allclose(eye, np.broadcast_to(np.eye(3), eye.shape), atol=1e-14)
    assert np.allclose(np.linalg.det(fast), 1.0)
    assert eci_to_ecef_matrix(e, 0.0).shape == (3, 3)


def test_earth_rotation_angle_and_pole():
    """The matrix is R3(ERA) C2I with ERA = 2 pi (0.7790572732640 + 1.00273781191135448 Du)
    (IERS Conventions 2010, Eq. 5.15), and the ecef pole is 0.146 deg from eci Z in 2026
    (precession of the equator, 2004.19 arcsec/century since J2000, plus nutation)."""
    e = parse_epoch(EPOCH_TEXT)
    m = eci_to_ecef_matrix(e, 0.0)
    c2i = erfa.c2i06a(*e.jd_tt(0.0))
    rot = m @ c2i.T
    u1, u2 = e.jd_ut1(0.0)
    du = (u1 - 2451545.0) + u2
    era = (2 * math.pi * (0.7790572732640 + 0.00273781191135448 * du + (u1 % 1.0) + (u2 % 1.0))) % (
        2 * math.pi
    )
    assert math.atan2(rot[0, 1], rot[0, 0]) % (2 * math.pi) == pytest.approx(era, abs=1e-9)
    pole = m[2]  # ecef z in eci
    centuries = du / 36525.0
    assert math.degrees(math.acos(pole[2])) == pytest.approx(2004.19 * centuries / 3600, abs=0.005)
    # rotation rate: ecef x turns by omega * dt about the pole
    m1 = eci_to_ecef_matrix(e, 3600.0)
    ang = math.acos(np.clip(m[0] @ m1[0], -1, 1))
    assert ang == pytest.approx(OMEGA_EARTH * 3600.0, rel=1e-7)


def test_geocentric_and_geodetic_coordinates():
    rad, colat, lon = ecef_to_geocentric(np.array([[0.0, 7e6, 0.0], [1e6, 0.0, -1e6]]))
    np.testing.assert_allclose(rad, [7e6, math.sqrt(2) * 1e6])
    np.testing.assert_allclose(colat, [math.pi / 2, 3 * math.pi / 4])
    np.testing.assert_allclose(lon, [math.pi / 2, 0.0], atol=1e-15)
    lat, lon, h = ecef_to_geodetic(geodetic_to_ecef(0.7, -2.0, 500e3))
    assert (lat, lon, h) == pytest.approx((0.7, -2.0, 500e3), abs=1e-6)
    _, _, h_pole = ecef_to_geodetic(np.array([0.0, 0.0, R_EARTH + 500e3]))
    assert h_pole == pytest.approx(500e3 + R_EARTH - WGS84_B, abs=1e-3)  # 521.385 km


def test_lvlh_basis():
    r, v = propagate(ARRS, np.linspace(0, 5000, 7))
    c = lvlh_basis(r, v)
    np.testing.assert_allclose(
        np.einsum("nij,nkj->nik", c, c), np.broadcast_to(np.eye(3), c.shape), atol=1e-14
    )
    np.testing.assert_allclose(np.linalg.det(c), 1.0)
    vn = np.linalg.norm(v, axis=1)
    # measured: 1.1e-12 m/s
    np.testing.assert_allclose(np.einsum("nij,nj->ni", c, v), np.stack((vn, 0 * vn, 0 * vn), 1), atol=1e-11)
    np.testing.assert_allclose(c[:, 2], -r / np.linalg.norm(r, axis=1, keepdims=True), atol=1e-15)
    np.testing.assert_allclose(c[:, 1], -orbit_normal(r, v), atol=1e-15)
    assert lvlh_basis(r[0], v[0]).shape == (3, 3)


# --- environment ---------------------------------------------------------------------------------


def test_sample_shapes_and_formulas(igrf_model):
    t = np.arange(1000) * 0.1
    s = igrf_model.sample(t)
    assert isinstance(s, EnvironmentSample) and len(s) == 1000
    for name in ("r", "v", "b_eci", "sun_direction", "air_velocity"):
        assert getattr(s, name).shape == (1000, 3)
    for name in ("t", "solar_pressure", "density", "dynamic_pressure", "illumination", "altitude"):
        assert getattr(s, name).shape == (1000,)
    np.testing.assert_allclose(
        s.dynamic_pressure, 0.5 * s.density * np.sum(s.air_velocity**2, axis=1), rtol=1e-14
    )
    np.testing.assert_allclose(np.linalg.norm(s.sun_direction, axis=1), 1.0, atol=1e-15)
    # ARRS starts in the Earth's shadow (nu0 = 187 deg); with cylindrical shadow the pressure is
    # E0/c (AU/d)^2 (d = 0.996 AU on 2026-03-20, to 1e-3) or 0
    p_lit = SOLAR_CONSTANT / SPEED_OF_LIGHT * (1 / 0.996) ** 2
    np.testing.assert_allclose(s.solar_pressure, p_lit * s.illumination, rtol=2e-3)
    np.testing.assert_allclose(s.density, exponential_density(s.altitude), rtol=1e-14)
    one = s.at(10)
    assert isinstance(one.t, float) and one.r.shape == (3,) and isinstance(one.dynamic_pressure, float)
    assert one.t == pytest.approx(1.0)
    single = igrf_model.sample(5.0)
    assert len(single) == 1 and single.b_eci.shape == (1, 3)
    np.testing.assert_allclose(single.b_eci[0], s.b_eci[50], atol=1e-15)  # batch == single


def test_sample_field_matches_exact_frames(igrf_model):
    t = np.linspace(0, 600, 61)
    s = igrf_model.sample(t)
    m = eci_to_ecef_matrix(igrf_model.epoch, t, exact=True)
    b = igrf_field_eci(s.r, t, igrf_model.epoch, eci_to_ecef=m)
    assert np.max(np.linalg.norm(b - s.b_eci, axis=1)) < 1e-3 * 1e-9  # 1e-3 nT


def test_arrs_45_minutes_at_10_hz(igrf_model):
    """Seed 000's 45-minute runs at 0.1 s steps: 27000 samples in one batch."""
    t = np.arange(27000) * 0.1
    t0 = time.perf_counter()
    s = igrf_model.sample(t)
    elapsed = time.perf_counter() - t0
    b = np.linalg.norm(s.b_eci, axis=1)
    assert 15e-6 < b.min() and b.max() < 65e-6
    assert np.all((s.altitude > 500e3 - 1.0) & (s.altitude < 500e3 + R_EARTH - WGS84_B + 1.0))
    assert np.all((s.density <= 6.967e-13 * (1 + 1e-6)) & (s.density > exponential_density(521.4e3)))
    # ~7.6 km/s relative flow, 2e-5 Pa of dynamic pressure
    assert np.all(
        (np.linalg.norm(s.air_velocity, axis=1) > 7.0e3) & (np.linalg.norm(s.air_velocity, axis=1) < 8.2e3)
    )
    assert elapsed < 10.0  # ~0.4 s on an idle machine; guards against e.g. an N x N ppigrf call


def test_eclipse_fraction_matches_closed_form():
    """Cylindrical shadow on a circular orbit: eclipsed fraction of the orbit
    (1/pi) acos(sqrt(a^2 - R^2) / (a cos beta)), beta the sun's angle to the orbit plane."""
    model = EnvironmentModel(EnvironmentConfig(EPOCH_TEXT, ARRS, field_model="none"))
    t = np.arange(0.0, period(ARRS), 0.5)
    s = model.sample(t)
    n_hat = orbit_normal(s.r[0], s.v[0])
    beta = math.asin(float(np.mean(s.sun_direction @ n_hat)))
    a = ARRS.a
    expected = math.acos(math.sqrt(a * a - R_EARTH**2) / (a * math.cos(beta))) / math.pi
    assert 1.0 - s.illumination.mean() == pytest.approx(expected, abs=2e-3)
    assert set(np.unique(s.illumination)) == {0.0, 1.0}
    np.testing.assert_array_equal(s.solar_pressure == 0.0, s.illumination == 0.0)


def test_models_and_options():
    t = np.arange(0.0, 3000.0, 5.0)
    base = {"epoch": EPOCH_TEXT, "elements": ARRS}
    igrf = EnvironmentModel(EnvironmentConfig(**base)).sample(t)
    dip = EnvironmentModel(EnvironmentConfig(**base, field_model="dipole")).sample(t)
    cen = EnvironmentModel(EnvironmentConfig(**base, field_model="centred_dipole")).sample(t)
    none = EnvironmentModel(EnvironmentConfig(**base, field_model="none")).sample(t)
    assert np.all(none.b_eci == 0.0)
    # along this 50-minute arc (it crosses the South Atlantic anomaly) the dipoles' vector error is
    # 41 % (tilted) and 46 % (axial) of the local |B|, rms (over a whole day: 29 % and 33 %)
    rms = []
    for other in (dip, cen):
        rel = np.linalg.norm(other.b_eci - igrf.b_eci, axis=1) / np.linalg.norm(igrf.b_eci, axis=1)
        rms.append(np.sqrt(np.mean(rel**2)))
    assert rms[0] < rms[1] < 0.5
    con = EnvironmentModel(EnvironmentConfig(**base, shadow="conical")).sample(t)
    assert np.all((con.illumination >= 0) & (con.illumination <= 1))
    assert np.all(np.abs(con.illumination - igrf.illumination) <= 1.0)
    assert np.sum(np.abs(con.illumination - igrf.illumination) > 0) <= 4  # only near the terminator
    still = EnvironmentModel(EnvironmentConfig(**base, corotating_atmosphere=False)).sample(t)
    np.testing.assert_allclose(still.air_velocity, -still.v)
    vac = EnvironmentModel(EnvironmentConfig(**base, atmosphere="none")).sample(t)
    assert np.all(vac.dynamic_pressure == 0.0)
    j2 = EnvironmentModel(EnvironmentConfig(**base, j2=True)).sample(t)
    assert np.max(np.linalg.norm(j2.r - igrf.r, axis=1)) > 1.0  # the drift is on
    for bad in ({"field_model": "wmm"}, {"shadow": "soft"}, {"atmosphere": "msis"}):
        with pytest.raises(ValueError):
            EnvironmentConfig(**base, **bad)


def test_field_on_knots_is_the_synthesised_field_and_does_not_depend_on_the_batch():
    """The field is synthesised on 1 s knots and interpolated (4-point Lagrange): within 1e-10 of
    |B| of IGRF at every time over an orbit (7e-12 achieved), and a time's value is the same
    whichever batch it is asked in."""
    import dataclasses

    knots = EnvironmentModel(EnvironmentConfig(EPOCH_TEXT, ARRS))
    exact = EnvironmentModel(dataclasses.replace(knots.config, field_step=0.0))
    t = np.arange(0.0, 5700.0, 0.37)
    a, b = knots.sample(t).b_eci, exact.sample(t).b_eci
    assert np.max(np.linalg.norm(a - b, axis=1) / np.linalg.norm(b, axis=1)) < 1e-10
    alone = np.array([knots.sample([ti]).b_eci[0] for ti in t[::997]])
    assert np.array_equal(alone, a[::997])
