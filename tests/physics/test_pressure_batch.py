"""The batch (vectorized) solar-pressure and aerodynamic torques: the full-sphere tables that stand in
for the closed forms against the closed forms themselves (random directions, the spin-axis poles, the
elevations seed 000's flight sees, the spin-cycle mean), the sources' semantics (eclipse, no flow,
the constant-magnitude scaling, the dissipative fallback), bitwise determinism and independence of
the batch's composition, the symmetries the tables are built with, the disk cache and the cost.

The tables come from the user's cache directory (built there once, ~10 s, when it is cold)."""

from __future__ import annotations

import dataclasses
import json
import logging
import math
from types import SimpleNamespace

import numpy as np
import pytest

from spacecraft_sim import quaternion as quat
from spacecraft_sim.constants import FT_LBF
from spacecraft_sim.surfaces import (
    Cylinder,
    Optics,
    PanelRing,
    SurfaceModel,
    arrs_surface_model,
    azimuth_frame,
)
from spacecraft_sim.torques import build_source, pressure_cache, pressure_symmetry
from spacecraft_sim.torques import solar_pressure as sp
from spacecraft_sim.torques.aerodynamic import AerodynamicTorqueTable, aerodynamic_torque
from spacecraft_sim.torques.pressure_integrals import lit_components, optical_force_torque
from spacecraft_sim.torques.solar_pressure import SolarTorqueTable, model_symmetries, solar_pressure_torque

P_SUN = 4.788e-6  # Pa, seed 000's 1e-7 lb/ft^2
RHO, V = 6.967e-13, 7612.6  # 500 km
Q_DYN = 0.5 * RHO * V * V
PEAK = {False: 0.9183, True: 0.9304}
"""Largest |torque| per unit pressure over the sphere (N m / Pa; ARRS, optics / absorbing law)."""
ARRS = {"surfaces_json": json.dumps({"builtin": "arrs"})}

# Error bounds, relative to PEAK: about twice the largest error measured (a 0.25-degree sweep of the
# whole sphere and 1500 random directions per band; docstring of SolarTorqueTable.sphere).
BOUND_ANYWHERE = 2.5e-3  # measured 1.35e-3, where shadow edges run parallel to panel edges (|el| 45-55 deg)
BOUND_SOLAR_FLIGHT = 8e-4  # elevations -47..-41 deg, measured 4.1e-4
BOUND_AERO_FLIGHT = 2e-4  # angles of attack within 13 deg, measured 9e-5
BOUND_POLES = 1e-5  # within 5 deg of the spin axis, measured 2.8e-6
BOUND_SPIN_MEAN = 2e-6  # mean over a spin cycle, measured 7.6e-7


def body_dirs(el, az):
    """Unit vectors at elevation ``el`` above the spin plane, azimuth ``az`` from +x towards -z."""
    el, az = np.broadcast_arrays(np.asarray(el, float), np.asarray(az, float))
    return np.stack([np.cos(el) * np.cos(az), np.sin(el), -np.cos(el) * np.sin(az)], axis=-1)


def random_quaternions(rng, n):
    q = rng.standard_normal((n, 4))
    return q / np.linalg.norm(q, axis=1)[:, None]


def rotate_many(q, v):
    return np.array([quat.rotate(qi, vi) for qi, vi in zip(q, v, strict=True)])


def solar_env(q, s_body, pressure=P_SUN):
    """Environment whose sun is at ``s_body`` in the body of attitude ``q``."""
    n = len(q)
    return SimpleNamespace(sun_direction=rotate_many(q, s_body), solar_pressure=np.broadcast_to(pressure, (n,)).copy())


def aero_env(q, e_body, speed=V, qdyn=Q_DYN):
    """Environment whose flow comes from ``-e_body`` (the craft moves along ``e_body``) in the body."""
    n = len(q)
    return SimpleNamespace(air_velocity=rotate_many(q, -speed * np.asarray(e_body)),
                           dynamic_pressure=np.broadcast_to(qdyn, (n,)).copy())


def exact(source):
    """The same source with the exact loop over its scalar ``torque``."""
    return dataclasses.replace(source, vectorized=None)


@pytest.fixture(scope="module")
def solar():
    return build_source("solar_pressure", dict(ARRS))


@pytest.fixture(scope="module")
def aero():
    return build_source("aerodynamic", {**ARRS, "dissipative": False})


