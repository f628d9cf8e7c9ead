"""Windowed exchange: one exchange carries many integration steps, torques evaluated at every RK4 stage.

A per-step exchange evaluates the torques once per exchange step and holds them across it, so its
accuracy and its messaging cost both follow the exchange step.  Here the plant instead integrates a
*window* of ``M`` RK4 steps of length ``h`` at once:

1. it **predicts** the state at each of the window's ``4 M`` RK4 stages (the first time from the
   previous window's last torque held in eci; the RK4 kernel is compiled with numba);
2. the torque sources answer with their torque at every stage -- the stage's time and predicted
   state -- in one vectorized call each (:meth:`spacecraft_sim.torques.TorqueSource.batch`);
3. the plant integrates the window with those stage torques, and **corrects**: where the stage
   states it integrated differ from the predicted ones by more than ``tolerance`` (rad for the
   attitude, rad/s times the window for the rates), the integrated states become the prediction and
   the sources are asked again.

At convergence every torque was evaluated at the stage state RK4 itself used, so the result is
classical RK4 with state-dependent torques at step ``h`` -- the same whatever the window length,
to within the tolerance.  (The per-step exchange with a torque hold is a different, cruder
scheme; the two agree to its hold error.)  The stage quaternion handed to the sources is
normalised; RK4 itself uses the raw stage state.

Stage times within step ``i`` (``t_i = t0 + i h``): ``t_i``, ``t_i + h/2`` (twice), ``t_i + h``; the
environment is needed on the half-step grid ``t0 + j h/2``, ``j = 0..2M``, and stage ``s`` of step
``i`` reads grid point ``2 i + (0, 1, 1, 2)[s]``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from . import quaternion as quat

Array = NDArray[np.float64]

STAGE_GRID = np.array([0, 1, 1, 2])
"""Half-step grid offset of each RK4 stage within a step."""

EvaluateFn = Callable[[Array, Array], Array]
"""``evaluate(grid_index (4M,), states (4M, 7))`` -> total torque ``(4M, 3)`` (body, N m) at the
stages, flattened step-major; the states' quaternions are normalised."""


@njit(cache=True)
def _derivative(x: Array, torque: Array, inertia: Array, inv_inertia: Array) -> Array:  # pragma: no cover
    w0, x0, y0, z0 = x[0], x[1], x[2], x[3]
    p, r, s = x[4], x[5], x[6]
    out = np.empty(7)
    out[0] = 0.5 * (-x0 * p - y0 * r - z0 * s)
    out[1] = 0.5 * (w0 * p + y0 * s - z0 * r)
    out[2] = 0.5 * (w0 * r - x0 * s + z0 * p)
    out[3] = 0.5 * (w0 * s + x0 * r - y0 * p)
    hx = inertia[0, 0] * p + inertia[0, 1] * r + inertia[0, 2] * s
    hy = inertia[1, 0] * p + inertia[1, 1] * r + inertia[1, 2] * s
    hz = inertia[2, 0] * p + inertia[2, 1] * r + inertia[2, 2] * s
    ex = torque[0] - (r * hz - s * hy)
    ey = torque[1] - (s * hx - p * hz)
    ez = torque[2] - (p * hy - r * hx)
    out[4] = inv_inertia[0, 0] * ex + inv_inertia[0, 1] * ey + inv_inertia[0, 2] * ez
    out[5] = inv_inertia[1, 0] * ex + inv_inertia[1, 1] * ey + inv_inertia[1, 2] * ez
    out[6] = inv_inertia[2, 0] * ex + inv_inertia[2, 1] * ey + inv_inertia[2, 2] * ez
    return out


