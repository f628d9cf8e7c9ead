"""Star mapper and catalogue: transit times against the closed form of a pure spin."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from spacecraft_sim import quaternion as quat
from spacecraft_sim.constants import AU, DEG, R_EARTH, RPM
from spacecraft_sim.sensors import StarMapper, load_catalogue, radec_to_unit, slerp
from tests.support.spin import SPIN_AXIS, closed_form_crossings, spin_attitude


def expected_transits(mapper, q0, w, t_end):
    cat = mapper.catalogue
    out = []
    for u, sid, mag in zip(cat.unit_vectors, cat.ids, cat.magnitudes, strict=True):
        for slit in mapper.slits:
            for t in closed_form_crossings(u, q0, w, slit.normal, t_end):
                u_body = quat.dcm(spin_attitude(q0, w, t)).T @ u
                alpha = math.atan2(u_body @ slit.along, u_body @ slit.boresight)
                if abs(alpha) <= slit.half_length:
                    out.append((t, int(sid), float(mag), slit.slit_id))
    return sorted(out)


def run(mapper, q0, w, dt, t_end, method="ideal"):
    out = []
    times = np.arange(0.0, t_end + 0.5 * dt, dt)
    for ta, tb in itertools.pairwise(times):
        out += getattr(mapper, method)(ta, spin_attitude(q0, w, ta), tb, spin_attitude(q0, w, tb))
    return out


Q0 = quat.normalize([0.3, -0.5, 0.2, 0.7])


def test_catalogue_contents():
    cat = load_catalogue()
    assert cat.size == 108
    assert cat.unit_vectors.shape == (108, 3)
    np.testing.assert_allclose(np.linalg.norm(cat.unit_vectors, axis=1), 1.0, atol=1e-15)
    assert len(set(cat.ids.tolist())) == 108 and len(set(cat.names)) == 108
    assert cat.magnitudes.min() == pytest.approx(-1.44) and cat.magnitudes.max() < 4.5
    # spot checks against the Hipparcos J2000 positions
    for name, ra, dec, mag in [
        ("Sirius", 101.28715533, -16.71611586, -1.44),
        ("Vega", 279.23473479, 38.78368896, 0.03),
        ("Polaris", 37.95456067, 89.26410897, 1.97),
    ]:
        i = cat.names.index(name)
        expected = radec_to_unit(math.radians(ra), math.radians(dec))
        sep = math.acos(min(1.0, float(cat.unit_vectors[i] @ expected)))
        assert sep < 1.0 / 3600 * DEG  # within an arcsecond
        assert cat.magnitudes[i] == pytest.approx(mag)
    bright = load_catalogue(max_magnitude=1.0)
    assert 0 < bright.size < cat.size and bright.magnitudes.max() <= 1.0


def test_transit_times_match_closed_form_of_pure_spin():
    mapper = StarMapper(rng=np.random.default_rng(0), half_length=10 * DEG, limiting_magnitude=4.5)
    w = 3 * RPM
    t_end = 2 * math.pi / w  # one spin, 20 s, sampled at 0.1 s
    got = run(mapper, Q0, w, 0.1, t_end)
    expected = expected_transits(mapper, Q0, w, t_end)
    assert len(expected) >= 15
    assert [(g.star_id, g.slit_id) for g in got] == [(e[1], e[3]) for e in expected]
    err = np.array([g.time - e[0] for g, e in zip(got, expected, strict=True)])
    assert np.max(np.abs(err)) < 1e-6  # sampling 0.1 s
    assert [g.magnitude for g in got] == [e[2] for e in expected]
    assert all(g.magnitude <= 4.5 for g in got)


def test_coarse_sampling_and_reverse_spin():
    """2 s samples (0.63 rad per step, split into sub-steps) and a negative spin rate."""
    mapper = StarMapper(
        rng=np.random.default_rng(0), half_length=8 * DEG, slit_tilts=[0.0, -25 * DEG, 40 * DEG]
    )
    for w in (3 * RPM, -3 * RPM):
        t_end = 2 * math.pi / abs(w)
        got = run(mapper, Q0, w, 2.0, t_end)
        expected = expected_transits(mapper, Q0, w, t_end)
        assert len(got) == len(expected) >= 5
        assert [(g.star_id, g.slit_id) for g in got] == [(e[1], e[3]) for e in expected]
        assert max(abs(g.time - e[0]) for g, e in zip(got, expected, strict=True)) < 1e-6


def test_each_transit_lies_on_its_slit_plane():
    mapper = StarMapper(rng=np.random.default_rng(0), half_length=10 * DEG)
    w = 3 * RPM
    cat = mapper.catalogue
    for tr in run(mapper, Q0, w, 0.1, 20.0):
        u = cat.unit_vectors[list(cat.ids).index(tr.star_id)]
        slit = mapper.slits[tr.slit_id]
        residual = float((quat.dcm(spin_attitude(Q0, w, tr.time)) @ slit.normal) @ u)
        assert abs(residual) < 1e-10  # rad: < 1e-10 / w = 3e-10 s of spin


def test_timing_noise_statistics_and_bias():
    sigma, bias = 1e-4, 2e-5
    w = 3 * RPM
    ideal = StarMapper(rng=np.random.default_rng(0), half_length=10 * DEG)
    noisy = StarMapper(
        rng=np.random.default_rng(1), half_length=10 * DEG, timing_noise_std=sigma, timing_bias=bias
    )
    # repeat the intervals that hold transits: independent draws on identical geometry
    times = np.arange(0.0, 20.05, 0.1)
    errs = []
    for ta, tb in itertools.pairwise(times):
        args = (ta, spin_attitude(Q0, w, ta), tb, spin_attitude(Q0, w, tb))
        truth = ideal.ideal(*args)
        if not truth:
            continue
        for _ in range(40):
            meas = noisy.measure(*args)
            assert sorted((m.star_id, m.slit_id) for m in meas) == sorted(
                (t.star_id, t.slit_id) for t in truth
            )
            by_key = {(t.star_id, t.slit_id): t.time for t in truth}
            errs += [m.time - by_key[(m.star_id, m.slit_id)] for m in meas]
    errs = np.array(errs)
    n = errs.size
    assert n > 500
    assert errs.std(ddof=1) == pytest.approx(sigma, rel=5 / math.sqrt(2 * n))
    assert errs.mean() == pytest.approx(bias, abs=5 * sigma / math.sqrt(n))


def test_determinism_same_seed_same_transits():
    w = 3 * RPM
    kw = {
        "half_length": 10 * DEG,
        "timing_noise_std": 1e-4,
        "magnitude_noise_std": 0.1,
        "misalignment": [1e-4, 0, -2e-4],
    }
    a = run(StarMapper(rng=np.random.default_rng(5), **kw), Q0, w, 0.1, 20.0, "measure")
    b = run(StarMapper(rng=np.random.default_rng(5), **kw), Q0, w, 0.1, 20.0, "measure")
    c = run(StarMapper(rng=np.random.default_rng(6), **kw), Q0, w, 0.1, 20.0, "measure")
    assert a == b and len(a) > 10
    assert a != c


def test_misalignment_about_spin_axis_delays_transits():
    """Slits turned by +eps about the spin axis (the spin sense) meet every star eps / w earlier."""
    w, eps = 3 * RPM, 1e-3
    nominal = run(StarMapper(rng=np.random.default_rng(0)), Q0, w, 0.1, 20.0)
    turned = run(
        StarMapper(rng=np.random.default_rng(0), misalignment=eps * SPIN_AXIS), Q0, w, 0.1, 20.0, "measure"
    )
    pairs = {(t.star_id, t.slit_id): t.time for t in turned}
    common = [(t.time, pairs[(t.star_id, t.slit_id)]) for t in nominal if (t.star_id, t.slit_id) in pairs]
    assert len(common) >= 5
    for t_nom, t_turned in common:
        assert t_turned - t_nom == pytest.approx(-eps / w, abs=1e-9)


def test_earth_occultation_and_sun_exclusion():
    w = 3 * RPM
    mapper = StarMapper(
        rng=np.random.default_rng(0),
        half_length=10 * DEG,
        limiting_magnitude=4.5,
        sun_exclusion_angle=30 * DEG,
    )
    all_tr = run(mapper, Q0, w, 0.1, 20.0)
    cat = mapper.catalogue
    u_of = {int(i): u for i, u in zip(cat.ids, cat.unit_vectors, strict=True)}
    # put the Earth under the first observed star, the Sun at the last
    r = -(R_EARTH + 500e3) * u_of[all_tr[0].star_id]
    sun = AU * u_of[all_tr[-1].star_id]
    times = np.arange(0.0, 20.05, 0.1)
    blocked = []
    for ta, tb in itertools.pairwise(times):
        blocked += mapper.ideal(
            ta, spin_attitude(Q0, w, ta), tb, spin_attitude(Q0, w, tb), sun, r  # the sun mapper's order
        )
    ids = {t.star_id for t in blocked}
    assert all_tr[0].star_id not in ids and all_tr[-1].star_id not in ids
    rho = math.asin(R_EARTH / np.linalg.norm(r))
    for t in blocked:
        assert math.acos(u_of[t.star_id] @ (-r / np.linalg.norm(r))) > rho
        assert math.acos(u_of[t.star_id] @ (sun / AU)) > 30 * DEG
    assert 0 < len(blocked) < len(all_tr)


def test_slerp_endpoints_and_constant_rate():
    q0 = Q0
    q1 = spin_attitude(Q0, 1.0, 0.4)
    np.testing.assert_allclose(slerp(q0, q1, 0.0), q0, atol=1e-15)
    np.testing.assert_allclose(slerp(q0, q1, 1.0), q1, atol=1e-15)
    np.testing.assert_allclose(slerp(q0, -q1, 0.25), spin_attitude(Q0, 1.0, 0.1), atol=1e-15)