def _rel_errors(source, q, env, law):
    omega = np.zeros((len(q), 3))
    fast = source.batch(q, omega, env)
    full = exact(source).batch(q, omega, env)
    scale = PEAK[law] * (P_SUN if not law else 2.0 * Q_DYN)  # aerodynamic: P = 1/2 C rho V^2, C = 2
    return np.linalg.norm(fast - full, axis=1) / scale


# ------------------------------------------------------------------------------------------------
# against the closed forms
# ------------------------------------------------------------------------------------------------


def _direction_sets(rng):
    sphere = rng.standard_normal((250, 3))
    sphere /= np.linalg.norm(sphere, axis=1)[:, None]
    poles = np.vstack([[[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]],
                       body_dirs(np.radians(rng.choice([-1.0, 1.0], 40) * rng.uniform(85.0, 90.0, 40)),
                                 rng.uniform(0, 2 * math.pi, 40))])
    return sphere, poles


def test_solar_batch_agrees_with_the_closed_form(solar):
    rng = np.random.default_rng(20)
    sphere, poles = _direction_sets(rng)
    flight = body_dirs(np.radians(rng.uniform(-47.0, -41.0, 200)), rng.uniform(0, 2 * math.pi, 200))
    for dirs, bound in ((sphere, BOUND_ANYWHERE), (poles, BOUND_POLES), (flight, BOUND_SOLAR_FLIGHT)):
        q = random_quaternions(rng, len(dirs))
        err = _rel_errors(solar, q, solar_env(q, dirs), False)
        assert err.max() < bound


def test_aerodynamic_batch_agrees_with_the_closed_form(aero):
    rng = np.random.default_rng(21)
    sphere, poles = _direction_sets(rng)
    flight = body_dirs(np.radians(rng.uniform(-13.0, 13.0, 200)), rng.uniform(0, 2 * math.pi, 200))
    for dirs, bound in ((sphere, BOUND_ANYWHERE), (poles, BOUND_POLES), (flight, BOUND_AERO_FLIGHT)):
        q = random_quaternions(rng, len(dirs))
        err = _rel_errors(aero, q, aero_env(q, dirs), True)
        assert err.max() < bound


@pytest.mark.parametrize(("law", "elevation"), [(False, -44.0), (True, -7.5), (True, 11.0)],
                         ids=["solar-44", "aero-7.5", "aero+11"])
def test_spin_cycle_mean_is_kept(law, elevation):
    """What moves the spin axis over many spins is the torque's mean over a spin cycle (in the frame
    turning with the sun's azimuth): the table keeps it to 1e-6 of the peak (the 45-minute deviations
    move by < 1e-4 arcsec), and its spin-axis mean stays exactly zero, as the mirror symmetry makes the
    closed form's."""
    m = arrs_surface_model()
    table = SolarTorqueTable.sphere(m, absorbing=law)
    az = np.radians(np.arange(0.0, 60.0, 0.1))  # one period of the six-fold body
    s = body_dirs(math.radians(elevation), az)
    full = []
    for d in s:
        full.append(optical_force_torque(lit_components(m, d), d, 1.0, law)[1])
    err = table.many(s, 1.0) - np.array(full)
    e_r = np.stack([np.cos(az), np.zeros_like(az), -np.sin(az)], axis=1)
    e_t = np.stack([-np.sin(az), np.zeros_like(az), -np.cos(az)], axis=1)
    mean = np.array([np.mean(np.sum(err * e_r, axis=1)), np.mean(np.sum(err * e_t, axis=1)), np.mean(err[:, 1])])
    assert np.all(np.abs(mean) < BOUND_SPIN_MEAN * PEAK[law])
    assert abs(mean[2]) < 1e-14 and abs(mean[0]) < 1e-14


# ------------------------------------------------------------------------------------------------
# the sources' semantics
# ------------------------------------------------------------------------------------------------


def test_eclipse_gives_zeros_among_lit_points(solar):
    rng = np.random.default_rng(3)
    q = random_quaternions(rng, 12)
    env = solar_env(q, body_dirs(-0.76, rng.uniform(0, 6, 12)))
    env.solar_pressure[::3] = 0.0
    env.solar_pressure[1] = -1e-9  # as torque: nothing unless the pressure is positive
    out = solar.batch(q, np.zeros((12, 3)), env)
    dark = env.solar_pressure <= 0.0
    assert np.all(out[dark] == 0.0)
    assert np.all(np.linalg.norm(out[~dark], axis=1) > 0.1 * PEAK[False] * P_SUN)
    env.solar_pressure[:] = 0.0
    assert np.all(solar.batch(q, np.zeros((12, 3)), env) == 0.0)


