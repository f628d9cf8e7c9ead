"""Large-angle acquisition of the spinner magnetic controller (issue 18, control/acquisition.py).

Fast checks (no plant): the vector filter finds any spin axis, 0..180 deg from the orbit normal, from
measurements generated here from the definitions (the on-board field's axial component, the nadir's
sine), consistently (chi-square); the cross-product law's achieved torque closes the angle at the
closed-form rate ``|T| (n . d)^2 / H`` without a spin torque, with the transverse dipole commutated
through a spin phase the law never sees; the hand-over state's Jacobian; the hysteresis.  Closed loop (slow):
``SCSIM_FULL=1`` runs the issue's acceptance set, 10 axis errors 0..180 deg and 20 random
attitudes on the shipped scenario, 40 orbits each (hours); shortened by default to a 60 deg start
through the hand-over to the 1 deg requirement on the suite's case (3x the dipole, 1 s step).  Quick:
the axis exactly anti-parallel to the orbit normal leaves it at the closed-form saturated rate.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spacecraft_sim import quaternion as quat
from spacecraft_sim.control.acquisition import (
    AcquisitionLogic,
    LargeAngleMode,
    SpinAxisVectorFilter,
    acquisition_torque,
    precession_dipole,
)
from spacecraft_sim.control.closed_loop import make_controller, reference_field_fn
from spacecraft_sim.control.from_scenario import load_config
from spacecraft_sim.control.kalman import OrbitGeometry
from spacecraft_sim.orbit import propagate

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "spinner_magnetic_control.yaml"
DEG = math.pi / 180.0
NT = 1e-9
CHI2_3_999 = 16.27  # chi-square, 3 dof, 99.9 %


@pytest.fixture(scope="module")
def orbit():
    cfg, _run = load_config(SCENARIO)
    geo = OrbitGeometry(cfg.elements, cfg.mu)
    tt = np.arange(0.0, 3000.0, 0.5)
    r, _v = propagate(cfg.elements, tt, cfg.mu)
    return geo, tt, reference_field_fn(cfg)(tt), r


def _axis(geo, tilt_deg, azimuth_deg=30.0):
    a, z = tilt_deg * DEG, azimuth_deg * DEG
    return math.cos(a) * geo.W + math.sin(a) * (math.cos(z) * geo.P + math.sin(z) * geo.Q)


def _run_filter(orbit, s, rng, mag_noise=100 * NT, roll_noise=0.1 * DEG, t_end=3000.0, q_rate=1e-9):
    """Feed the filter what the controller gets: the axial field every 0.5 s and, every 6 s, the roll
    when the scan cone meets the Earth (|roll| < the Earth's angular radius)."""
    _geo, tt, b, r = orbit
    f = SpinAxisVectorFilter(0.0, q_rate=q_rate)
    out = []
    for k, t in enumerate(tt[tt <= t_end]):
        f.predict(t)
        f.update(b[k], float(b[k] @ s) + mag_noise * rng.standard_normal(), mag_noise**2)
        if k % 12 == 0:
            z_o = -r[k] / np.linalg.norm(r[k])
            roll = math.asin(float(s @ z_o)) + roll_noise * rng.standard_normal()
            if abs(roll) < math.asin(6371e3 / np.linalg.norm(r[k])):
                f.update(z_o, math.sin(roll), (math.cos(roll) * roll_noise) ** 2)
        if k % 200 == 0:
            e = f.x - s
            out.append((t, float(e @ np.linalg.solve(f.P, e)), f.sigma(), math.acos(min(1.0, float(f.axis @ s)))))
    return out


@pytest.mark.parametrize("tilt", [0.0, 20.0, 90.0, 135.0, 179.0, 180.0])
def test_vector_filter_finds_the_axis_at_any_angle(orbit, tilt):
    """No prior knowledge (P0 = I/3): within 1000 s the axis is known to 0.5 deg, consistently."""
    geo = orbit[0]
    s = _axis(geo, tilt)
    hist = _run_filter(orbit, s, np.random.default_rng(int(tilt)))
    late = [h for h in hist if h[0] >= 1000.0]
    assert max(h[3] for h in late) < 0.5 * DEG  # achieved: < 0.15 deg
    assert max(h[2] for h in late) < 0.5 * DEG
    assert max(h[1] for h in hist) < CHI2_3_999  # never overconfident, from the first samples on


def test_vector_filter_is_consistent_over_random_axes(orbit):
    """NEES (3 dof) averaged over 20 random axes, at the samples after 500 s: inside the 99 % band
    of chi-square(3 N) / N at 90 % of them (the filter without process noise, as the truth here has
    none: with the controller's 1e-9 rad^2/s it is, by design, slightly conservative)."""
    rng = np.random.default_rng(7)
    nees = []
    for _ in range(20):
        v = rng.standard_normal(3)
        hist = _run_filter(orbit, v / np.linalg.norm(v), rng, t_end=1500.0, q_rate=0.0)
        nees.append([h[1] for h in hist if h[0] >= 500.0])
    mean = np.mean(nees, axis=0)  # per time, over the runs
    n = 20
    lo, hi = 3.0 - 2.58 * math.sqrt(6.0 / n), 3.0 + 2.58 * math.sqrt(6.0 / n)  # normal approx. of chi2(3n)/n
    assert np.mean((mean > lo) & (mean < hi)) > 0.9, mean


def test_roll_alone_cannot_tell_the_axis_from_its_mirror(orbit):
    """Why the magnetometer is needed: s and its mirror in the orbit plane have the same roll
    history (the nadir lies in the plane), and both W and -W read roll = 0; their axial fields differ
    by 2 (B . W) (s . W), which the out-of-plane field (80 deg inclination, dipole tilt) makes large."""
    geo, _tt, b, r = orbit
    s = _axis(geo, 40.0)
    mirror = s - 2.0 * float(s @ geo.W) * geo.W
    z_o = -r / np.linalg.norm(r, axis=1, keepdims=True)
    np.testing.assert_allclose(z_o @ s, z_o @ mirror, atol=1e-12)
    np.testing.assert_allclose(z_o @ geo.W, 0.0, atol=1e-9)
    assert np.max(np.abs(b @ geo.W)) > 20 * 100 * NT  # 20 magnetometer sigmas at least (achieved: 44)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.floats(-1, 1), min_size=3, max_size=3),
    st.lists(st.floats(-1, 1), min_size=3, max_size=3),
    st.floats(0.0, 2 * math.pi),
)
def test_precession_law_closes_the_angle_at_the_closed_form_rate(s_dir, b_dir, phase):
    """Achieved torque ``(T . n) n`` with ``n = B_t x s / |B_t|``: no spin torque, never away from the
    normal, ``d theta / dt = -(theta / tau) (n . d)^2``; the least dipole for it (normal to ``B``),
    commutated into a body of a spin phase the law never sees."""
    s, b = np.asarray(s_dir), np.asarray(b_dir)
    if np.linalg.norm(s) < 1e-2 or np.linalg.norm(b) < 1e-2:
        return
    s, b = s / np.linalg.norm(s), 3e-5 * b / np.linalg.norm(b)
    w, ref = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])
    h, tau = 8.4, 1500.0
    torque, theta = acquisition_torque(s, w, h, tau, ref)
    np.testing.assert_allclose(theta, math.acos(np.clip(s @ w, -1, 1)), atol=1e-12)
    assert abs(float(torque @ s)) <= 1e-8 * np.linalg.norm(torque)  # a precession torque
    np.testing.assert_allclose(np.linalg.norm(torque), h * theta / tau, rtol=1e-12)
    # a body frame with +y = s and an arbitrary spin phase
    x = np.cross(s, [0.3, 0.5, 0.8])
    x = quat.rotate(quat.from_axis_angle(s, phase), x / np.linalg.norm(x))
    c_ib = np.column_stack((x, s, np.cross(x, s)))  # body -> eci
    m_body, m_eci = precession_dipole(torque, b, s, c_ib.T @ b, np.array([0.0, 1.0, 0.0]))
    bt = b - (b @ s) * s
    if np.linalg.norm(bt) < 0.05 * np.linalg.norm(b):
        assert not np.any(m_body) and not np.any(m_eci)
        return
    np.testing.assert_allclose(c_ib @ m_body, m_eci, atol=1e-9 * np.linalg.norm(m_eci) + 1e-15)
    assert abs(float(m_eci @ b)) <= 1e-9 * np.linalg.norm(m_eci) * np.linalg.norm(b) + 1e-30  # least: normal to B
    n = np.cross(bt, s) / np.linalg.norm(bt)
    achieved = np.cross(m_eci, b)
    np.testing.assert_allclose(achieved, (torque @ n) * n, atol=1e-9 * np.linalg.norm(torque) + 1e-20)
    if theta > 1e-6:
        d = torque / np.linalg.norm(torque)
        rate = -float(achieved @ d) / h
        np.testing.assert_allclose(rate, -(theta / tau) * float(n @ d) ** 2, rtol=1e-9, atol=1e-15)


