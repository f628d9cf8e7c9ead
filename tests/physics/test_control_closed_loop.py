"""Closed loop: the paper's magnetic controller (EKF + minimum-energy pointing) against the simple one.

Suite case (shortened, < 60 s wall): the scenario ``scenarios/spinner_magnetic_control.yaml``
with three times the dipole (30 A m^2 per axis) and a 1 s control step over 12000 s (1.7 orbits).
``SCSIM_FULL=1`` runs the scenario as written (10 A m^2, 0.5 s step, 5 orbits; ~1 min per
controller).  The numbers of both controllers are printed (``pytest -s``).
"""

from __future__ import annotations

import math
import os
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spacecraft_sim import quaternion as quat
from spacecraft_sim.control.closed_loop import (
    ClosedLoopResult,
    make_controller,
    run_closed_loop,
)
from spacecraft_sim.control.from_scenario import load_config
from spacecraft_sim.control.magnetic_controller import MODE_COMBINED, MODE_POINT, MODE_SPIN, ModeLogic
from spacecraft_sim.torques.magnetic_actuator import magnetic_torque

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "spinner_magnetic_control.yaml"
FULL = os.environ.get("SCSIM_FULL") == "1"
DEG = math.pi / 180.0


def _case():
    cfg, run = load_config(SCENARIO)
    if FULL:
        return cfg, run["duration"], run["step"]
    return replace(cfg, max_dipole=30.0, substeps=2), 12000.0, 1.0


@pytest.fixture(scope="module")
def runs() -> dict[str, ClosedLoopResult]:
    cfg, duration, step = _case()
    out = {}
    for kind in ("kalman", "simple"):
        out[kind] = run_closed_loop(cfg, make_controller(cfg, kind, step), duration, step)
    lines = ["", f"closed loop ({'full' if FULL else 'suite'} case): {duration:.0f} s, step {step} s"]
    for kind, r in out.items():
        ts = r.settling_time()
        e2 = r.energy_until(ts) if math.isfinite(ts) else r.energy_sq
        e1 = r.energy_until(ts, squared=False) if math.isfinite(ts) else r.energy_abs
        lines.append(
            f"  {kind:7s} settle(1 deg, 1 %) {ts:8.0f} s  E2={e2:.3e} A^2m^4s  E1={e1:.3e} A m^2 s"
            f" ({'to settle' if math.isfinite(ts) else 'whole run'})  final angle {math.degrees(r.angle[-1]):.3f} deg"
            f"  spin err {r.spin_rate[-1] / r.nominal_spin_rate - 1:+.4f}  wall {r.wall_time:.1f} s"
        )
    print("\n".join(lines))
    return out


def test_paper_controller_points_and_holds(runs):
    r = runs["kalman"]
    cfg, duration, _step = _case()
    ts = r.settling_time(1.0 * DEG, 0.01)
    assert ts < duration - 2000.0, ts
    after = r.t >= ts
    assert np.all(r.angle[after] < 1.0 * DEG)
    assert np.all(np.abs(r.spin_rate[after] / cfg.nominal_spin_rate - 1.0) < 0.01)
    # and it keeps improving: the last 1000 s are well inside the 1 deg requirement
    assert np.max(r.angle[r.t > duration - 1000.0]) < 0.3 * DEG
    # the three modes were all used, in order SPIN -> COMBINED -> POINT
    modes = r.mode[r.mode >= 0]
    assert modes[0] == MODE_SPIN and modes[-1] == MODE_POINT and np.any(modes == MODE_COMBINED)


def test_filter_tracks_true_yaw_in_the_loop(runs):
    r = runs["kalman"]
    late = r.t > 0.25 * r.t[-1]
    err = np.abs(r.yaw_estimate[late] - r.yaw_true[late])
    # roll noise 0.1 deg, nutation and unmodelled gravity gradient: within 0.3 deg
    assert np.percentile(err, 99) < 0.3 * DEG


def test_paper_controller_beats_simple_controller(runs):
    k, s = runs["kalman"], runs["simple"]
    tk, ts = k.settling_time(), s.settling_time()
    assert tk < ts  # the simple controller is slower (inf: not settled in the run)
    # at the paper controller's settling time the simple one is still far off
    assert s.angle[np.searchsorted(s.t, tk)] > 3.0 * DEG


def test_dipole_within_limits(runs):
    cfg, _d, _s = _case()
    for r in runs.values():
        assert np.all(np.abs(r.dipole) <= np.broadcast_to(cfg.max_dipole, (3,)) * (1 + 1e-12))


def test_mode_logic_thresholds_and_hysteresis():
    logic = ModeLogic(high=0.03, low=0.005, hysteresis=0.0025)
    seq = [0.10, 0.031, 0.029, 0.0274, 0.02, 0.006, 0.0049, 0.007, 0.0076, 0.004, 0.04, 0.028, 0.0276]
    got = [logic(e) for e in seq]
    S, C, P = MODE_SPIN, MODE_COMBINED, MODE_POINT
    assert got == [S, S, S, C, C, C, P, P, C, P, S, S, S]
    assert logic(-0.02) == C  # the sign of the error does not matter


