"""Attitude deviations against an untorqued twin (seed 000, Tables 2 and 3, additive property)."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid
from scipy.spatial.transform import Rotation

from spacecraft_sim import quaternion as quat
from spacecraft_sim.analysis import (
    PAPER_SUSPECT,
    PAPER_TABLE2,
    PAPER_TABLE3,
    PAPER_TIMES_MIN,
    Deviations,
    additive_residual,
    deviations,
    euler312_series,
    inertial_momentum,
    momentum_precession,
    prediction_time,
    spin_rate_change,
    table,
    to_csv,
    to_markdown,
)
from spacecraft_sim.constants import ARCSEC, RPM
from spacecraft_sim.environment import environment_model
from spacecraft_sim.scenario import load
from spacecraft_sim.simulate import simulate

ARRS = Path(__file__).resolve().parents[2] / "scenarios" / "arrs.yaml"
DURATION = "5 min"
SPIN = 3.0 * RPM


# --- Simulated runs (shared by the physics tests: ~1 s each) -------------------------------------


@pytest.fixture(scope="module")
def runs():
    scenario = load(ARRS).with_overrides(duration=DURATION)
    out = {"scenario": scenario, "reference": simulate(scenario, sources=[])}
    for name in ("eddy_current", "residual_magnetic", "gravity_gradient"):
        out[name] = simulate(scenario, sources=[name])
    out["eddy_current+residual_magnetic"] = simulate(scenario, sources=["eddy_current", "residual_magnetic"])
    return out


def _dev(runs, name):
    ref = runs["reference"]
    return deviations(ref.t, runs[name].q, ref.q)


# --- 3-1-2 series ------------------------------------------------------------------------------


def test_euler312_series_matches_scipy():
    """The series' angles against scipy's intrinsic Z-X-Y (an outside oracle), for unnormalised q."""
    rng = np.random.default_rng(0)
    q = rng.normal(size=(200, 4)) * rng.uniform(0.5, 2.0, size=(200, 1))
    psi, phi, theta = euler312_series(q)
    want = Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_euler("ZXY")  # scipy: scalar last
    np.testing.assert_allclose(quat.wrap_angle(psi - want[:, 0]), 0.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(phi, want[:, 1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(quat.wrap_angle(theta - want[:, 2]), 0.0, rtol=0, atol=1e-12)


def test_inertial_momentum_closed_form():
    """Body turned 90 deg about z: the body x rate's momentum ``I_x w`` points along inertial y;
    a spinner about body y at the 3-1-2 angles has ``H = I_y w`` along its inertial spin axis."""
    inertia = np.diag([54.2, 65.0, 54.2])
    q = quat.from_axis_angle([0, 0, 1], np.pi / 2)
    h = inertial_momentum(np.array([q, 2.0 * q]), np.array([[0.3, 0, 0], [0.3, 0, 0]]), inertia)
    np.testing.assert_allclose(h, [[0, 54.2 * 0.3, 0]] * 2, atol=1e-13)
    psi, phi = 0.4, -0.2
    q = quat.quaternion_from_euler312(psi, phi, 1.1)
    axis = [-np.cos(phi) * np.sin(psi), np.cos(phi) * np.cos(psi), np.sin(phi)]  # C[1], the body y
    np.testing.assert_allclose(inertial_momentum(q, [0, SPIN, 0], np.diag(inertia))[0],
                               65.0 * SPIN * np.array(axis), rtol=0, atol=1e-14)


def test_unwrapping_follows_several_spin_turns():
    # 5 min at 3 rpm = 15 turns of theta, with psi drifting through the +-pi cut as well.
    t = np.arange(0.0, 300.0, 0.1)
    psi_true = np.pi - 0.1 + 1e-3 * t  # crosses the +-pi cut at t = 100 s
    phi_true = np.radians(-8.2) + 0.01 * np.sin(0.377 * t)
    theta_true = 0.2 + SPIN * t
    # the attitudes built by scipy (intrinsic Z, X, Y), not by our own inverse
    q = Rotation.from_euler("ZXY", np.stack([psi_true, phi_true, theta_true], axis=1)).as_quat(scalar_first=True)
    psi, phi, theta = euler312_series(q)
    np.testing.assert_allclose(theta - theta[0], theta_true - theta_true[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(psi - psi[0], psi_true - psi_true[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(phi, phi_true, rtol=0, atol=1e-12)
    assert (theta[-1] - theta[0]) / (2 * np.pi) == pytest.approx(SPIN * t[-1] / (2 * np.pi), abs=1e-12)


# --- Deviations: exact identities ---------------------------------------------------------------


def test_run_against_itself_is_exactly_zero(runs):
    run = runs["eddy_current"]
    d = deviations(run.t, run.q, run.q)
    for a in (d.d_psi, d.d_phi, d.d_theta):
        assert np.all(a == 0.0)
    assert np.all(
        momentum_precession(run.q, run.omega, runs["scenario"].spacecraft.inertia, run.q, run.omega) == 0.0
    )
    assert np.all(spin_rate_change(run.omega, run.omega) == 0.0)


def test_pure_spin_rate_offset_gives_linear_delta_theta():
    # Same spin axis (psi, phi fixed), spin rates w and w + dw: d_theta = dw t (run minus reference)
    # over 15 turns, even when the two thetas sit on opposite sides of the +-pi cut.
    t = np.arange(0.0, 300.0 + 1e-9, 0.1)
    dw = 2e-5  # rad/s: 1238 arcsec at 300 s
    psi0, phi0, th0 = np.radians(-142.5), np.radians(-8.2), np.pi - 1e-3
    q_ref = np.array([quat.quaternion_from_euler312(psi0, phi0, th0 + SPIN * tk) for tk in t])
    q_run = np.array([quat.quaternion_from_euler312(psi0, phi0, th0 + (SPIN + dw) * tk) for tk in t])
    d = deviations(t, q_run, q_ref)
    np.testing.assert_allclose(d.d_theta, dw * t, rtol=0, atol=1e-11)
    np.testing.assert_allclose(d.d_psi, 0.0, atol=1e-12)
    np.testing.assert_allclose(d.d_phi, 0.0, atol=1e-12)
    # Reference minus run is the negative: the sign convention is run minus reference.
    np.testing.assert_allclose(deviations(t, q_ref, q_run).d_theta, -dw * t, rtol=0, atol=1e-11)


def test_momentum_precession_of_a_rotated_twin():
    # The run is the reference rotated about an inertial axis by alpha: H turns by alpha exactly.
    rng = np.random.default_rng(1)
    inertia = np.diag([73.49, 88.13, 73.49])
    q_ref = rng.normal(size=(50, 4))
    q_ref /= np.linalg.norm(q_ref, axis=1, keepdims=True)
    omega = np.tile([0.004, SPIN, 0.0], (50, 1))
    h_dir = np.array([quat.rotate(q, inertia @ w) for q, w in zip(q_ref, omega, strict=True)])
    alpha = 7.0 * ARCSEC
    q_run = []
    for q, h in zip(q_ref, h_dir, strict=True):
        axis = np.cross(h, rng.normal(size=3))  # any axis perpendicular to H
        q_run.append(quat.multiply(quat.from_axis_angle(axis, alpha), q))
    ang = momentum_precession(np.array(q_run), omega, inertia, q_ref, omega)
    np.testing.assert_allclose(ang, alpha, rtol=1e-9)


# --- Eddy-current spin decay against quadrature --------------------------------------------------


def test_eddy_current_delta_theta_matches_quadrature(runs):
    """Sphere eddy torque: d omega_y/dt = -K B_perp^2 omega_y / I_y (+ nutation terms), twice integrated.

    With I_x = I_z the Euler equation for omega_y has no gyroscopic term, so omega_y obeys
    ``I_y dw_y/dt = tau_y = -K B_perp^2 w_y + K B_y (w_x B_x + w_z B_z)``; the second term is the
    nutation coupling in the torque.  The transverse rate w_perp (~0.004 rad/s) turns in inertial
    space with the coning, at H / I_x = (I_y / I_x) w_y, so the term mostly oscillates (its effect
    on omega_y below ``2 K |B_y| B_perp w_perp / (I_y H / I_x)``); but w_perp points along the
    spin axis's displacement from H, whose part of B_y oscillates in phase with it, which leaves a
    secular part ~ ``(a / 2) (w_perp / w_y)`` (~7e-5) of the main term (``a`` = the 0.61 deg
    half-cone angle).  Bound used: ``a (w_perp / w_y) |d omega_y|`` plus the oscillating part.
    The reference's omega_y is exactly constant.

    Kinematics add a second, larger coupling: ``theta_dot = w_y - psi_dot sin(phi)``.  The spin axis
    cones about H with the half-angle ``a`` at ``H / I_x``; the slower run cones slower, its coning
    phase lagging the reference's by ``(I_y / I_x) * d_theta``, so the -psi_dot sin(phi) term shifts
    by up to ``a |tan(phi)| (I_y / I_x) |d_theta|`` -- ~0.2 % of d_theta for ARRS (a = 0.61 deg,
    phi ~ -8.5 deg): that is the honest tolerance of d_theta vs the quadrature, not round-off.  In
    the first tens of seconds a third term dominates: the transverse eddy torque precesses H
    (Vinti's precession), which turns the 3-1-2 node and so theta by ~|tan(phi)| times that angle.
    """
    sc, ref, run = runs["scenario"], runs["reference"], runs["eddy_current"]
    t = ref.t
    k = sc.torques["eddy_current"].k
    inertia = sc.spacecraft.inertia
    ix, iy = inertia[0, 0], inertia[1, 1]
    assert inertia[2, 2] == ix  # the premise of the omega_y equation

    b_eci = environment_model(sc).sample(t).b_eci
    c = np.stack([quat.dcm(q) for q in ref.q])  # body -> eci
    b_body = np.einsum("nji,nj->ni", c, b_eci)
    b_perp2 = b_body[:, 0] ** 2 + b_body[:, 2] ** 2
    w0 = ref.omega[0, 1]
    assert np.all(ref.omega[:, 1] == w0)

    wy = w0 * np.exp(-cumulative_trapezoid(k * b_perp2 / iy, t, initial=0.0))
    dw_quad = wy - w0
    dtheta_quad = cumulative_trapezoid(dw_quad, t, initial=0.0)

    # The coning of the reference: half-angle a of the spin axis about H.
    h = np.array([quat.rotate(q, inertia @ w) for q, w in zip(ref.q, ref.omega, strict=True)])
    y_axis = np.array([quat.rotate(q, [0.0, 1.0, 0.0]) for q in ref.q])
    cone = np.arccos(np.clip(np.sum(h * y_axis, axis=1) / np.linalg.norm(h, axis=1), -1, 1)).max()
    assert cone == pytest.approx(np.radians(0.61), rel=1e-3)

    # 1) omega_y: within the bound of the nutation term of tau_y.
    w_perp = np.hypot(ref.omega[:, 0], ref.omega[:, 2]).max()
    coning_rate = iy / ix * w0
    dw_osc = 2.0 * k * np.abs(b_body[:, 1]).max() * np.sqrt(b_perp2.max()) * w_perp / (iy * coning_rate)
    dw_secular = cone * w_perp / w0
    dw_sim = spin_rate_change(run.omega, ref.omega)
    assert np.all(np.abs(dw_sim - dw_quad) <= dw_secular * np.abs(dw_quad) + dw_osc)
    assert abs(dw_sim[-1] - dw_quad[-1]) < 2e-4 * abs(dw_quad[-1])

    # 2) delta-theta: within the coning-phase coupling plus the omega_y bound integrated.
    d = deviations(t, run.q, ref.q)
    _psi, phi, _theta = euler312_series(ref.q)
    coupling = cone * np.abs(np.tan(phi)).max() * iy / ix
    assert coupling < 2.2e-3  # the coning coupling of this geometry (a |tan phi| I_y / I_x) stays small
    # The transverse eddy torque, ~ K B_y B_perp w_y, precesses H at most at K |B_y| B_perp / I_y:
    # moving the node of the spin axis, that shifts theta by up to |tan(phi)| times that angle.
    precession_bound = k * np.max(np.abs(b_body[:, 1]) * np.sqrt(b_perp2)) / iy * t
    precession = momentum_precession(run.q, run.omega, inertia, ref.q, ref.omega)
    assert np.all(precession <= precession_bound + 1e-15)
    assert precession[-1] > 0.3 * precession_bound[-1]  # the torque is coherent in inertial space
    envelope = (
        (1.1 * coupling + dw_secular) * np.abs(dtheta_quad)
        + dw_osc * t
        + 1.1 * np.abs(np.tan(phi)).max() * precession_bound
    )
    err = np.abs(d.d_theta - dtheta_quad)
    assert np.all(err <= envelope)
    # At the end of the run (and so at the paper's 5-min mark): within 0.2 %.
    assert abs(d.d_theta[-1] - dtheta_quad[-1]) < 2e-3 * abs(dtheta_quad[-1])
    assert d.d_theta[-1] < 0.0  # spin decay, run minus reference
    at5 = float(d.at(300.0)["d_theta"]) / ARCSEC
    print(
        f"\neddy current (sphere, K = {k:.4g} N m s/T^2): d_theta at 5 min {at5:+.3f} arcsec "
        f"(run of {t[-1] / 60:g} min: quadrature {dtheta_quad[-1] / ARCSEC:+.3f} at the end; "
        f"max |diff| {err.max() / ARCSEC:.4f} arcsec = {err.max() / abs(dtheta_quad[-1]):.2%} of the final, "
        f"<= {np.max(err[1:] / envelope[1:]):.2f} of the envelope); "
        f"paper Table 2 at 5 min: {PAPER_TABLE2['d_theta']['eddy_current'][0]:+.1f} arcsec"
    )


# --- Additive property (seed 000) ---------------------------------------------------------------


def test_additive_property_two_torques(runs):
    total = _dev(runs, "eddy_current+residual_magnetic")
    parts = [_dev(runs, "eddy_current"), _dev(runs, "residual_magnetic")]
    res = additive_residual(total, parts)
    print(
        f"\nadditive residual, eddy + residual magnetic over {DURATION}: "
        + ", ".join(f"{a} {v:.2e}" for a, v in res.items())
        + " arcsec"
    )
    for a in ("d_psi", "d_phi", "d_theta"):
        assert res[a] < 1.5
    # Not trivially small: each part moves theta by several arcsec and the sum matches the total.
    assert abs(parts[0].d_theta[-1]) > 5 * ARCSEC and abs(parts[1].d_theta[-1]) > 1 * ARCSEC
    # The same numbers through the Deviations arithmetic.
    diff = total - (parts[0] + parts[1])
    assert np.max(np.abs(diff.d_theta)) / ARCSEC == pytest.approx(res["d_theta"], rel=1e-12)


def test_table_against_paper_printed(runs):
    devs = {n: _dev(runs, n) for n in ("residual_magnetic", "eddy_current", "gravity_gradient")}
    rows = table(devs, times_min=(1, 2.5, 5, 10))
    # Sampling at grid times returns the sample itself; beyond the run it is NaN.
    i5 = int(np.argmin(np.abs(runs["reference"].t - 300.0)))
    assert rows[2].d_theta["eddy_current"] == devs["eddy_current"].d_theta[i5] / ARCSEC
    assert math.isnan(rows[3].d_theta["eddy_current"])
    md = to_markdown(rows, paper=PAPER_TABLE2)
    assert "eddy_current (paper)" in md and "-20.60" in md
    print("\n" + md)


# --- Table helpers, prediction time ---------------------------------------------------------------


def _synthetic(t, d_theta, d_phi=None):
    z = np.zeros_like(t)
    return Deviations(t, z.copy(), z.copy() if d_phi is None else d_phi, d_theta)


def test_table_interpolates_and_csv_round_trips(tmp_path):
    t = np.arange(0.0, 45 * 60 + 7.0, 7.0)  # 7 s grid to 2702 s: most 5-min marks fall between samples
    rate = -1.3 * ARCSEC / 60.0
    d = _synthetic(t, rate * t, 0.5 * ARCSEC * np.ones_like(t))
    rows = table({"a": d, "b": d + d})
    assert [r.time_min for r in rows] == list(PAPER_TIMES_MIN)
    for r in rows:
        assert r.d_theta["a"] == pytest.approx(-1.3 * r.time_min, rel=1e-12)  # linear: exact
        assert r.d_theta["b"] == pytest.approx(-2.6 * r.time_min, rel=1e-9)
        assert r.d_phi["a"] == pytest.approx(0.5, rel=1e-12)
    text = to_csv(rows, tmp_path / "t.csv")
    assert (tmp_path / "t.csv").read_text() == text
    parsed = list(csv.DictReader(io.StringIO(text)))
    assert len(parsed) == 9 and float(parsed[8]["b_d_theta_arcsec"]) == pytest.approx(-2.6 * 45)
    md = to_markdown(rows)
    assert md.count("| 45 |") == 2  # one d_theta block, one d_phi block


def test_prediction_time():
    t = np.arange(0.0, 2700.0 + 1e-9, 0.1)
    truth = _synthetic(t, -2e-3 * t**2 * ARCSEC, 0.02 * t * ARCSEC)
    assert prediction_time(truth, truth) == math.inf
    # The model misses a phi drift of 0.05 arcsec/s: it leaves the 14 arcsec band after 280 s.
    model = _synthetic(t, truth.d_theta, truth.d_phi - 0.05 * t * ARCSEC)
    tp = prediction_time(model, truth)
    assert 280.0 < tp <= 280.0 + 0.1 + 1e-9
    # Only theta checked: never.
    assert prediction_time(model, truth, angles=("d_theta",)) == math.inf


# --- The paper's tables as data ---------------------------------------------------------------


def test_paper_tables_are_self_consistent():
    """Row sums of Table 2's five columns match its "sum, 1-5" within rounding, except the flagged
    entries; Table 3's sums are Table 2's columns added."""
    t2, t3 = PAPER_TABLE2, PAPER_TABLE3
    parts = ("residual_magnetic", "eddy_current", "gravity_gradient", "aerodynamic", "solar")
    for angle in ("d_theta", "d_phi"):
        for i, m in enumerate(PAPER_TIMES_MIN):
            s = sum(t2[angle][p][i] for p in parts)
            flagged = any(("table2", angle, p, m) in PAPER_SUSPECT for p in parts + ("sum_1_5",))
            if flagged:
                continue
            assert s == pytest.approx(t2[angle]["sum_1_5"][i], abs=0.5), (angle, m)
    # The flagged d_theta rows are consistent once the suspect sign is flipped.
    s40 = sum(t2["d_theta"][p][7] for p in parts) + 2 * 97.9
    assert s40 == pytest.approx(t2["d_theta"]["sum_1_5"][7], abs=0.7)
    s10 = sum(t2["d_theta"][p][1] for p in parts) + 2 * 0.97
    assert s10 == pytest.approx(t2["d_theta"]["sum_1_5"][1], abs=0.1)
    for i, m in enumerate(PAPER_TIMES_MIN):
        s12 = t2["d_theta"]["residual_magnetic"][i] + t2["d_theta"]["eddy_current"][i]
        assert t3["d_theta"]["sum_1_2"][i] == pytest.approx(s12, abs=0.15)
        s125 = s12 + abs(t2["d_theta"]["solar"][i])  # solar spins up: +97.9 at 40 min
        assert t3["d_theta"]["sum_1_2_5"][i] == pytest.approx(s125, abs=0.15)
        if ("table3", "d_theta", "total", m) not in PAPER_SUSPECT:
            assert t3["d_theta"]["total"][i] == t2["d_theta"]["total"][i]
    assert all(len(v) == 9 for tab in (t2, t3) for blk in tab.values() for v in blk.values())
    assert math.isnan(t3["d_phi"]["total"][4]) and t3["d_phi"]["total"][2] == 56.5
    assert t2["d_theta"]["solar"][7] == -97.9 and t2["d_phi"]["total"][2] == -56.5  # printed values kept


# --- The paper's delta-phi convention and the spin average (docs/table2.md) ----------------------


def test_paper_convention_is_the_inertial_frame_turned_about_x():
    """Reading both runs in ECI turned 180 deg about X gives exactly (-d_psi, -d_phi, d_theta)."""
    from spacecraft_sim.analysis.deviations import in_convention

    rng = np.random.default_rng(4)
    t = np.arange(0.0, 60.0, 0.1)
    psi = np.radians(-135.0) + 1e-4 * t
    phi = np.radians(-8.2) + 0.01 * np.sin(0.4 * t)
    q_ref = np.array([quat.quaternion_from_euler312(a, b, 0.3 + SPIN * tk)
                      for a, b, tk in zip(psi, phi, t, strict=True)])
    kick = rng.normal(size=3) * 40 * ARCSEC
    q_run = np.array([quat.multiply(quat.from_axis_angle(kick, np.linalg.norm(kick) * tk / 60), q)
                      for tk, q in zip(t, q_ref, strict=True)])
    turn = quat.from_axis_angle([1.0, 0.0, 0.0], np.pi)  # the paper's frame from ECI: body -> paper
    native = deviations(t, q_run, q_ref)
    turned = deviations(t, [quat.multiply(turn, q) for q in q_run], [quat.multiply(turn, q) for q in q_ref])
    paper = in_convention(native, "paper")
    for a in ("d_psi", "d_phi", "d_theta"):
        np.testing.assert_allclose(paper.angle(a), turned.angle(a), rtol=0, atol=1e-11)
    assert np.max(np.abs(native.d_phi)) > 5 * ARCSEC  # not trivially zero
    assert in_convention(native, "native") is native
    with pytest.raises(ValueError):
        in_convention(native, "other")


def test_spin_average_removes_the_ripples_and_keeps_the_trend():
    """A t^2 trend plus ripples at the spin and coning periods: the average is the trend, ends too."""
    from spacecraft_sim.analysis.deviations import ripple_periods, running_mean

    spin, cone = ripple_periods(np.diag([54.2, 65.0, 54.2]), SPIN)
    assert spin == pytest.approx(20.0) and cone == pytest.approx(20.0 * 54.2 / 65.0)
    t = np.arange(0.0, 2700.0 + 1e-9, 0.1)
    trend = 1.7e-5 * t**2 - 0.01 * t
    x = trend + 40.0 * np.sin(2 * np.pi * t / cone + 0.3) + 3.0 * np.cos(2 * np.pi * t / spin)
    avg = running_mean(t, x, (spin, cone))
    # The coning window (166.77 samples rounded to 167) leaves ~2e-4 of the 40-arcsec ripple; the
    # boxcars of a t^2 trend add the curvature term a (w1^2 + w2^2) / 12: ~0.001.  Achieved 0.0096.
    assert np.max(np.abs(avg - trend)) < 0.03
    assert abs(avg[-1] - trend[-1]) < 0.03 and abs(avg[0] - trend[0]) < 0.03
    assert np.max(np.abs(x - trend)) > 40.0