def test_law_at_the_antipode():
    w = np.array([0.0, 0.0, 1.0])
    torque, theta = acquisition_torque(-w, w, 8.4, 1500.0, np.array([1.0, 0.0, 0.0]))
    assert theta == pytest.approx(math.pi)
    np.testing.assert_allclose(torque, [8.4 * math.pi / 1500.0, 0.0, 0.0], rtol=1e-12)  # toward the reference
    assert float(np.cross(torque, -w) @ np.array([1.0, 0.0, 0.0])) == 0.0  # turns s within the P-W plane


def test_hysteresis_of_the_pointing_modes():
    logic = AcquisitionLogic(30 * DEG, 10 * DEG, 3 * DEG)
    seq = [(90, 40), (90, 2), (40, 2), (20, 2), (9, 5), (9, 2), (20, 2), (29, 2), (31, 2), (25, 2)]
    got = [logic(a * DEG, sg * DEG) for a, sg in seq]
    assert got == [(False, False), (True, False), (True, False), (True, False), (True, False), (False, True),
                   (False, False), (False, False), (True, False), (True, False)]


def test_handover_state_is_the_gnomonic_map_of_the_vector_estimate():
    cfg, _run = load_config(SCENARIO)
    ctl = make_controller(cfg, "kalman", 0.5)
    large = LargeAngleMode(ctl.p, 0.0)
    c = ctl.geometry.orbit_axes(0.7)
    s_orb = np.array([0.1, -0.05, 1.0])
    large.vf.x = 0.98 * (c.T @ s_orb)  # not of unit length: the gnomonic map ignores the scale
    rng = np.random.default_rng(1)
    a = rng.standard_normal((3, 3)) * 1e-3
    large.vf.P = a @ a.T
    x0, p0 = large.filter_start(c, 1e-5)
    np.testing.assert_allclose(x0[:2], s_orb[:2] / s_orb[2], rtol=1e-12)

    def gn(v):
        o = c @ v
        return np.array([o[0] / o[2], o[1] / o[2]])

    jac = np.column_stack([(gn(large.vf.x + 1e-7 * e) - gn(large.vf.x - 1e-7 * e)) / 2e-7 for e in np.eye(3)])
    np.testing.assert_allclose(p0[:2, :2], 4.0 * jac @ large.vf.P @ jac.T + (0.5 * DEG) ** 2 * np.eye(2), rtol=1e-6)
    np.testing.assert_allclose(p0[2:, 2:], 1e-10 * np.eye(2))


