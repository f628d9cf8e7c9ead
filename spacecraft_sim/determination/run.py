"""Reducing a stream of transits with the EKF, and scoring the result against a truth run.

:func:`reduce_transits` feeds observations one at a time to :meth:`TransitEKF.update` -- the same
calls a ROS node (transit messages) or a bag reader (:mod:`spacecraft_sim.analysis.bags`) makes --
and keeps the filtered state after every used transit; :func:`score` compares those with a truth
trajectory on the same grid (attitude error, NEES, identification).
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.stats import chi2

from .. import quaternion as quat
from ..simulate import Trajectory
from .ekf import TransitEKF, UpdateResult
from .transits import Observation

Array = NDArray[np.float64]


@dataclass
class Reduction:
    results: list[UpdateResult]
    grid_index: Array  # (K,) grid index of each used transit's update
    states: Array  # (K, 7) filtered state after each used transit
    covariances: Array  # (K, 6, 6)
    parameters: Array  # (K, n_p)
    wall_time: float  # s


def reduce_transits(ekf: TransitEKF, observations: Iterable[Observation]) -> Reduction:
    """Run ``ekf`` over ``observations`` (time order) and keep the state after each used one."""
    idx, xs, covs, ps, results = [], [], [], [], []
    start = time.perf_counter()
    for obs in observations:
        res = ekf.update(obs)
        results.append(res)
        if res.star_id is not None:
            st = ekf.state
            idx.append(st.i)
            xs.append(st.x.copy())
            covs.append(st.cov[:6, :6].copy())
            ps.append(st.p.copy())
    wall = time.perf_counter() - start
    n_p = ekf.model.n_p
    return Reduction(results, np.array(idx, dtype=np.int64), np.array(xs).reshape(-1, 7),
                     np.array(covs).reshape(-1, 6, 6), np.array(ps).reshape(len(idx), n_p), wall)


def error_state(q_est: Array, omega_est: Array, q_true: Array, omega_true: Array) -> Array:
    """``[dtheta, domega]`` (N, 6) with ``q_true = q_est (x) dq(dtheta)`` (body, rad; rad/s)."""
    dq = np.array([quat.multiply(quat.conjugate(a), b) for a, b in zip(q_est, q_true, strict=True)])
    dq *= np.sign(dq[:, :1])
    return np.column_stack((2.0 * dq[:, 1:], omega_true - omega_est))


@dataclass(frozen=True)
class Score:
    t: Array  # s, time of each used update
    errors: Array  # (K, 6) error state
    sigma: Array  # (K, 6) filter standard deviations
    nees: Array  # (K,)
    identified: int  # transits identified
    correct: int  # ... with the right star (or the Sun)
    wrong: int  # identified as the wrong star (silent misidentification)
    not_used: int  # unidentified, ambiguous, rejected, late
    total: int

    def nees_bounds(self, mask: Array, probability: float = 0.95) -> tuple[float, float, float]:
        """Mean NEES over ``mask`` and its two-sided chi-square bounds (6 dof per update, the
        updates taken as independent)."""
        n = int(np.count_nonzero(mask))
        lo, hi = chi2.ppf([(1 - probability) / 2, (1 + probability) / 2], 6 * n) / n
        return float(np.mean(self.nees[mask])), float(lo), float(hi)


def score(red: Reduction, truth: Trajectory, true_ids: Sequence[int]) -> Score:
    """Compare a reduction with the truth run on its grid and with the true star of each transit."""
    j = red.grid_index
    err = error_state(red.states[:, :4], red.states[:, 4:], truth.q[j], truth.omega[j])
    nees = np.einsum("ki,ki->k", err, np.linalg.solve(red.covariances, err[:, :, None])[:, :, 0])
    sig = np.sqrt(np.einsum("kii->ki", red.covariances))
    ident = correct = wrong = 0
    for res, tid in zip(red.results, true_ids, strict=True):
        if res.star_id is None:
            continue
        ident += 1
        if res.star_id == tid:
            correct += 1
        else:
            wrong += 1
    return Score(truth.t[j], err, sig, nees, ident, correct, wrong, len(red.results) - ident, len(red.results))


def perturbed_start(q: Array, omega: Array, sigma: Array, rng: np.random.Generator) -> tuple[Array, Array]:
    """An initial estimate drawn from ``N(truth, diag(sigma^2))`` in the error state (6,)."""
    e = rng.standard_normal(6) * sigma
    q0 = quat.normalize(quat.multiply(q, np.concatenate(([1.0], -0.5 * e[:3]))))
    return q0, omega - e[3:]