@settings(max_examples=50, deadline=None)
@given(
    st.lists(st.floats(-1, 1), min_size=3, max_size=3),
    st.floats(0.7, 1.3),
    st.lists(st.floats(-0.02, 0.02), min_size=2, max_size=2),
)
def test_spin_and_nutation_laws_push_the_right_way(bdir, spin_ratio, wt):
    """Spin dipole: perpendicular to the spin axis, (m x B) . s opposes the spin error; nutation
    dipole: its torque has a negative component along the transverse rate."""
    b = np.asarray(bdir, dtype=float)
    if np.linalg.norm(b) < 1e-3 or np.linalg.norm(np.cross(b, [0, 1, 0])) < 1e-3:
        return
    b = 3e-5 * b / np.linalg.norm(b)
    cfg, _d, step = _case()
    ctl = make_controller(cfg, "simple", step)
    s = ctl.s_body
    w0 = cfg.nominal_spin_rate
    for mode in (MODE_SPIN, MODE_COMBINED):
        m, _k = ctl._spin_dipole(mode, spin_ratio * w0, b)
        assert abs(m @ s) < 1e-12 * max(1.0, np.linalg.norm(m))
        spin_torque = magnetic_torque(m, b) @ s
        if abs(spin_ratio - 1) > 1e-6:
            assert spin_torque * (spin_ratio - 1.0) < 0.0
    w_t = np.array([wt[0], 0.0, wt[1]])
    if np.linalg.norm(w_t) > 1e-6:
        m = ctl._nutation_dipole(w_t, b)
        assert magnetic_torque(m, b) @ w_t <= 1e-18


def test_latency_compensation_rotates_the_field_with_the_spin():
    """The field the controller uses is the body field predicted to the middle of the interval the
    command acts over: for a pure spin it is the true body field then."""
    cfg, _d, step = _case()
    ctl = make_controller(cfg, "simple", step)
    w = np.array([0.0, cfg.nominal_spin_rate, 0.0])
    b_eci = np.array([1e-5, 2e-5, -3e-5])
    q0 = quat.from_axis_angle([0.3, 1.0, -0.2], 0.7)
    b_now = quat.rotate_inverse(q0, b_eci)
    b_pred, _wt, _ws = ctl._predict_body(b_now, w)
    q_later = quat.multiply(q0, quat.from_axis_angle([0, 1, 0], cfg.nominal_spin_rate * ctl.delay))
    np.testing.assert_allclose(b_pred, quat.rotate_inverse(q_later, b_eci), atol=1e-18)


def test_scenario_file_loads():
    cfg, run = load_config(SCENARIO)
    assert run["step"] == 0.5 and run["duration"] > 0
    assert cfg.elements.e == pytest.approx(2700.0 / (2 * 6378.137 + 3300.0), rel=1e-9)
    assert cfg.initial["spin_rate"] == pytest.approx(0.9 * cfg.nominal_spin_rate)
    assert cfg.initial["tilt_from_orbit_normal"] == pytest.approx(20 * DEG)


def test_transverse_rate_prediction_follows_free_nutation():
    """The nutation-damping law uses w_t predicted by the free-nutation solution (dynamics.py)."""
    from spacecraft_sim.dynamics import AxisymmetricFreeMotion

    cfg, _d, step = _case()
    ctl = make_controller(cfg, "simple", step)
    it, ia = ctl.p.transverse_inertia, ctl.p.axial_inertia
    w0 = np.array([0.01, cfg.nominal_spin_rate, -0.004])
    free = AxisymmetricFreeMotion(it, ia, w0)
    _b, w_t_pred, _ws = ctl._predict_body(np.array([1e-5, 0, 0]), w0)
    expect = free.body_rate(ctl.delay)
    np.testing.assert_allclose(w_t_pred, [expect[0], 0.0, expect[2]], atol=1e-15)


@pytest.mark.parametrize("damped", [True, False])
def test_nutation_is_damped_actively(damped):
    """A 1 deg nutation cone at nominal spin, axis on the orbit normal: the damping removes it
    (time constant ~2 tau_n: the torque's component along B is lost), pointing notwithstanding."""
    cfg, _run = load_config(SCENARIO)
    initial = dict(
        cfg.initial, spin_rate=cfg.nominal_spin_rate, tilt_from_orbit_normal=0.0, cone_angle=1 * DEG
    )
    cfg = replace(cfg, initial=initial, max_dipole=10.0)
    tau = 300.0 if damped else 1e12
    r = run_closed_loop(cfg, make_controller(cfg, "kalman", 1.0, nutation_time_constant=tau), 2400.0, 1.0)
    # transverse body rate: the nutation amplitude (I_t w_t = I_a w_s tan(cone))
    w_t = np.hypot(r.omega[:, 0], r.omega[:, 2])
    first = w_t[r.t < 60.0].max()
    last = w_t[r.t > 2340.0].max()
    assert first == pytest.approx(math.tan(1 * DEG) * 8.0 / 6.4 * cfg.nominal_spin_rate, rel=0.05)
    if damped:
        assert last < 0.15 * first
    else:
        assert last > 0.8 * first


def test_loop_is_deterministic():
    cfg, _d, step = _case()
    a = run_closed_loop(cfg, make_controller(cfg, "kalman", step), 300.0, step)
    b = run_closed_loop(cfg, make_controller(cfg, "kalman", step), 300.0, step)
    np.testing.assert_array_equal(a.angle, b.angle)
    np.testing.assert_array_equal(a.dipole, b.dipole)
    c = run_closed_loop(replace(cfg, seed=cfg.seed + 1), make_controller(cfg, "kalman", step), 300.0, step)
    assert not np.array_equal(a.dipole, c.dipole)  # the seed drives the sensor noise
