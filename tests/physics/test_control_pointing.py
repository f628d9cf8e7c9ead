"""The minimum-energy pointing law: it achieves the planned correction with the least integral of m^2."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from spacecraft_sim.control.closed_loop import make_controller
from spacecraft_sim.control.from_scenario import load_config

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "spinner_magnetic_control.yaml"


def test_gramian_law_is_the_least_energy_dipole_history():
    cfg, _run = load_config(SCENARIO)
    ctl = make_controller(cfg, "kalman", 0.5)
    table, h = ctl.table, 8.0 * cfg.nominal_spin_rate
    t0, horizon = 1234.0, ctl.period
    tt = np.arange(t0, t0 + horizon, 5.0)
    b = np.array([[-(table.field_at(t) @ ctl.geometry.Q), table.field_at(t) @ ctl.geometry.P] for t in tt])
    g = table.gramian(t0, t0 + horizon)
    # the tabulated Gramian is the integral of b b^T along the orbit (trapezoid on a 10 s grid)
    np.testing.assert_allclose(g, np.einsum("ni,nj->ij", b, b) * 5.0, rtol=5e-3)
    delta = np.array([0.2, -0.1])  # correction of the error (rad) to make over the horizon
    lam = np.linalg.solve(np.einsum("ni,nj->ij", b, b) * 5.0, h * delta)
    m_opt = b @ lam  # m_s(t) = H b^T G^-1 delta
    achieved = (m_opt[:, None] * b).sum(axis=0) * 5.0 / h
    np.testing.assert_allclose(achieved, delta, rtol=1e-12)
    e_opt = np.sum(m_opt**2) * 5.0
    # any other feasible history costs more: weighted laws m = w(t) b^T lam_w, and the optimum
    # plus a component orthogonal to the constraints
    rng = np.random.default_rng(0)
    for _ in range(5):
        w = rng.uniform(0.1, 3.0) ** np.sin(rng.uniform(0, 6) + np.arange(tt.size) / rng.uniform(20, 200))
        lam_w = np.linalg.solve(np.einsum("n,ni,nj->ij", w, b, b) * 5.0, h * delta)
        m_w = w * (b @ lam_w)
        np.testing.assert_allclose((m_w[:, None] * b).sum(axis=0) * 5.0 / h, delta, rtol=1e-10)
        assert np.sum(m_w**2) * 5.0 >= e_opt * (1 - 1e-12)
        z = rng.standard_normal(tt.size)
        z -= b @ np.linalg.lstsq(b, z, rcond=None)[0]  # no effect on the correction
        assert np.sum((m_opt + z) ** 2) * 5.0 > e_opt
    # the magnitude is physical: a 0.22 rad correction in one orbit needs a few A m^2 rms
    assert 0.5 < math.sqrt(e_opt / horizon) < 50.0