def test_no_flow_gives_zeros(aero):
    rng = np.random.default_rng(4)
    q = random_quaternions(rng, 10)
    env = aero_env(q, body_dirs(0.1, rng.uniform(0, 6, 10)))
    env.air_velocity[[0, 4]] = 0.0
    env.dynamic_pressure[7] = 0.0  # zero density
    out = aero.batch(q, np.zeros((10, 3)), env)
    assert np.all(out[[0, 4, 7]] == 0.0)
    assert np.all(np.linalg.norm(np.delete(out, [0, 4, 7], axis=0), axis=1) > 0.0)
    assert np.all(exact(aero).batch(q, np.zeros((10, 3)), env)[[0, 4, 7]] == 0.0)
    env.dynamic_pressure[2] = -1.0
    with pytest.raises(ValueError, match="density"):
        aero.batch(q, np.zeros((10, 3)), env)


def test_magnitude_scaling_is_kept():
    """``magnitude`` > 0: the batch torque has exactly that magnitude, in the unscaled batch direction,
    and agrees with the scalar torque's direction within the table's error."""
    mag = 2.75e-6 * FT_LBF
    scaled = build_source("solar_pressure", {**ARRS, "magnitude": mag})
    plain = build_source("solar_pressure", dict(ARRS))
    rng = np.random.default_rng(5)
    q = random_quaternions(rng, 60)
    el = rng.choice([-1.0, 1.0], 60) * rng.uniform(30.0, 60.0, 60)  # where |T| >= 0.55 PEAK
    env = solar_env(q, body_dirs(np.radians(el), rng.uniform(0, 6.3, 60)))
    env.solar_pressure[:5] = 0.0
    w = np.zeros((60, 3))
    t, t0, ts = scaled.batch(q, w, env), plain.batch(q, w, env), exact(scaled).batch(q, w, env)
    assert np.all(t[:5] == 0.0)
    n = np.linalg.norm(t[5:], axis=1)
    assert np.allclose(n, mag, rtol=1e-14, atol=0.0)
    assert np.allclose(t[5:], t0[5:] * (mag / np.linalg.norm(t0[5:], axis=1))[:, None], rtol=1e-14, atol=1e-20)
    # direction against the scalar path (closed form, scaled): the error relative to |T| is at most
    # the table's error relative to the peak times PEAK / |T| (< 1.7 at these elevations)
    assert np.max(np.linalg.norm(t[5:] - ts[5:], axis=1)) < 2 * BOUND_ANYWHERE * mag


def test_dissipative_falls_back_to_the_exact_loop():
    src = build_source("aerodynamic", {**ARRS, "dissipative": True})
    assert src.vectorized is None
    rng = np.random.default_rng(6)
    q = random_quaternions(rng, 4)
    env = aero_env(q, body_dirs(0.05, rng.uniform(0, 6, 4)))
    omega = np.tile([0.0, 0.314, 0.0], (4, 1))
    expect = [aerodynamic_torque(quat.rotate_inverse(q[i], env.air_velocity[i]),
                                 2.0 * env.dynamic_pressure[i] / float(env.air_velocity[i] @ env.air_velocity[i]),
                                 arrs_surface_model(), omega[i], True) for i in range(4)]
    assert np.array_equal(src.batch(q, omega, env), np.array(expect))


