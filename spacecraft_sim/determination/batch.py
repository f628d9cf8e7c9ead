"""Batch least squares over an arc of transits (``scipy.optimize.least_squares``).

Unknowns: the error ``[dtheta (body), domega]`` of the state at the arc's first grid point against
a reference ``x_ref`` (the coefficients held at ``parameters``).  Residuals: every identified
transit's timing residual ``g / g_dot`` over its sigma (:mod:`.identify`), evaluated on the
trajectory propagated from the trial state with the vehicle model's torques (tabulated once along
the reference: the torques' dependence on the state is negligible, :mod:`.model`), plus, when a
prior covariance is given, the prior as six pseudo-measurements -- with the prior the batch
solution at the arc's end is the smoothed estimate there, which is what the EKF's filtered
estimate at its last update is (the test compares the two).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import least_squares

from .. import quaternion as quat
from ..sensors import StarCatalogue
from ..sensors.transit import Slit
from ..window import rk4_window
from .identify import slit_terms
from .model import VehicleModel, Window
from .transits import STAR, MapperConfig, Observation

Array = NDArray[np.float64]


@dataclass(frozen=True)
class BatchResult:
    i0: int
    x0: Array  # state at grid index i0
    covariance: Array  # 6x6 of [dtheta, domega] at i0
    states: Array  # (n + 1, 7) grid states over the arc
    cost: float
    residuals: Array  # normalised transit residuals at the solution
    success: bool


def _retract(x_ref: Array, dx: Array) -> Array:
    q = quat.normalize(quat.multiply(x_ref[:4], np.concatenate(([1.0], 0.5 * dx[:3]))))
    return np.concatenate((q, x_ref[4:] + dx[3:6]))


def batch_estimate(model: VehicleModel, observations: Sequence[Observation], star_ids: Sequence[int],
                   catalogue: StarCatalogue, config: MapperConfig, i0: int, i1: int, x_ref: ArrayLike,
                   parameters: ArrayLike | None = None, prior: ArrayLike | None = None) -> BatchResult:
    """Least-squares state at grid index ``i0`` from the transits in ``[t_i0, t_i1)``.

    ``star_ids[k]`` is the catalogue id the identification gave ``observations[k]`` (0: the Sun;
    a transit not identified is left out by the caller).  ``prior`` (6x6) adds the prior
    ``N(x_ref, prior)``.
    """
    x_ref = np.asarray(x_ref, dtype=float)
    p = model.nominal_parameters if parameters is None else np.asarray(parameters, dtype=float)
    rng = np.random.default_rng(0)
    star_slits: tuple[Slit, ...] = config.star_mapper(rng).slits
    sun_slits: tuple[Slit, ...] = config.sun_mapper(rng).slits
    index = {int(i): k for k, i in enumerate(catalogue.ids)}
    # Tabulate the torques once along the reference.
    windows: list[Window] = []
    x = x_ref
    i = i0
    while i < i1:
        m = min(model.window_steps, i1 - i)
        w = model.window_at(i, x, p, m)
        windows.append(w)
        x = model.states(x, p, w, 0, m)[-1]
        i += m
    torques = np.concatenate([w.torques(p) for w in windows])
    rows = []
    for obs, sid in zip(observations, star_ids, strict=True):
        j = int(np.floor(obs.time / model.h + 1e-9))
        if not i0 <= j < i1:
            continue
        w = next(w for w in windows if w.first <= j < w.first + w.steps)
        r_env = 2 * (j - w.first)
        if obs.sensor == STAR:
            u, slit, sigma = catalogue.unit_vectors[index[int(sid)]], star_slits[obs.slit_id], config.star_timing_noise
        else:
            u, slit, sigma = w.env.sun_direction[r_env], sun_slits[obs.slit_id], config.sun_timing_noise
        rows.append((j - i0, obs.time - j * model.h, u, slit, sigma))
    chol = None if prior is None else np.linalg.inv(np.linalg.cholesky(np.asarray(prior, dtype=float)))

    def propagate(dx: Array) -> Array:
        xs, _ = rk4_window(_retract(x_ref, dx), model.h, torques, model.inertia, model.inv_inertia)
        return xs

    def residuals(dx: Array) -> Array:
        xs = propagate(dx)
        out = np.empty(len(rows) + (0 if chol is None else 6))
        for k, (jl, tau, u, slit, sigma) in enumerate(rows):
            xt = xs[jl] if tau <= 0.0 else rk4_window(xs[jl], tau, torques[jl:jl + 1], model.inertia,
                                                      model.inv_inertia)[0][-1]
            g, g_dot, _, _ = slit_terms(u[None, :], xt[:4], xt[4:], slit)
            out[k] = g[0] / g_dot[0] / sigma
        if chol is not None:
            out[len(rows):] = chol @ dx
        return out

    sol = least_squares(residuals, np.zeros(6), x_scale=np.r_[[1e-5] * 3, [1e-6] * 3], method="lm")
    jac = sol.jac
    cov = np.linalg.inv(jac.T @ jac)
    xs = propagate(sol.x)
    return BatchResult(i0, xs[0], cov, xs, float(sol.cost), sol.fun[:len(rows)], bool(sol.success))
