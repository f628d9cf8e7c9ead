"""The estimator's vehicle model: rigid body + a chosen subset of seed 000's torques, propagated on
the truth's RK4 grid, with the error-state covariance.

Seed 000: "a vehicle model including significant environmental torque models is used to
extrapolate the vehicle state to the celestial observation time".  The model here is

* the rigid body of :mod:`spacecraft_sim.window` (its numba RK4 kernel :func:`~spacecraft_sim.window.rk4_window`,
  step ``h`` = the scenario's ``integration_step``, grid ``t_i = i h`` from the epoch);
* the torque sources of :mod:`spacecraft_sim.torques` named in ``sources`` (any subset of the five;
  the eddy model sphere or three-coefficient), evaluated at every RK4 stage as the windowed plant
  does, window by window (``window`` s), on the environment of
  :class:`~spacecraft_sim.environment.HalfStepEnvironment` (the orbit is taken as known);
* optional **estimated coefficients** ``p``: the eddy-current ``K`` of the sphere model (seed 000,
  Eq. (2), torque linear in ``K``) and the residual moment ``M`` (Eq. (1), linear in ``M``).  Their
  torques are tabulated per unit coefficient at the stages, so ``tau = other + G @ p`` at every
  stage and an update of ``p`` takes effect at once without re-evaluating the environment.

The stage states at which the torques are tabulated are those of the window's prediction from its
first state (two predictor passes); an update inside a window moves the state by at most the
estimation error, which changes a torque by ``~|dtau/dq| * error`` (1e-10 relative per arcsec):
negligible against the 14 arcsec budget (measured in ``docs/attitude_determination.md``).

Error state (multiplicative, body frame): ``q_true = q (x) dq(dtheta)``, ``w_true = w + dw``,
``p_true = p + dp``; ``d/dt dtheta = -w x dtheta + dw``, ``d/dt dw = J^-1 ([(J w)x] - [w x] J) dw +
J^-1 G dp`` (torque partials in ``q`` and ``w`` dropped: ``|dtau/dw| / |J| ~ 1e-8 /s``).  White
angular-acceleration noise of spectral density ``q_acc`` (rad^2/s^3) and random-walk coefficients
(``q_par``, per coefficient) are the process noise.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .. import quaternion as quat
from ..environment import HalfStepEnvironment, environment_model
from ..scenario import Scenario
from ..scenario_estimator import PARAMETERS
from ..scenario_estimator import SOURCES as ALL_SOURCES
from ..torques import build_source, source_params
from ..torques.eddy_current import eddy_sphere_torque
from ..torques.residual_magnetic import residual_magnetic_torque, sunlit
from ..window import EnvRows, env_rows, rk4_window, stage_grid

Array = NDArray[np.float64]

@njit(cache=True)
def _skew(v: Array) -> Array:  # pragma: no cover
    m = np.zeros((3, 3))
    m[0, 1] = -v[2]
    m[0, 2] = v[1]
    m[1, 0] = v[2]
    m[1, 2] = -v[0]
    m[2, 0] = -v[1]
    m[2, 1] = v[0]
    return m


@njit(cache=True)
def error_dynamics(omega: Array, dtau_dp: Array, inertia: Array, inv_inertia: Array) -> Array:  # pragma: no cover
    """``F`` (``6 + n_p`` square) of the error state at body rate ``omega`` (module doc)."""
    n_p = dtau_dp.shape[1]
    d = 6 + n_p
    f = np.zeros((d, d))
    f[0:3, 0:3] = -_skew(omega)
    for k in range(3):
        f[k, 3 + k] = 1.0
    h = inertia @ omega
    f[3:6, 3:6] = inv_inertia @ (_skew(h) - _skew(omega) @ inertia)
    if n_p:
        f[3:6, 6:] = inv_inertia @ dtau_dp
    return f


@njit(cache=True)
def propagate_covariance(states: Array, dtau_dp: Array, p0: Array, h: float, inertia: Array,
                         inv_inertia: Array, q_acc: float, q_par: Array) -> Array:  # pragma: no cover
    """``P`` carried over the steps of ``states`` (``(n + 1, 7)``, the grid states): per step the
    transition ``exp(F h)`` to fourth order with ``F`` at the step's start, plus the process noise
    of white angular acceleration (``q_acc``) and random-walk coefficients (``q_par``)."""
    n = states.shape[0] - 1
    d = p0.shape[0]
    p = p0.copy()
    eye = np.eye(d)
    qd = np.zeros((d, d))
    for k in range(3):
        qd[k, k] = q_acc * h ** 3 / 3.0
        qd[k, 3 + k] = q_acc * h ** 2 / 2.0
        qd[3 + k, k] = q_acc * h ** 2 / 2.0
        qd[3 + k, 3 + k] = q_acc * h
    for k in range(d - 6):
        qd[6 + k, 6 + k] = q_par[k] * h
    for i in range(n):
        a = error_dynamics(states[i, 4:], dtau_dp[i], inertia, inv_inertia) * h
        a2 = a @ a
        phi = eye + a + a2 / 2.0 + (a2 @ a) / 6.0 + (a2 @ a2) / 24.0
        p = phi @ p @ phi.T + qd
    return 0.5 * (p + p.T)


@dataclass
class Window:
    """The tabulated torques of one window: steps ``first .. first + steps - 1`` of the grid."""

    first: int
    steps: int
    other: Array  # (steps, 4, 3) N m: the torques with fixed coefficients
    unit: Array  # (steps, 4, 3, n_p): the torque per unit estimated coefficient
    env: EnvRows  # the half-step grid rows of the window (2 steps + 1)

    def torques(self, p: Array, i0: int = 0, i1: int | None = None) -> Array:
        """Stage torques ``(n, 4, 3)`` of local steps ``i0 .. i1 - 1`` with coefficients ``p``."""
        i1 = self.steps if i1 is None else i1
        out = self.other[i0:i1]
        if p.size:
            out = out + self.unit[i0:i1] @ p
        return np.ascontiguousarray(out)


class VehicleModel:
    """A scenario's rigid body with a torque subset and optional estimated coefficients.

    Parameters
    ----------
    scenario : Scenario
        Gives the inertia, the orbit/environment, the integration step and each torque's
        parameters (the nominal coefficients).
    sources : sequence of str
        Torque subset (names of :data:`ALL_SOURCES`).
    eddy_model : "sphere" or "three_coefficient" or None
        Overrides the scenario's eddy model (None: the scenario's).
    estimate : sequence of str
        Coefficients in the state (:data:`PARAMETERS`); each needs its torque in ``sources``
        and ``eddy_k`` the sphere model.
    window : float
        Seconds of grid steps tabulated at once (a whole number of steps).
    """

    def __init__(self, scenario: Scenario, sources: Sequence[str] = ALL_SOURCES, *,
                 eddy_model: str | None = None, estimate: Sequence[str] = (), window: float = 60.0) -> None:
        unknown = set(sources) - set(ALL_SOURCES)
        if unknown:
            raise ValueError(f"unknown torque sources {sorted(unknown)} (known: {', '.join(ALL_SOURCES)})")
        self.scenario = scenario
        self.sources = tuple(s for s in ALL_SOURCES if s in sources)
        self.inertia = np.ascontiguousarray(scenario.spacecraft.inertia, dtype=float)
        self.inv_inertia = np.ascontiguousarray(np.linalg.inv(self.inertia))
        self.h_ns = scenario.integration_step_ns
        self.h = self.h_ns * 1e-9
        self.window_steps = max(1, round(window / self.h))
        self.env = HalfStepEnvironment(environment_model(scenario), self.h_ns)
        params = {s: source_params(s, scenario) for s in self.sources}
        if "eddy_current" in params and eddy_model is not None:
            params["eddy_current"]["model"] = eddy_model
        self.eddy_model = params.get("eddy_current", {}).get("model")
        self.estimate = tuple(e for e in PARAMETERS if e in estimate)
        if set(estimate) - set(PARAMETERS):
            raise ValueError(f"can estimate only {PARAMETERS}, not {sorted(set(estimate) - set(PARAMETERS))}")
        if "eddy_k" in self.estimate and self.eddy_model != "sphere":
            raise ValueError("eddy_k is estimated with the eddy_current source and the sphere model")
        if "residual_moment" in self.estimate and "residual_magnetic" not in self.sources:
            raise ValueError("residual_moment is estimated with the residual_magnetic source")
        k_nominal: list[float] = []
        m_nominal: list[float] = []
        fixed = []
        self.dark_change = np.zeros(3)
        for name in self.sources:
            if name == "eddy_current" and "eddy_k" in self.estimate:
                k_nominal.append(float(params[name]["k"]))
            elif name == "residual_magnetic" and "residual_moment" in self.estimate:
                moment = np.asarray(params[name]["moment"], dtype=float)
                m_nominal.extend(moment.tolist())
                self.dark_change = np.asarray(params[name].get("dark_change", (0, 0, 0)), dtype=float)
            else:
                fixed.append(build_source(name, params[name]))
        # Order of p: [K] then [M_x, M_y, M_z], as PARAMETERS (the loop above follows ALL_SOURCES,
        # residual_magnetic before eddy_current: put K first).
        self.fixed = fixed
        self.nominal_parameters = np.array(k_nominal + m_nominal, dtype=float)
        self.n_p = self.nominal_parameters.size

    # --- tabulation ------------------------------------------------------------------------------

    def _tables(self, stages: Array, env: EnvRows) -> tuple[Array, Array]:
        q, w = stages[:, :4], stages[:, 4:]
        other = np.zeros((len(stages), 3))
        for src in self.fixed:
            other = other + src.batch(q, w, env)
        unit = np.zeros((len(stages), 3, self.n_p))
        if self.estimate:
            b = quat.rotate_inverse_many(q, env.b_eci)
            col = 0
            if "eddy_k" in self.estimate:
                unit[:, :, 0] = eddy_sphere_torque(1.0, w, b)
                col = 1
            if "residual_moment" in self.estimate:
                for k in range(3):
                    unit[:, :, col + k] = residual_magnetic_torque(np.eye(3)[k], b)
                dark = ~sunlit(env.solar_pressure)  # Table 1's switch (residual_moment)
                if dark.any() and np.any(self.dark_change):
                    other[dark] += residual_magnetic_torque(self.dark_change, b[dark])
        return other, unit

    def window_at(self, first: int, x: Array, p: Array, steps: int | None = None) -> Window:
        """Tabulate the torques of ``steps`` grid steps from grid index ``first``, along the
        prediction from state ``x`` with coefficients ``p`` (two predictor passes)."""
        m = self.window_steps if steps is None else int(steps)
        rows = env_rows(self.env.take(2 * first + np.arange(2 * m + 1)))
        env = EnvRows(rows)
        stage_env = env.take(stage_grid(m))
        torques = np.zeros((m, 4, 3))
        other = unit = None
        for _ in range(2):
            _, stages = rk4_window(np.asarray(x, dtype=float), self.h, torques, self.inertia, self.inv_inertia)
            o, u = self._tables(stages.reshape(-1, 7), stage_env)
            other, unit = o.reshape(m, 4, 3), u.reshape(m, 4, 3, self.n_p)
            torques = np.ascontiguousarray(other + (unit @ p if self.n_p else 0.0))
        return Window(first, m, other, unit, env)

    # --- propagation -------------------------------------------------------------------------------

    def states(self, x: Array, p: Array, win: Window, i0: int, i1: int) -> Array:
        """Grid states ``(i1 - i0 + 1, 7)`` from local step ``i0`` (state ``x``) to ``i1``."""
        if i1 == i0:
            return np.asarray(x, dtype=float)[None, :].copy()
        xs, _ = rk4_window(np.asarray(x, dtype=float), self.h, win.torques(p, i0, i1), self.inertia,
                           self.inv_inertia)
        return xs

    def sub_step(self, x: Array, p: Array, win: Window, i: int, tau: float) -> Array:
        """The state ``tau`` s (``0 <= tau < h``) after grid state ``x`` of local step ``i``: one RK4
        step of length ``tau`` with the step's stage torques."""
        if tau <= 0.0:
            return np.asarray(x, dtype=float).copy()
        xs, _ = rk4_window(np.asarray(x, dtype=float), float(tau), win.torques(p, i, i + 1), self.inertia,
                           self.inv_inertia)
        return xs[-1]

    def covariance(self, xs: Array, p_cov: Array, win: Window, i0: int, q_acc: float, q_par: Array) -> Array:
        """``P`` carried along the grid states ``xs`` that start at local step ``i0``."""
        n = len(xs) - 1
        if n == 0:
            return p_cov
        dtau = np.ascontiguousarray(win.unit[i0:i0 + n, 0]) if self.n_p else np.zeros((n, 3, 0))
        return propagate_covariance(np.ascontiguousarray(xs), dtau, np.ascontiguousarray(p_cov), self.h,
                                    self.inertia, self.inv_inertia, float(q_acc),
                                    np.ascontiguousarray(q_par, dtype=float))

    def trajectory(self, x0: Array, i_start: int, i_end: int, p: Array | None = None) -> Array:
        """Grid states from grid index ``i_start`` (state ``x0``) to ``i_end``, ``(i_end - i_start + 1, 7)``:
        a pure prediction (no updates), window by window."""
        p = self.nominal_parameters if p is None else np.asarray(p, dtype=float)
        out = [np.asarray(x0, dtype=float)[None, :]]
        x = np.asarray(x0, dtype=float)
        i = i_start
        while i < i_end:
            m = min(self.window_steps, i_end - i)
            win = self.window_at(i, x, p, m)
            xs = self.states(x, p, win, 0, m)
            out.append(xs[1:])
            x = xs[-1]
            i += m
        return np.concatenate(out)
