"""Monte Carlo consistency of the transit EKF: the normalized estimation error squared (NEES) over
independent runs (issue 12: "the covariance consistent with the errors").

One truth trajectory, ``N`` independent runs: each draws its own mapper noise (the mappers seeded by
``seed0 + run``) and its own start (``N(truth, P0)``), and is reduced with the scenario's filter.
Two statistics:

* at fixed checkpoints ``t_c`` (the filter's prediction to ``t_c``), the NEES averaged over the runs,
  ``(1/N) sum_r e_r^T P_r^-1 e_r``, which for a consistent filter is ``chi2(6 N) / N``: its two-sided
  95 % bounds, and the fraction of checkpoints inside them;
* each run's NEES averaged over its updates after convergence: independent across runs, so their
  mean is 6 for a consistent filter, with a standard error estimated from their spread (the updates
  within one run are correlated over minutes, so one run's average has no chi-square bound).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.stats import chi2

from ..environment import HalfStepEnvironment, environment_model
from ..scenario import Scenario
from ..sensors.registry import build_sensor, sensor_params
from ..simulate import Trajectory
from .ekf import TransitEKF
from .run import error_state, perturbed_start
from .stream import MAPPERS, build_filter
from .transits import SUN, Observation

Array = NDArray[np.float64]


def transits_of(scenario: Scenario, truth: Trajectory, seed: int) -> tuple[list[Observation], list[int]]:
    """The scenario's mappers along ``truth`` (its integration grid) with the mapper streams seeded
    by ``seed``, as the graph's mapper nodes find them (every integration step), time-sorted."""
    env = HalfStepEnvironment(environment_model(scenario), scenario.integration_step_ns).take(
        2 * np.arange(len(truth.t)))
    rows = []
    for name, kind in MAPPERS.items():
        if name not in scenario.sensors:
            continue
        src = build_sensor(name, sensor_params(name, scenario), seed, scenario.step)
        assert src.read_steps is not None
        for r in src.read_steps(truth.t, truth.q, env.r, env.sun_direction):
            rows.append(((r[0], kind, r[1], float("nan") if kind == SUN else r[3]), r[2]))
    rows.sort(key=lambda x: x[0][:3])
    return [Observation(*r[0]) for r in rows], [r[1] for r in rows]


@dataclass(frozen=True)
class MonteCarloNees:
    checkpoints: Array  # (C,) s
    nees: Array  # (C,) mean over runs at each checkpoint
    bounds: tuple[float, float]  # two-sided 95 % of chi2(6 N) / N
    run_means: Array  # (N,) each run's mean NEES over its updates after ``converged``
    runs: int

    @property
    def inside(self) -> float:
        """Fraction of checkpoints whose run-averaged NEES is inside the 95 % bounds."""
        return float(np.mean((self.nees >= self.bounds[0]) & (self.nees <= self.bounds[1])))

    @property
    def mean(self) -> float:
        return float(np.mean(self.run_means))

    @property
    def standard_error(self) -> float:
        return float(np.std(self.run_means, ddof=1) / np.sqrt(self.runs))


def monte_carlo_nees(scenario: Scenario, truth: Trajectory, runs: int, checkpoints: Array, converged: float,
                     seed0: int = 1000) -> MonteCarloNees:
    """The module doc's statistics over ``runs`` runs along ``truth``."""
    base = build_filter(scenario)
    sigma0 = np.sqrt(np.diag(base.state.cov)[:6])
    cps = np.asarray(checkpoints, dtype=float)
    nees_cp = np.zeros((runs, len(cps)))
    means = np.zeros(runs)
    h = base.model.h
    for r in range(runs):
        obs, _ids = transits_of(scenario, truth, seed0 + r)
        q0, w0 = perturbed_start(truth.q[0], truth.omega[0], sigma0, np.random.default_rng(seed0 + r))
        ekf = TransitEKF(base.model, 0.0, q0, w0, base.state.cov, base.state.p, config=base.config,
                         tuning=base.tuning)
        c = 0
        late: list[float] = []
        for o in obs:
            while c < len(cps) and o.time >= cps[c]:
                nees_cp[r, c] = _nees_at(ekf, cps[c], truth, h)
                c += 1
            if ekf.update(o).star_id is not None and ekf.state.i * h >= converged:
                st = ekf.state
                err = error_state(st.x[None, :4], st.x[None, 4:], truth.q[st.i][None], truth.omega[st.i][None])[0]
                late.append(float(err @ np.linalg.solve(st.cov[:6, :6], err)))
        while c < len(cps):
            nees_cp[r, c] = _nees_at(ekf, cps[c], truth, h)
            c += 1
        means[r] = float(np.mean(late))
    lo, hi = chi2.ppf([0.025, 0.975], 6 * runs) / runs
    return MonteCarloNees(cps, nees_cp.mean(axis=0), (float(lo), float(hi)), means, runs)


def _nees_at(ekf: TransitEKF, t: float, truth: Trajectory, h: float) -> float:
    j = round(t / h)
    e = ekf.predict(j * h)
    err = error_state(e.q[None], e.omega[None], truth.q[j][None], truth.omega[j][None])[0]
    return float(err @ np.linalg.solve(e.covariance, err))