@njit(cache=True)
def rk4_window(x0: Array, h: float, torques: Array, inertia: Array, inv_inertia: Array) -> tuple[Array, Array]:  # pragma: no cover
    """Integrate ``M = len(torques)`` RK4 steps from ``x0`` with the given stage torques
    ``(M, 4, 3)``; returns the states at the steps ``(M + 1, 7)`` and the stage states ``(M, 4, 7)``
    (quaternions of the stage states normalised, as the torque sources see them)."""
    m = torques.shape[0]
    xs = np.empty((m + 1, 7))
    stages = np.empty((m, 4, 7))
    xs[0] = x0
    x = x0.copy()
    for i in range(m):
        k1 = _derivative(x, torques[i, 0], inertia, inv_inertia)
        x2 = x + 0.5 * h * k1
        k2 = _derivative(x2, torques[i, 1], inertia, inv_inertia)
        x3 = x + 0.5 * h * k2
        k3 = _derivative(x3, torques[i, 2], inertia, inv_inertia)
        x4 = x + h * k3
        k4 = _derivative(x4, torques[i, 3], inertia, inv_inertia)
        stages[i, 0] = x
        stages[i, 1] = x2
        stages[i, 2] = x3
        stages[i, 3] = x4
        x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        x[:4] /= np.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3])
        xs[i + 1] = x
    for i in range(m):
        for s in range(1, 4):
            q = stages[i, s, :4]
            stages[i, s, :4] = q / np.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return xs, stages


@dataclass
class WindowResult:
    states: Array
    """``(M + 1, 7)``: the state at ``t0, t0 + h, ..., t0 + M h``."""
    stage_torques: Array
    """``(M, 4, 3)``: the converged total torque at every stage (body, N m)."""
    passes: int
    """How many times the sources were asked."""
    change: float
    """The last correction's largest stage-state change (rad; rates times the window)."""


class WindowedPlant:
    """A rigid body integrated window by window with stage-evaluated torques (module doc)."""

    def __init__(self, inertia: ArrayLike, q0: ArrayLike, omega0: ArrayLike, h_ns: int, window_steps: int,
                 tolerance: float = 1e-12, max_passes: int = 10) -> None:
        if int(h_ns) <= 0 or int(h_ns) % 2 or int(window_steps) < 1:
            raise ValueError("h_ns must be a positive even number of ns and window_steps >= 1")
        self.inertia = np.ascontiguousarray(np.asarray(inertia, dtype=float).reshape(3, 3))
        self.inv_inertia = np.ascontiguousarray(np.linalg.inv(self.inertia))
        self.x = np.concatenate((quat.normalize(q0), np.asarray(omega0, dtype=float)))
        self.h_ns = int(h_ns)
        self.window_steps = int(window_steps)
        self.tolerance = float(tolerance)
        self.max_passes = int(max_passes)
        self.steps_done = 0
        self._torque_eci = np.zeros(3)

    @property
    def t_ns(self) -> int:
        return self.steps_done * self.h_ns

    def _predict(self, steps: int) -> Array:
        h = self.h_ns * 1e-9
        zero = np.zeros((steps, 4, 3))
        _, free = rk4_window(self.x, h, zero, self.inertia, self.inv_inertia)
        held = quat.rotate_inverse_many(free.reshape(-1, 7)[:, :4], np.broadcast_to(self._torque_eci, (4 * steps, 3)))
        _, stages = rk4_window(self.x, h, np.ascontiguousarray(held.reshape(steps, 4, 3)), self.inertia, self.inv_inertia)
        return stages

    def window(self, evaluate: EvaluateFn, steps: int | None = None) -> WindowResult:
        """Integrate the next window (``steps`` steps, default ``window_steps``) and advance."""
        m = self.window_steps if steps is None else int(steps)
        h = self.h_ns * 1e-9
        grid = (2 * np.arange(m)[:, None] + STAGE_GRID[None, :]).ravel()
        predicted = self._predict(m)
        scale = np.array([1.0] * 4 + [m * h] * 3)
        passes = 0
        while True:
            torques = np.ascontiguousarray(np.asarray(evaluate(grid, predicted.reshape(-1, 7)), dtype=float).reshape(m, 4, 3))
            passes += 1
            xs, stages = rk4_window(self.x, h, torques, self.inertia, self.inv_inertia)
            change = float(np.max(np.abs(stages - predicted) * scale))
            if change <= self.tolerance:
                break
            if passes >= self.max_passes:
                raise RuntimeError(
                    f"window at t = {self.t_ns * 1e-9:.3f} s did not converge in {passes} passes "
                    f"(stage change {change:.3g} > tolerance {self.tolerance:.3g}): shorten the window"
                )
            predicted = stages
        self.x = xs[-1].copy()
        self.steps_done += m
        self._torque_eci = quat.rotate(stages[-1, 3, :4], torques[-1, 3])
        return WindowResult(xs, torques, passes, change)
