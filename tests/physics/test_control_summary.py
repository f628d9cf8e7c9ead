"""Settling time and dipole energy: the one rule both the recorded-run summary and the closed-loop
harness use (:mod:`spacecraft_sim.analysis.control`), against hand-computed sums."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spacecraft_sim import quaternion as quat
from spacecraft_sim.analysis.bags import RecordedRun
from spacecraft_sim.analysis.control import dipole_energy, settling_time, summarize
from spacecraft_sim.control.closed_loop import ClosedLoopResult

T = np.arange(6) * 0.5


@pytest.mark.parametrize(("ok", "want"), [
    ([0, 0, 1, 1, 1, 1], 1.0),
    ([1, 1, 1, 1, 1, 1], 0.0),
    ([1, 0, 1, 0, 1, 1], 2.0),  # the last excursion counts
    ([0, 0, 0, 0, 0, 1], 2.5),  # ok at the last sample only
    ([1, 1, 1, 1, 1, 0], math.inf),
])
def test_settling_time(ok, want):
    assert settling_time(T, np.array(ok, dtype=bool)) == want


def test_dipole_energy_edges():
    m = np.tile([0.0, 2.0, 0.0], (6, 1))  # |m| = 2 A m^2, held 0.5 s from each sample
    assert dipole_energy(T, m) == 4.0 * 0.5 * 5  # the last sample ends the record: it counts zero
    assert dipole_energy(T, m, run_end=3.0) == 4.0 * 0.5 * 6  # ... or is held to the run's end
    assert dipole_energy(T, m, until=1.0) == 4.0 * 0.5 * 2  # [0, 1): two holds
    assert dipole_energy(T, m, until=1.0, run_end=3.0) == 4.0 * 0.5 * 2  # the edge is after settling
    assert dipole_energy(T, m, until=1.0, squared=False) == 2.0 * 0.5 * 2
    m[1] = np.nan  # no command recorded yet
    assert dipole_energy(T, m, until=1.0) == 4.0 * 0.5
    t = np.array([0.0, 1.0, 1.5, 4.0])  # uneven holds
    assert dipole_energy(t, np.ones((4, 3)), squared=False) == pytest.approx(math.sqrt(3) * 4.0, rel=1e-15)


def _recorded(angles_deg, spin):
    """The body spin axis (+y) ``angles_deg`` off the orbit normal (+z), turned about x."""
    q = np.array([quat.from_axis_angle([1, 0, 0], math.pi / 2 - math.radians(a)) for a in angles_deg])
    n = len(angles_deg)
    r, v = np.tile([7e6, 0, 0], (n, 1)), np.tile([0, 7.5e3, 0], (n, 1))
    omega = np.zeros((n, 3))
    omega[:, 1] = spin
    return RecordedRun("synthetic", np.round(T[:n] * 1e9).astype(np.int64), q, omega, r=r, v=v,
                       dipole=np.tile([0.0, 0.0, 3.0], (n, 1)))


def test_both_users_apply_the_same_rule():
    angles = [5.0, 3.0, 0.5, 2.0, 0.5, 0.2]  # within 1 deg from t = 2 s on
    s = summarize(_recorded(angles, 1.0), 1.0)
    assert s.settling_time == 2.0
    assert s.energy_sq == 9.0 * 2.0 and s.energy_abs == 3.0 * 2.0
    assert s.final_angle_deg == pytest.approx(0.2, abs=1e-9)
    res = ClosedLoopResult(t=T, angle=np.radians(angles), spin_rate=np.ones(6), dipole=np.tile([0.0, 0.0, 3.0], (6, 1)),
                           mode=np.zeros(6), roll_true=T, yaw_true=T, yaw_estimate=T, omega=np.zeros((6, 3)),
                           energy_sq=0.0, energy_abs=0.0, nominal_spin_rate=1.0)
    assert res.settling_time() == 2.0
    assert res.energy_until(res.settling_time()) == s.energy_sq
    assert res.energy_until(math.inf) == 9.0 * 3.0  # the harness holds its last sample a step
    # unsettled: the recorded run integrates to its last sample
    s = summarize(_recorded(angles[:-1] + [2.0], 1.0), 1.0)
    assert s.settling_time == math.inf and s.energy_sq == 9.0 * 2.5
