"""Sequential attitude determination from mapper transits: a multiplicative extended Kalman filter.

State: attitude ``q`` (body -> eci), body rate ``omega`` and the estimated model coefficients ``p``
(:class:`~spacecraft_sim.determination.model.VehicleModel`); error state ``[dtheta (body), domega,
dp]`` with covariance ``P``.  The filter lives on the vehicle model's RK4 grid ``t_i = i h``: between
transits it propagates the state with the model's torques and ``P`` with the error dynamics; a
transit at ``t`` in ``[t_j, t_j + h)`` is predicted from the grid state ``x_j`` by a sub-step of
``t - t_j`` (seed 000: "extrapolate the vehicle state to the celestial observation time, and at
this time the vehicle state is updated"), identified (:mod:`.identify`), and, when identified,
used in a scalar update (Joseph form) of ``x_j``; the correction ``dtheta`` is folded into ``q``
(``q <- q (x) [1, dtheta/2]``, normalised).

The API is the one a ROS node or a bag reader drives: :meth:`TransitEKF.update` with one
:class:`~spacecraft_sim.determination.transits.Observation` at a time (in time order), and
:meth:`TransitEKF.predict` for the attitude, rates and 6x6 covariance at any later time.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import quaternion as quat
from ..sensors import StarCatalogue, load_catalogue
from .identify import IDENTIFIED, REJECTED, Gates, match_star, match_sun
from .model import VehicleModel, Window, error_dynamics
from .transits import STAR, SUN, MapperConfig, Observation

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Estimate:
    """The filter's answer at ``t``: attitude, body rate, the 6x6 covariance of ``[dtheta (body,
    rad), domega (rad/s)]``, the coefficients and their covariance."""

    t: float
    q: Array
    omega: Array
    covariance: Array
    parameters: Array
    parameter_covariance: Array


@dataclass(frozen=True)
class UpdateResult:
    """What became of one transit: ``status`` (identified, unidentified, ambiguous, rejected,
    late), the catalogue id used (``0`` the Sun, ``None`` if not used), the timing innovation (s)
    and its predicted standard deviation (s), and the grid index of the updated state."""

    time: float
    sensor: str
    status: str
    star_id: int | None
    innovation: float = float("nan")
    sigma: float = float("nan")
    grid_index: int = -1


@dataclass
class _State:
    i: int
    x: Array
    p: Array
    cov: Array
    win: Window | None = None


@dataclass
class FilterTuning:
    """Process noise and gates.  ``q_acc``: white angular acceleration (rad^2/s^3); ``q_par``: the
    coefficients' random walk (per coefficient, unit^2/s)."""

    q_acc: float = 1e-18
    q_par: tuple[float, ...] = ()
    gates: Gates = field(default_factory=Gates)


