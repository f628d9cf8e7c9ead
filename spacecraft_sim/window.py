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
from types import SimpleNamespace

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from . import quaternion as quat
from .plant import NONFINITE

Array = NDArray[np.float64]

STAGE_GRID = np.array([0, 1, 1, 2])
"""Half-step grid offset of each RK4 stage within a step."""

STAGE_COLUMNS = ("qw", "qx", "qy", "qz", "wx", "wy", "wz")
"""``/plant/stages`` (one row per RK4 stage, step-major: 4 per step) and ``/plant/trajectory``
(one row per integration step, both ends included)."""
TORQUE_COLUMNS = ("tx", "ty", "tz")
"""``/torque/<source>/stages``: one row per row of the ``/plant/stages`` it answers."""
ENV_COLUMNS = (
    "r_x", "r_y", "r_z", "v_x", "v_y", "v_z", "b_x", "b_y", "b_z", "sun_x", "sun_y", "sun_z",
    "solar_pressure", "air_x", "air_y", "air_z", "dynamic_pressure",
)
"""``/env/stages``: one row per point of the window's half-step grid ``t0 + j h / 2``, ``j = 0..2 steps``."""
ENV_FIELDS = {"r": 0, "v": 3, "b_eci": 6, "sun_direction": 9, "solar_pressure": 12, "air_velocity": 13,
              "dynamic_pressure": 16}
"""Environment field -> first column in ``ENV_COLUMNS`` (3 columns for vectors, 1 for scalars)."""


def stage_grid(steps: int) -> NDArray[np.int64]:
    """The half-step grid point of every stage of a window of ``steps`` steps, step-major
    (``(4 steps,)``; ``[0]`` for the zero-step window of a run's final state)."""
    if steps == 0:
        return np.zeros(1, dtype=np.int64)
    return (2 * np.arange(steps, dtype=np.int64)[:, None] + STAGE_GRID[None, :]).ravel()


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
def rk4_window(x0: Array, h: float, torques: Array, inertia: Array,
               inv_inertia: Array) -> tuple[Array, Array]:  # pragma: no cover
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
        _, stages = rk4_window(self.x, h, np.ascontiguousarray(held.reshape(steps, 4, 3)), self.inertia,
                               self.inv_inertia)
        return stages

    def begin(self, steps: int | None = None) -> Array:
        """Start the next window (``steps`` steps, default ``window_steps``; 0: just the current
        state, for the torques at the end of a run); returns the predicted stage states
        ``(4 steps, 7)`` (one row for 0 steps)."""
        m = self.window_steps if steps is None else int(steps)
        if m < 0:
            raise ValueError("steps must be >= 0")
        self._m = m
        self.passes = 0
        self.grid = stage_grid(m)
        self.predicted = self.x[None, :].copy() if m == 0 else self._predict(m).reshape(-1, 7)
        return self.predicted

    def offer(self, torques: ArrayLike) -> WindowResult | None:
        """The sources' torques at the predicted stages: integrate and correct.  Returns the
        window's result once converged (the plant has then advanced), else None with a new
        :attr:`predicted` to ask the sources about."""
        m = self._m
        t = np.asarray(torques, dtype=float)
        self.passes += 1
        if m == 0:
            return WindowResult(self.x[None, :].copy(), t.reshape(1, 1, 3), self.passes, 0.0)
        h = self.h_ns * 1e-9
        t = np.ascontiguousarray(t.reshape(m, 4, 3))
        xs, stages = rk4_window(self.x, h, t, self.inertia, self.inv_inertia)
        if not (np.all(np.isfinite(xs)) and np.all(np.isfinite(stages))):
            raise FloatingPointError(NONFINITE.format(t=self.t_ns * 1e-9))
        scale = np.array([1.0] * 4 + [m * h] * 3)
        change = float(np.max(np.abs(stages - self.predicted.reshape(m, 4, 7)) * scale))
        if change <= self.tolerance:
            self.x = xs[-1].copy()
            self.steps_done += m
            self._torque_eci = quat.rotate(stages[-1, 3, :4], t[-1, 3])
            return WindowResult(xs, t, self.passes, change)
        if self.passes >= self.max_passes:
            raise RuntimeError(
                f"window at t = {self.t_ns * 1e-9:.3f} s did not converge in {self.passes} passes "
                f"(stage change {change:.3g} > tolerance {self.tolerance:.3g}): shorten the window"
            )
        self.predicted = stages.reshape(-1, 7)
        return None

    def window(self, evaluate: EvaluateFn, steps: int | None = None) -> WindowResult:
        """Integrate the next window (``steps`` steps, default ``window_steps``) and advance."""
        self.begin(steps)
        while True:
            result = self.offer(evaluate(self.grid, self.predicted))
            if result is not None:
                return result


class EnvRows:
    """The environment fields of ``/env/stages`` rows, as the torque models read them."""

    def __init__(self, rows: np.ndarray) -> None:
        for name, col in ENV_FIELDS.items():
            width = 1 if name in ("solar_pressure", "dynamic_pressure") else 3
            setattr(self, name, rows[:, col] if width == 1 else rows[:, col:col + 3])

    def take(self, index: np.ndarray) -> EnvRows:
        out = EnvRows.__new__(EnvRows)
        for name in ENV_FIELDS:
            setattr(out, name, getattr(self, name)[index])
        return out


def env_rows(sample: object) -> np.ndarray:
    """``/env/stages`` rows from an :class:`~spacecraft_sim.environment.EnvironmentSample` of arrays."""
    s = sample
    return np.column_stack([
        s.r, s.v, s.b_eci, s.sun_direction, s.solar_pressure, s.air_velocity, s.dynamic_pressure,  # type: ignore[attr-defined]
    ])


def env_at(rows: np.ndarray, j: int) -> SimpleNamespace:
    """The environment of one half-step grid row of ``/env/stages`` (``j``), as a sensor reads it."""
    return SimpleNamespace(**{name: rows[j, col] if name in ("solar_pressure", "dynamic_pressure")
                              else rows[j, col:col + 3] for name, col in ENV_FIELDS.items()})
