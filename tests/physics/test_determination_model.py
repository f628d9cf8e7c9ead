"""The estimator's vehicle model (issue 12): against the plain-loop truth, its error dynamics against
finite differences, and the prediction-time study against seed 000's statements."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from spacecraft_sim import quaternion as quat
from spacecraft_sim.determination.model import VehicleModel
from spacecraft_sim.determination.prediction import paper_prediction_times, prediction_study
from spacecraft_sim.determination.run import error_state
from spacecraft_sim.scenario import load
from spacecraft_sim.scenario_estimator import SUBSETS
from spacecraft_sim.simulate import simulate

ARCSEC = math.pi / (180.0 * 3600.0)
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def arrs():
    sc = load(ROOT / "scenarios" / "arrs.yaml").with_overrides(duration="20 min")
    return sc, simulate(sc)


def test_five_torque_model_reproduces_the_truth(arrs):
    """The model with all five torques is the plain loop's physics: same attitude to 1e-4 arcsec
    over 20 min (achieved 1e-7 arcsec), with the coefficients in the state or fixed."""
    sc, truth = arrs
    x0 = np.concatenate((truth.q[0], truth.omega[0]))
    for est in ((), ("eddy_k", "residual_moment")):
        xs = VehicleModel(sc, estimate=est).trajectory(x0, 0, len(truth.t) - 1)
        err = error_state(xs[::100, :4], xs[::100, 4:], truth.q[::100], truth.omega[::100])
        assert np.max(np.abs(err[:, :3])) < 1e-4 * ARCSEC
        assert np.max(np.abs(err[:, 3:])) < 1e-12


def test_error_dynamics_match_finite_differences(arrs):
    """``P`` carried by the error dynamics from ``P0 = v v^T`` is ``(Phi v)(Phi v)^T``; ``Phi v``
    is also the difference of two nonlinear propagations (30 s, 300 steps, spinning at 3 rpm),
    including a change of the eddy coefficient K."""
    sc, truth = arrs
    model = VehicleModel(sc, estimate=("eddy_k",))
    x0 = np.concatenate((truth.q[0], truth.omega[0]))
    p = model.nominal_parameters
    v = np.array([2e-6, -1e-6, 3e-6, 1e-7, -2e-7, 1.5e-7, 0.02 * p[0]])
    win = model.window_at(0, x0, p, 300)
    xs = model.states(x0, p, win, 0, 300)
    x1 = np.concatenate((quat.normalize(quat.multiply(x0[:4], np.r_[1.0, 0.5 * v[:3]])), x0[4:] + v[3:6]))
    # The perturbed run's torques: same tables (K enters linearly through the unit table).
    xs1 = model.states(x1, p + v[6:], win, 0, 300)
    fd = error_state(xs[-1:, :4], xs[-1:, 4:], xs1[-1:, :4], xs1[-1:, 4:])[0]
    cov = model.covariance(xs, np.outer(v, v), win, 0, 0.0, np.zeros(1))
    phi_v = np.sqrt(np.diag(cov))[:6] * np.sign(fd)
    assert np.allclose(phi_v, fd, rtol=2e-3, atol=1e-3 * np.abs(fd).max())


def test_paper_prediction_statements_from_its_table_3():
    """Seed 000: phi prediction < 5 min with 1+2, at least 10 min (about 10) with 1+2+5, read off
    the paper's own Table 3 (total minus the sums) on its 5-min grid."""
    t = paper_prediction_times()
    assert t["1+2"] <= 300.0
    assert 600.0 < t["1+2+5"] <= 900.0


def test_prediction_study_against_the_five_torque_truth(arrs):
    """From the truth state: the five-torque model never leaves 14 arcsec (it is the truth);
    the untorqued model leaves it first (the eddy spin decay, 20.9 arcsec of theta at 5 min in
    Table 2's layout); every subset's 3-1-2 prediction error equals the sum of the single-torque
    deviations it omits (seed 000's additive property) to 1 arcsec over 20 min."""
    sc, truth = arrs
    rows = {r.subset: r for r in prediction_study(sc, truth, 0, 1200.0)}
    assert len(rows) >= 4
    assert math.isinf(rows["all five"].paper_time) and rows["all five"].angle.max() < 0.01 * ARCSEC
    assert rows["none"].paper_time == min(r.paper_time for r in rows.values())
    assert rows["none"].paper_time < 300.0
    singles = prediction_study(sc, truth, 0, 1200.0, subsets={
        s: ((s,), None) for s in SUBSETS["all five"]} | {"none": ((), None)})
    none = {r.subset: r for r in singles}["none"]
    dev = {r.subset: (r.d_theta - none.d_theta, r.d_phi - none.d_phi) for r in singles}
    for name in ("1+2", "1+2+5"):
        missing = [s for s in SUBSETS["all five"] if s not in SUBSETS[name]]
        # model - truth = -(sum of the missing torques' deviations from the untorqued run)
        for k, series in enumerate((rows[name].d_theta, rows[name].d_phi)):
            predicted = -sum(dev[s][k] for s in missing)
            assert np.max(np.abs(series - predicted)) < 1.0 * ARCSEC
