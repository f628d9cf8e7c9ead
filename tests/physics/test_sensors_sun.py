"""Sun sensor and V-slit sun mapper against the geometry of a pure spin."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from spacecraft_sim import quaternion as quat
from spacecraft_sim.constants import AU, DEG, R_EARTH, RPM
from spacecraft_sim.sensors import SunMapper, SunSensor, in_earth_shadow
from tests.support.spin import closed_form_crossings, spin_attitude

W = 3 * RPM
PERIOD = 2 * math.pi / W


def sun_at_elevation(beta, azimuth=0.7, q0=(1.0, 0.0, 0.0, 0.0)):
    """Sun position (m, eci) at elevation ``beta`` above the body spin plane at attitude ``q0``."""
    body = np.array([math.cos(beta) * math.cos(azimuth), math.sin(beta), -math.cos(beta) * math.sin(azimuth)])
    return AU * quat.rotate(q0, body)


def run(mapper, q0, sun, dt, t_end, method="ideal", **kw):
    out = []
    times = np.arange(0.0, t_end + 0.5 * dt, dt)
    for ta, tb in itertools.pairwise(times):
        out += getattr(mapper, method)(ta, spin_attitude(q0, W, ta), tb, spin_attitude(q0, W, tb), sun, **kw)
    return out


Q0 = quat.normalize([1.0, 0.0, 0.0, 0.0])


# --- sun sensor ---------------------------------------------------------------------------------


def test_sun_sensor_ideal_is_body_sun_direction():
    rng = np.random.default_rng(0)
    sensor = SunSensor(rng=rng)
    for _ in range(50):
        q = quat.normalize(rng.standard_normal(4))
        sun = AU * rng.standard_normal(3) / 2.0
        r = 7e6 * np.array([0.0, 0.0, 1.0])
        reading = sensor.ideal(q, sun, r)
        expected = quat.dcm(q).T @ (sun - r) / np.linalg.norm(sun - r)
        if in_earth_shadow(r, sun):
            assert not reading.valid
        else:
            assert reading.valid
            np.testing.assert_allclose(reading.vector, expected, atol=1e-15)


def test_sun_sensor_invalid_in_eclipse_and_outside_fov():
    sun = AU * np.array([1.0, 0.0, 0.0])
    sensor = SunSensor(rng=np.random.default_rng(0), noise_std=1e-3, fov_half_angle=60 * DEG)
    q = quat.from_axis_angle([0, 1, 0], math.pi / 2)  # body +z -> eci +x: the sun on the boresight
    behind = np.array([-(R_EARTH + 500e3), 0.0, 0.0])
    lit = np.array([0.0, R_EARTH + 500e3, 0.0])
    assert in_earth_shadow(behind, sun) and not in_earth_shadow(lit, sun)
    for reading in (sensor.measure(q, sun, behind), sensor.ideal(q, sun, behind)):
        assert not reading.valid and np.all(reading.vector == 0.0)
    assert sensor.measure(q, sun, lit).valid
    away = quat.from_axis_angle([0, 1, 0], -math.pi / 2)  # boresight at the anti-sun
    assert not sensor.ideal(away, sun, lit).valid


def test_sun_sensor_noise_statistics_and_misalignment():
    sigma, n = 0.01 * DEG, 4000
    sun = AU * np.array([0.3, -0.4, 0.8])
    q = quat.normalize([0.9, 0.1, -0.3, 0.2])
    sensor = SunSensor(rng=np.random.default_rng(1), noise_std=sigma)
    truth = sensor.ideal(q, sun).vector
    e1 = np.cross(truth, [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(truth, e1)
    v = np.array([sensor.measure(q, sun).vector for _ in range(n)])
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), 1.0, atol=1e-15)
    for e in (e1, e2):
        assert (v @ e).std(ddof=1) == pytest.approx(sigma, rel=5 / math.sqrt(2 * n))
        assert abs((v @ e).mean()) < 5 * sigma / math.sqrt(n)
    eps = 1e-3
    tilted = SunSensor(rng=np.random.default_rng(1), misalignment=[0.0, 0.0, eps])
    got = tilted.measure(q, sun).vector
    np.testing.assert_allclose(got, quat.rotate(quat.from_axis_angle([0, 0, 1], -eps), truth), atol=1e-15)


def test_sun_sensor_determinism():
    q, sun = quat.normalize([0.5, 0.5, 0.5, 0.5]), AU * np.array([1.0, 2.0, 3.0])
    a = SunSensor(rng=np.random.default_rng(3), noise_std=1e-3)
    b = SunSensor(rng=np.random.default_rng(3), noise_std=1e-3)
    assert all(np.array_equal(a.measure(q, sun).vector, b.measure(q, sun).vector) for _ in range(10))


# --- sun mapper ---------------------------------------------------------------------------------


@pytest.mark.parametrize("beta", [-40 * DEG, -5 * DEG, 0.0, 20 * DEG, 44 * DEG])
def test_sun_mapper_transits_match_closed_form(beta):
    mapper = SunMapper(rng=np.random.default_rng(0))
    q0 = quat.normalize([0.8, 0.1, 0.3, -0.2])
    sun = sun_at_elevation(beta, q0=q0)
    u = sun / AU
    t_end = 2 * PERIOD
    got = run(mapper, q0, sun, 0.1, t_end)
    expected = []
    for slit in mapper.slits:
        for t in closed_form_crossings(u, q0, W, slit.normal, t_end):
            ub = quat.dcm(spin_attitude(q0, W, t)).T @ u
            if abs(math.atan2(ub @ slit.along, ub @ slit.boresight)) <= slit.half_length:
                expected.append((t, slit.slit_id))
    expected.sort()
    assert len(got) == len(expected) == 4  # each slit once per spin (front crossing only)
    for k in (0, 1):  # per slit: at beta = 0 both slits see the sun at the same instant
        got_k = [g.time for g in got if g.slit_id == k]
        exp_k = [e[0] for e in expected if e[1] == k]
        assert len(got_k) == len(exp_k) == 2
        assert max(abs(a - b) for a, b in zip(got_k, exp_k, strict=True)) < 1e-6


def test_sun_mapper_v_slit_delay_and_elevation_closed_form():
    mapper = SunMapper(rng=np.random.default_rng(0))
    for beta in (-44 * DEG, -10 * DEG, 0.0, 30 * DEG, 44 * DEG):
        sun = sun_at_elevation(beta)
        transits = run(mapper, Q0, sun, 0.1, 2 * PERIOD)
        assert mapper.ideal_elevation(Q0, sun) == pytest.approx(beta, abs=1e-12)
        t0 = [t.time for t in transits if t.slit_id == 0]
        t1 = [t.time for t in transits if t.slit_id == 1]
        assert len(t0) == len(t1) == 2
        # sin(w dt) = tan(beta) tan(tau), dt = t_tilted - t_vertical of the same pass
        delays = [d for a in t0 if abs(d := min((b - a for b in t1), key=abs)) < PERIOD / 4]
        assert len(delays) >= 1
        for delay in delays:
            assert delay == pytest.approx(math.asin(math.tan(beta) * math.tan(mapper.tilt)) / W, abs=1e-9)
        est = mapper.elevations(transits, W)
        assert len(est) == len(delays)
        assert all(e == pytest.approx(beta, abs=1e-9) for _, e in est)
        # the slit-0 transit is when the sun's spin-plane azimuth reaches the boresight's (+x)
        ub = quat.dcm(spin_attitude(Q0, W, t0[0])).T @ (sun / AU)
        assert math.atan2(ub[2], ub[0]) == pytest.approx(0.0, abs=1e-10)


def test_sun_mapper_field_of_view_limits_elevation_coverage():
    """The tilted slit sees the sun up to |beta| = asin(cos(tau) sin(half_length)) (45 deg here)."""
    mapper = SunMapper(rng=np.random.default_rng(0))
    limit = math.asin(math.cos(mapper.tilt) * math.sin(mapper.slits[1].half_length))
    assert limit == pytest.approx(45.2 * DEG, abs=0.1 * DEG)
    for beta, n_tilted in ((limit - 0.5 * DEG, 1), (limit + 0.5 * DEG, 0), (-limit - 0.5 * DEG, 0)):
        transits = run(mapper, Q0, sun_at_elevation(beta), 0.1, PERIOD)
        assert sum(t.slit_id == 0 for t in transits) == 1
        assert sum(t.slit_id == 1 for t in transits) == n_tilted
    assert run(mapper, Q0, sun_at_elevation(61 * DEG), 0.1, PERIOD) == []


def test_sun_mapper_elevation_within_noise():
    sigma = 1e-3  # s; 0.018 deg of spin at 3 rpm
    beta = 25 * DEG
    sun = sun_at_elevation(beta)
    ideal = run(SunMapper(rng=np.random.default_rng(0)), Q0, sun, 0.1, PERIOD)
    t0 = next(t.time for t in ideal if t.slit_id == 0)
    t1 = next(t.time for t in ideal if t.slit_id == 1)
    mapper = SunMapper(rng=np.random.default_rng(7), timing_noise_std=sigma)
    dt = 0.1

    def interval(t):
        ta = math.floor(t / dt) * dt
        return ta, spin_attitude(Q0, W, ta), ta + dt, spin_attitude(Q0, W, ta + dt), sun

    n = 1500
    est = []
    for _ in range(n):
        transits = mapper.measure(*interval(t0)) + mapper.measure(*interval(t1))
        ((_, e),) = mapper.elevations(transits, W)
        est.append(e)
    err = np.array(est) - beta
    # d beta / d dt for beta = atan(sin(w dt) / tan(tau)), delay noise sqrt(2) sigma
    x = W * (t1 - t0)
    k = math.tan(mapper.tilt)
    dbeta = (W * math.cos(x) / k) / (1.0 + (math.sin(x) / k) ** 2)
    predicted = dbeta * math.sqrt(2.0) * sigma
    assert err.std(ddof=1) == pytest.approx(predicted, rel=5 / math.sqrt(2 * n))
    assert abs(err.mean()) < 5 * predicted / math.sqrt(n)


def test_sun_mapper_no_transits_in_eclipse_and_determinism():
    sun = sun_at_elevation(10 * DEG)
    behind = -(R_EARTH + 500e3) * sun / AU
    mapper = SunMapper(rng=np.random.default_rng(0))
    assert run(mapper, Q0, sun, 0.1, PERIOD, r_eci=behind) == []
    a = run(SunMapper(rng=np.random.default_rng(9), timing_noise_std=1e-3), Q0, sun, 0.1, PERIOD, "measure")
    b = run(SunMapper(rng=np.random.default_rng(9), timing_noise_std=1e-3), Q0, sun, 0.1, PERIOD, "measure")
    assert a == b and len(a) == 2