# --- closed loop ---------------------------------------------------------------------------------

FULL = os.environ.get("SCSIM_FULL") == "1"
SMALL_ERROR_SETTLING = 21200.5
"""s: the shipped scenario (20 deg, 10 % slow) settled in this before acquisition existed (measured on
the plain loop before the change; the 20 deg case never enters acquisition, so it is unchanged)."""


def _loop_case(tilt_deg, orbits, suite, **initial):
    from spacecraft_sim.control import robustness as rb
    from spacecraft_sim.scenario import load

    changes = rb._tilt(tilt_deg)
    changes.update({f"spacecraft.initial.{k}": v for k, v in initial.items()})
    if suite:  # the suite's shortened case (test_control_closed_loop.py): 3x the dipole, 1 s step
        changes.update({"step": "1 s", "integration_step": "0.5 s", "sensors.magnetometer.rate": "1 Hz",
                        "sensors.gyro.rate": "1 Hz", "torques.magnetic_actuator.max_dipole": "30 A*m^2"})
    return rb.variant(load(rb.SHIPPED), changes, orbits)


def _angle_history(scenario):
    from spacecraft_sim.analysis.control import pointing_angle
    from spacecraft_sim.control import robustness as rb
    from spacecraft_sim.simulate import simulate

    run = rb.recorded(scenario, simulate(scenario))
    return run, pointing_angle(run)


