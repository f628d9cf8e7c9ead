"""The estimator's covariance is consistent with its errors (issue 12): Monte Carlo NEES over
independent runs of ``scenarios/arrs_mappers.yaml`` (each run its own mapper noise and start).

Shortened by default (8 runs of 8 min); ``SCSIM_FULL=1``: 24 runs of 20 min (achieved: the
run-averaged NEES inside its 95 % bounds [4.69, 7.46] at all 46 checkpoints, every 20 s from 300 s;
the runs' mean NEES after 300 s 5.62 +- 0.40).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import t as student_t

from spacecraft_sim.determination.consistency import monte_carlo_nees
from spacecraft_sim.scenario import load
from spacecraft_sim.simulate import simulate

ROOT = Path(__file__).resolve().parents[2]
FULL = os.environ.get("SCSIM_FULL") == "1"
RUNS, DURATION = (24, "20 min") if FULL else (8, "8 min")


@pytest.mark.slow
def test_monte_carlo_nees_within_its_95_percent_bounds():
    sc = load(ROOT / "scenarios" / "arrs_mappers.yaml").with_overrides(duration=DURATION)
    truth = simulate(sc)
    mc = monte_carlo_nees(sc, truth, RUNS, np.arange(300.0, sc.duration + 1.0, 20.0), converged=300.0)
    # chi2(6 N) / N at each checkpoint: a consistent filter is inside at ~95 % of them (they are
    # correlated, so allow a few out); achieved 100 % (full: 46 of 46)
    assert mc.inside >= 0.8, (mc.nees, mc.bounds)
    # the runs' own averages are independent: their mean is 6 within a two-sided 99 % t interval
    t_crit = float(student_t.ppf(0.995, RUNS - 1))
    assert abs(mc.mean - 6.0) <= t_crit * mc.standard_error, (mc.mean, mc.standard_error)