# ------------------------------------------------------------------------------------------------
# determinism and independence of the batch's composition
# ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("which", ["solar", "aero"])
def test_batch_is_deterministic_and_pointwise(which, solar, aero):
    rng = np.random.default_rng(7)
    n = 257
    q = random_quaternions(rng, n)
    dirs = rng.standard_normal((n, 3))
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    source = solar if which == "solar" else aero
    env = solar_env(q, dirs) if which == "solar" else aero_env(q, dirs)
    if which == "solar":
        env.solar_pressure[::7] = 0.0
    else:
        env.air_velocity[::11] = 0.0
    omega = rng.standard_normal((n, 3))
    fields = ("sun_direction", "solar_pressure") if which == "solar" else ("air_velocity", "dynamic_pressure")

    def run(idx):
        sub = SimpleNamespace(**{f: np.ascontiguousarray(getattr(env, f)[idx]) for f in fields})
        return source.batch(np.ascontiguousarray(q[idx]), np.ascontiguousarray(omega[idx]), sub)

    whole = run(np.arange(n))
    assert np.array_equal(whole, run(np.arange(n)))  # same inputs, same bits
    perm = rng.permutation(n)
    assert np.array_equal(run(perm), whole[perm])  # other order
    for i in (0, 5, 100, 256):  # alone
        assert np.array_equal(run(np.array([i]))[0], whole[i])
    for sl in (slice(3, 40), slice(100, 101), slice(0, n, 3)):  # other company, other offsets
        idx = np.arange(n)[sl]
        assert np.array_equal(run(idx), whole[idx])
    both = np.concatenate([np.arange(n), np.arange(n)[::-1]])  # duplicated
    assert np.array_equal(run(both), np.concatenate([whole, whole[::-1]]))


# ------------------------------------------------------------------------------------------------
# the table's pieces
# ------------------------------------------------------------------------------------------------


def test_symmetries_are_found_from_the_geometry_and_hold():
    """The ARRS maps onto itself under the rotations by 60 degrees about +y and the mirror in the
    plane through +y and +x (checked on its compiled geometry); the closed form obeys
    T(g s) = det(g) g T(s) for both; a body with five panels on an octagon has neither."""
    frame = azimuth_frame((0.0, 1.0, 0.0))
    m = arrs_surface_model()
    assert model_symmetries(m, frame, 720) == (6, 0)
    assert model_symmetries(arrs_surface_model(circular=True), frame, 720) == (6, 0)
    assert model_symmetries(m, frame, 100) == (2, 0)  # only what the grid is closed under
    odd = SurfaceModel((Cylinder(0.6, 1.0, centre=(0, 0.1, 0), sides=8, phase=0.3),
                        PanelRing(0.56, 0.4, 0.7, centre=(0, 0.6, 0), n=5, front_optics=Optics(0.0, 1.0, 0.0))))
    assert model_symmetries(odd, frame, 720) == (1, None)
    shifted = SurfaceModel((Cylinder(0.8, 1.0, centre=(0.01, 0, 0), sides=6),
                            PanelRing(0.69, 0.6, 0.81, centre=(0.01, 0.5, 0))))
    assert model_symmetries(shifted, frame, 720) == (1, 0)  # off the axis: no rotation, the mirror stays
    rng = np.random.default_rng(8)
    R = pressure_symmetry._rotation(frame, math.pi / 3)
    M = pressure_symmetry._mirror(frame, 0.0)
    for _ in range(5):
        s = rng.standard_normal(3)
        s /= np.linalg.norm(s)
        T = solar_pressure_torque(s, 1.0, m)
        assert np.allclose(solar_pressure_torque(R @ s, 1.0, m), R @ T, rtol=0, atol=1e-13)
        assert np.allclose(solar_pressure_torque(M @ s, 1.0, m), -(M @ T), rtol=0, atol=1e-13)


def test_symmetric_build_gives_the_direct_values():
    m = arrs_surface_model()
    el = np.radians([-60.0, -20.0, 0.0, 30.0, 90.0])
    frame = azimuth_frame((0.0, 1.0, 0.0))
    direct = pressure_symmetry._unit_torques(m, frame, el, 24, (False, True))
    sym = pressure_symmetry._unit_torques(m, frame, el, 24, (False, True), pressure_symmetry._node_orbits(m, frame, 24))
    for law in (False, True):
        assert np.allclose(sym[law], direct[law], rtol=0, atol=1e-13)


def test_many_is_the_scalar_interpolant():
    """``many`` evaluates the same table as ``__call__`` (the fast-mode path of the solar source's batch):
    one elevation, a grid with 0 as a node, one without (linear across 0), and outside the grid."""
    m = arrs_surface_model()
    rng = np.random.default_rng(9)
    s = rng.standard_normal((200, 3))
    s /= np.linalg.norm(s, axis=1)[:, None]
    s[:, 1] *= 0.6
    p = rng.uniform(1e-6, 5e-6, 200)
    p[::9] = 0.0
    for el in (0.7, np.radians([-30.0, -10.0, 0.0, 10.0, 20.0, 30.0, 40.0]),
               np.radians([-15.0, -5.0, 5.0, 15.0, 25.0])):
        table = SolarTorqueTable(m, el, 24)
        scalar = np.array([table(si, pi) for si, pi in zip(s, p, strict=True)])
        n_out = table.outside
        batch = table.many(s, p)
        assert table.outside == 2 * n_out
        assert np.allclose(batch, scalar, rtol=0, atol=1e-14 * P_SUN)
        assert np.all(batch[::9] == 0.0)