class TransitEKF:
    """Multiplicative EKF on mapper transits (module doc).

    Parameters
    ----------
    model : VehicleModel
    t0 : float
        Start time (s since the epoch); the filter starts at the grid point at or before it.
    q0, omega0 : initial attitude and rate estimates
    covariance0 : (6 + n_p) square initial covariance of ``[dtheta, domega, dp]``
    parameters0 : initial coefficients (default the model's nominal ones)
    config : MapperConfig (slits, noise, limiting magnitude of both mappers)
    catalogue : star catalogue to identify against (default the packaged one)
    """

    def __init__(self, model: VehicleModel, t0: float, q0: ArrayLike, omega0: ArrayLike, covariance0: ArrayLike,
                 parameters0: ArrayLike | None = None, config: MapperConfig | None = None,
                 catalogue: StarCatalogue | None = None, tuning: FilterTuning | None = None) -> None:
        self.model = model
        self.config = MapperConfig() if config is None else config
        self.tuning = FilterTuning() if tuning is None else tuning
        cat = load_catalogue() if catalogue is None else catalogue
        self.catalogue = cat.brighter_than(self.config.limiting_magnitude + 4.0 * self.config.magnitude_noise)
        rng = np.random.default_rng(0)  # the mappers' geometry only; no noise is drawn
        self.star_slits = self.config.star_mapper(rng).slits
        self.sun_slits = self.config.sun_mapper(rng).slits
        p = model.nominal_parameters if parameters0 is None else np.asarray(parameters0, dtype=float)
        d = 6 + model.n_p
        cov = np.asarray(covariance0, dtype=float)
        if cov.shape != (d, d) or p.shape != (model.n_p,):
            raise ValueError(f"covariance0 must be {d}x{d} and parameters0 of length {model.n_p}")
        q_par = np.asarray(self.tuning.q_par, dtype=float)
        self._q_par = q_par if q_par.size == model.n_p else np.zeros(model.n_p)
        i0 = int(math.floor(t0 / model.h + 1e-9))
        x = np.concatenate((quat.normalize(q0), np.asarray(omega0, dtype=float)))
        self.state = _State(i0, x, p.copy(), cov.copy())
        self.log: list[UpdateResult] = []

    # --- propagation ------------------------------------------------------------------------------

    def _advance(self, st: _State, j: int) -> None:
        m = self.model
        while st.i < j:
            if st.win is None or st.i >= st.win.first + st.win.steps:
                st.win = m.window_at(st.i, st.x, st.p)
            i0 = st.i - st.win.first
            i1 = min(st.win.steps, j - st.win.first)
            xs = m.states(st.x, st.p, st.win, i0, i1)
            st.cov = m.covariance(xs, st.cov, st.win, i0, self.tuning.q_acc, self._q_par)
            st.x = xs[-1].copy()
            st.i = st.win.first + i1
        if st.win is None or st.i >= st.win.first + st.win.steps:
            st.win = m.window_at(st.i, st.x, st.p)

    def _at(self, st: _State, t: float) -> tuple[Array, Array, Array]:
        """State at ``t`` in the grid step of ``st``, its transition from the grid state, and the
        environment row of the grid point."""
        m = self.model
        i = st.i - st.win.first
        tau = t - st.i * m.h
        x_t = m.sub_step(st.x, st.p, st.win, i, tau)
        dtau = st.win.unit[i, 0] if m.n_p else np.zeros((3, 0))
        a = error_dynamics(st.x[4:], np.ascontiguousarray(dtau), m.inertia, m.inv_inertia) * tau
        phi = np.eye(6 + m.n_p) + a + 0.5 * a @ a
        return x_t, phi, np.asarray(2 * i)

    def predict(self, t: float) -> Estimate:
        """The estimate at ``t`` (>= the last update's grid time), without changing the filter."""
        st = copy.copy(self.state)
        j = int(math.floor(t / self.model.h + 1e-9))
        if j < st.i:
            raise ValueError(f"predict({t}) is before the filter's time {st.i * self.model.h}")
        self._advance(st, j)
        x_t, phi, _ = self._at(st, t)
        cov = phi @ st.cov @ phi.T
        return Estimate(t, x_t[:4], x_t[4:], cov[:6, :6], st.p.copy(), cov[6:, 6:])

    # --- update -----------------------------------------------------------------------------------

    def update(self, obs: Observation) -> UpdateResult:
        """Propagate to the transit, identify it, and update with it if identified."""
        m = self.model
        st = self.state
        j = int(math.floor(obs.time / m.h + 1e-9))
        if j < st.i:
            res = UpdateResult(obs.time, obs.sensor, "late", None)
            self.log.append(res)
            return res
        self._advance(st, j)
        x_t, phi, row = self._at(st, obs.time)
        p_t = phi @ st.cov @ phi.T
        q_t, w_t = x_t[:4], x_t[4:]
        env = st.win.env
        cfg = self.config
        if obs.sensor == STAR:
            slit = self.star_slits[obs.slit_id]
            status, cand, _ = match_star(self.catalogue, slit, obs.magnitude, q_t, w_t, p_t[:3, :3],
                                         cfg.star_timing_noise, cfg.magnitude_noise, env.r[row],
                                         self.tuning.gates)
        elif obs.sensor == SUN:
            status, cand, _ = match_sun(env.sun_direction[row], self.sun_slits[obs.slit_id], q_t, w_t,
                                        p_t[:3, :3], cfg.sun_timing_noise, self.tuning.gates)
        else:
            raise ValueError(f"unknown sensor {obs.sensor!r}")
        if status != IDENTIFIED or cand is None:
            res = UpdateResult(obs.time, obs.sensor, status, None, grid_index=st.i)
            self.log.append(res)
            return res
        h_row = np.zeros(6 + m.n_p)
        h_row[:3] = cand.h_theta
        h_row = h_row @ phi
        ph = st.cov @ h_row
        s = float(h_row @ ph) + cand.r
        gain = ph / s
        dx = gain * cand.nu
        dq = np.concatenate(([1.0], 0.5 * dx[:3]))
        st.x[:4] = quat.normalize(quat.multiply(st.x[:4], dq))
        st.x[4:] += dx[3:6]
        st.p = st.p + dx[6:]
        ikh = np.eye(len(dx)) - np.outer(gain, h_row)
        st.cov = ikh @ st.cov @ ikh.T + cand.r * np.outer(gain, gain)
        star_id = 0 if cand.index < 0 else int(self.catalogue.ids[cand.index])
        res = UpdateResult(obs.time, obs.sensor, IDENTIFIED, star_id, -cand.nu / cand.g_dot,
                           math.sqrt(s) / abs(cand.g_dot), st.i)
        self.log.append(res)
        return res

    @property
    def estimate(self) -> Estimate:
        """The estimate at the filter's current grid time."""
        return self.predict(self.state.i * self.model.h)


__all__ = ["Estimate", "FilterTuning", "REJECTED", "TransitEKF", "UpdateResult"]