def test_acquisition_from_the_antipode_in_the_loop():
    """The axis exactly anti-parallel to the orbit normal (suite case, 1.5 orbits): the vector filter
    is confident and acquisition starts within a tenth of an orbit, and the axis then leaves the
    antipode at 0.5 to 1.1 times the rate bound of the precession dipole saturated on its axial coil
    (binding there: ``B_s ~ 0``), ``(m_max / H) int |B|^2 / |B_t| |n . d| dt`` at ``s = -W``
    (``n`` the unit precession direction, ``d`` the law's direction, toward P).  The margin above 1
    is for the axis moving off the antipode during the run."""
    sc = _loop_case(180.0, 1.5, suite=True)
    run, angle = _angle_history(sc)
    geo = OrbitGeometry(sc.orbit.elements(), sc.orbit.gravitational_parameter)
    t = run.t
    b = reference_field_fn(load_config(SCENARIO)[0])(t)
    s, d = -geo.W, geo.P
    bt = b - (b @ s)[:, None] * s
    n = np.cross(bt, s) / np.linalg.norm(bt, axis=1, keepdims=True)
    h = 8.0 * 10.0 * 2 * math.pi / 60.0
    rate_bound = 30.0 / h * np.sum(b * b, axis=1) / np.linalg.norm(bt, axis=1) * np.abs(n @ d)
    start = np.argmax(angle < math.pi - 0.5 * DEG)
    assert t[start] < 0.1 * 7159.0
    done = math.pi - angle[-1]
    bound = float(np.sum(rate_bound[start:]) * (t[1] - t[0]))
    print(f"\nantipode: left at {t[start]:.0f} s; turned {math.degrees(done):.1f} deg in "
          f"{(t[-1] - t[start]) / 7159:.2f} orbits, bound {math.degrees(bound):.1f} deg")
    assert 0.5 * bound < done < 1.1 * bound
    # the spin speed is held meanwhile (the precession dipole makes no spin torque)
    spin = run.omega[:, 1] / (2 * math.pi / 6.0) - 1.0
    assert np.max(np.abs(spin[t > 0.5 * 7159.0])) < 0.01


def _full_case(args):
    tilt, az, phase = args
    from spacecraft_sim.control import robustness as rb

    sc = _loop_case(tilt, 40, suite=False, tilt_azimuth=f"{az:.6g} deg", spin_phase=f"{phase:.6g} deg")
    from spacecraft_sim.simulate import simulate

    return tilt, rb.evaluate(f"{tilt:.1f}", sc, rb.recorded(sc, simulate(sc)))