def test_aerodynamic_table_many_is_its_call():
    table = AerodynamicTorqueTable.sphere(arrs_surface_model())
    rng = np.random.default_rng(10)
    u = -V * body_dirs(np.radians(rng.uniform(-20, 20, 30)), rng.uniform(0, 6.3, 30))
    u[3] = 0.0
    scalar = np.array([table(ui, RHO) for ui in u])
    assert np.allclose(table.many(u, RHO), scalar, rtol=0, atol=1e-14 * Q_DYN)
    assert np.all(table.many(u, 0.0) == 0.0)


def test_disk_cache_is_built_once_then_read(tmp_path, monkeypatch, caplog):
    """A coarse table of a small model: built with a log line and saved under its key; read back
    without building; a damaged file is built again; another model has another key."""
    monkeypatch.setenv(pressure_cache.CACHE_ENV, str(tmp_path))
    model = SurfaceModel((Cylinder(0.5, 0.4, sides=4, centre=(0, -0.1, 0)),
                          PanelRing(0.5, 0.3, 0.4, centre=(0, 0.1, 0), n=4)), name="cache-test")

    def fresh():
        pressure_cache._SPHERE_VALUES.clear()
        sp._SPHERE_TABLES.clear()

    fresh()
    with caplog.at_level(logging.INFO, logger=pressure_cache.__name__):
        t1 = SolarTorqueTable.sphere(model, step_deg=15.0)
    files = list(tmp_path.glob("*.npz"))
    assert len(files) == 1
    assert "building the pressure-torque tables" in caplog.text and "4-fold with mirror" in caplog.text
    s = body_dirs(np.radians([10.0, -35.0, 80.0]), [0.3, 2.0, 4.0])
    ref = t1.many(s, 1.0)

    def no_build(*args, **kwargs):
        raise AssertionError("built again")

    fresh()
    with monkeypatch.context() as mp:
        mp.setattr(pressure_cache, "_unit_torques", no_build)
        t2 = SolarTorqueTable.sphere(model, step_deg=15.0)
        t3 = AerodynamicTorqueTable.sphere(model, step_deg=15.0)
    assert np.array_equal(t2.many(s, 1.0), ref)
    assert t3.table.absorbing
    assert SolarTorqueTable.sphere(model, step_deg=15.0) is t2  # shared within the process
    fresh()
    files[0].write_bytes(b"not a table")
    caplog.clear()
    with caplog.at_level(logging.INFO, logger=pressure_cache.__name__):
        t4 = SolarTorqueTable.sphere(model, step_deg=15.0)
    assert "unreadable" in caplog.text
    assert np.array_equal(t4.many(s, 1.0), ref)
    other = SurfaceModel(model.parts, name="cache-test-2")
    SolarTorqueTable.sphere(other, step_deg=15.0)
    assert len(list(tmp_path.glob("*.npz"))) == 2
    fresh()


def test_fast_mode_batch_uses_the_fast_mode_table(monkeypatch):
    """With ``fast_mode`` the scalar torque is the paper's spin-cycle table, and so is the batch."""
    built = []

    class Small(SolarTorqueTable):
        def __init__(self, model, elevation, *a, **k):
            super().__init__(model, np.radians([-50.0, -45.0, -40.0, -35.0, -30.0]), 36)
            built.append(self)

    monkeypatch.setattr(sp, "SolarTorqueTable", Small)
    src = build_source("solar_pressure", {**ARRS, "fast_mode": True, "magnitude": 1e-6})
    assert len(built) == 1
    rng = np.random.default_rng(12)
    q = random_quaternions(rng, 40)
    env = solar_env(q, body_dirs(np.radians(rng.uniform(-48, -32, 40)), rng.uniform(0, 6.3, 40)))
    w = np.zeros((40, 3))
    assert np.allclose(src.batch(q, w, env), exact(src).batch(q, w, env), rtol=0, atol=1e-15 * 1e-6)