@pytest.mark.slow
def test_every_initial_attitude_settles_within_40_orbits():
    """Issue 18's acceptance set on the shipped scenario, ``SCSIM_FULL=1``: 10 axis errors 0..180 deg
    (azimuth 30 deg as shipped) and 20 random attitudes (uniform on the sphere, random spin phase),
    40 orbits each (parallel; about 30 x 7 min of CPU): each settles (1 deg, 1 %) and holds it for at
    least the last 5 orbits; beyond 20 deg the orbits to settle grow no faster than the error; 20 deg
    is no slower than before acquisition existed.

    Shortened (default): 60 deg on the suite case (3x the dipole, 1 s step, 4 orbits), through
    acquisition, the hand-over and the paper's law: settled and held for the last orbit."""
    if not FULL:
        from spacecraft_sim.analysis.control import summarize

        sc = _loop_case(60.0, 4.0, suite=True)
        run, _angle = _angle_history(sc)
        summary = summarize(run, sc.controller.nominal_spin_rate)
        print(f"\n60 deg (suite): settled at {summary.settling_time / 7159:.2f} orbits, "
              f"final {summary.final_angle_deg:.3f} deg")
        assert summary.settling_time < run.t[-1] - 7159.0  # achieved: 2.79 orbits of 4
        assert summary.final_angle_deg < 0.3
        return
    from concurrent.futures import ProcessPoolExecutor

    rng = np.random.default_rng(18)
    cases = [(a, 30.0, 0.0) for a in np.linspace(0.0, 180.0, 10)] + [(20.0, 30.0, 0.0)]
    for _ in range(20):
        cases.append((math.degrees(math.acos(rng.uniform(-1, 1))), rng.uniform(0, 360), rng.uniform(0, 360)))
    with ProcessPoolExecutor(os.cpu_count() or 1) as ex:
        results = list(ex.map(_full_case, cases))
    for tilt, r in results:
        print(f"\n{tilt:6.1f} deg: {r.orbits_to_settle:.2f} orbits, held {r.held_angle_deg:.3f} deg "
              f"{100 * r.held_spin_error:.2f} %")
        assert r.settled and r.held_angle_deg < 1.0 and r.held_spin_error < 0.01
    ref = next(r for tilt, r in results if tilt == 20.0)
    assert ref.settling_time <= SMALL_ERROR_SETTLING
    for tilt, r in results:
        if tilt > 20.0:
            assert r.orbits_to_settle <= ref.orbits_to_settle * tilt / 20.0, (tilt, r.orbits_to_settle)


def test_robustness_variants_and_summary():
    """The table's plumbing: a case's changes land in the scenario, and a 7-orbit run whose axis is
    2 deg off the orbit normal until t_s and 0.5 deg after (spin 0.3 % off) reads as settled at t_s,
    holding 0.5 deg and 0.3 % over the last 5 orbits, with the energy of the dipole until t_s."""
    from spacecraft_sim.analysis.bags import RecordedRun
    from spacecraft_sim.control import robustness as rb
    from spacecraft_sim.scenario import load

    base = load(rb.SHIPPED)
    sc = rb.variant(base, {"spacecraft.initial.tilt_from_orbit_normal": "135 deg",
                           "torques.magnetic_actuator.max_dipole": "5 A*m^2"}, 2.0)
    assert sc.spacecraft.initial.tilt_from_orbit_normal == pytest.approx(135 * DEG)
    assert sc.torques["magnetic_actuator"].max_dipole == 5.0
    assert sc.spacecraft.initial.spin_rate == base.spacecraft.initial.spin_rate
    el = sc.orbit.elements()
    geo = OrbitGeometry(el, sc.orbit.gravitational_parameter)
    t = np.arange(0.0, 7.0 * 7159.0, 10.0)
    r, v = propagate(el, t, sc.orbit.gravitational_parameter)
    t_s = 10000.0  # 1.4 orbits: 5.6 orbits of holding follow
    tilt = np.where(t < t_s, 2.0 * DEG, 0.5 * DEG)
    q = np.array([quat.from_axis_angle(geo.P, -a) for a in tilt])  # quat: body -> eci
    base_q = quat.from_dcm(np.column_stack((geo.P, geo.W, np.cross(geo.P, geo.W))))  # body y = W
    q = np.array([quat.multiply(qi, base_q) for qi in q])
    w0 = sc.controller.nominal_spin_rate
    omega = np.tile([0.0, 1.003 * w0, 0.0], (t.size, 1))
    run = RecordedRun("synthetic", np.round(t * 1e9).astype(np.int64), q, omega, r=r, v=v,
                      dipole=np.ones((t.size, 3)))
    res = rb.evaluate("synthetic", sc, run)
    assert res.orbit_period == pytest.approx(7159.0, abs=1.0)  # the scenario's 300 x 3000 km orbit
    assert res.settling_time == pytest.approx(t_s, abs=10.0)
    assert res.settled and res.held_angle_deg == pytest.approx(0.5, abs=1e-6)
    assert res.held_spin_error == pytest.approx(0.003, rel=1e-9)
    assert res.energy_sq == pytest.approx(3.0 * t_s, rel=1e-3)  # |m|^2 = 3 until settling
