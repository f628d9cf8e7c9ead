"""The estimator as the graph runs it: a scenario's EKF, and the mappers' transit events put in
time order for it (issue 12).  The estimator node (``nodes/estimator.py``) and ``spacecraft-sim
estimate BAG`` both drive :class:`TransitStream`, so a bag's reduction equals the live one.

Ordering.  Each mapper publishes its transits window by window, each window closed by an end mark
stamped at the window's end (``msgs_doc/topics/transits.md``); the mappers are separate nodes, so
their streams interleave arbitrarily.  The stream keeps every transit until the *release* -- the
least end mark over the mappers -- has passed it by ``GUARD`` (1 s, against the timing noise that
can put a transit of the next window before this window's end), then hands it to the EKF in order
of time.  A transit released at ``R`` has its true time before ``R``, so it was published before
its mapper's end mark ``<= R``: the transits reach the EKF in the order of their times, whatever the
interleaving, and a bag read in stamp order gives the same updates.  At the run's end mark every
remaining transit is released.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import quaternion as quat
from ..initial import initial_state
from ..scenario import Scenario
from ..scenario_estimator import torque_subset
from ..sensors.registry import sensor_rng
from ..sensors.star_mapper import DEFAULT_HALF_LENGTH, DEFAULT_SLIT_TILTS
from ..sensors.sun_sensor import DEFAULT_HALF_LENGTH as SUN_HALF_LENGTH
from ..sensors.sun_sensor import DEFAULT_TILT
from .ekf import FilterTuning, TransitEKF, UpdateResult
from .model import VehicleModel
from .run import perturbed_start
from .transits import STAR, SUN, MapperConfig, Observation

Array = NDArray[np.float64]

GUARD_NS = 1_000_000_000
"""How far the release must have passed a transit before it goes to the EKF (module doc)."""

MAPPERS = {"star_mapper": STAR, "sun_mapper": SUN}
"""Mapper sensor -> the :class:`Observation` sensor kind."""


def mapper_config(scenario: Scenario) -> MapperConfig:
    """The scenario's mapper settings as the filter's :class:`MapperConfig` (the sensor models'
    defaults where the scenario is silent)."""
    st = scenario.sensors.get("star_mapper")
    sun = scenario.sensors.get("sun_mapper")

    def get(section: Any, field: str, dflt: Any) -> Any:
        v = None if section is None else getattr(section, field)
        return dflt if v is None else v

    return MapperConfig(
        star_slit_tilts=tuple(float(x) for x in get(st, "slit_tilts", DEFAULT_SLIT_TILTS)),
        star_half_length=float(get(st, "half_length", DEFAULT_HALF_LENGTH)),
        limiting_magnitude=float(get(st, "limiting_magnitude", 3.5)),
        star_timing_noise=float(get(st, "timing_noise_std", 0.0)),
        magnitude_noise=float(get(st, "magnitude_noise_std", 0.0)),
        sun_tilt=float(get(sun, "tilt", DEFAULT_TILT)),
        sun_half_length=float(get(sun, "half_length", SUN_HALF_LENGTH)),
        sun_timing_noise=float(get(sun, "timing_noise_std", 0.0)),
        earth_margin=float(get(st, "earth_margin", 0.0)),
    )


def build_filter(scenario: Scenario) -> TransitEKF:
    """The EKF of ``scenario.estimator``: its model's torque subset and estimated coefficients, the
    prior -- ASSUMED: the scenario's initial state perturbed by one draw of ``N(0, sigma^2)``
    (``initial_attitude_sigma`` per axis, ``initial_rate_sigma``) seeded by the scenario seed and
    the name ``estimator``; coefficients at their nominal values, ``parameter_sigma`` relative."""
    est = scenario.estimator
    if est is None:
        raise ValueError("the scenario has no estimator section")
    estimate = tuple(n.strip() for n in est.estimate.split(",") if n.strip())
    model = VehicleModel(scenario, torque_subset(est.torques), eddy_model=est.eddy_model, estimate=estimate)
    sigma = np.r_[[est.initial_attitude_sigma] * 3, [est.initial_rate_sigma] * 3]
    q_true, w_true = initial_state(scenario)
    q0, w0 = perturbed_start(np.asarray(q_true), np.asarray(w_true), sigma, sensor_rng(scenario.seed, "estimator"))
    p_sigma = np.abs(model.nominal_parameters) * est.parameter_sigma
    cov0 = np.diag(np.r_[sigma, p_sigma] ** 2)
    tuning = FilterTuning(q_acc=est.process_noise)
    return TransitEKF(model, 0.0, q0, w0, cov0, config=mapper_config(scenario), tuning=tuning)


def odometry_covariances(q: Array, cov6: Array) -> tuple[Array, Array]:
    """The 6x6 ``pose.covariance`` and ``twist.covariance`` of ``/estimator/attitude``
    (``nav_msgs/Odometry``: pose in the header frame ``eci``, twist in the child frame ``body``) from
    the filter's covariance of ``[dtheta (body), domega (body)]``: the attitude block turned to eci
    axes (``C P C^T``, rotations about eci x, y, z), the rate block as it is; position and linear
    velocity are not estimated (zero rows).  The attitude-rate cross terms do not fit the message."""
    c = quat.dcm(q)
    pose, twist = np.zeros((6, 6)), np.zeros((6, 6))
    pose[3:, 3:] = c @ cov6[:3, :3] @ c.T
    twist[3:, 3:] = cov6[3:, 3:]
    return pose, twist


def covariance_from_odometry(q: Array, pose: Array, twist: Array) -> Array:
    """The block-diagonal 6x6 body covariance of ``[dtheta, domega]`` an ``/estimator/attitude``
    message carries (the inverse of :func:`odometry_covariances`, without the cross terms)."""
    c = quat.dcm(q)
    out = np.zeros((6, 6))
    out[:3, :3] = c.T @ np.asarray(pose).reshape(6, 6)[3:, 3:] @ c
    out[3:, 3:] = np.asarray(twist).reshape(6, 6)[3:, 3:]
    return out


@dataclass(frozen=True)
class Output:
    """One estimate the node publishes: ``stamp_ns`` (the filter's grid time), attitude, rate, the
    6x6 covariance of ``[dtheta (body), domega]``, and the update it follows (None: the end)."""

    stamp_ns: int
    q: Array
    omega: Array
    covariance: Array
    result: UpdateResult | None


@dataclass
class TransitStream:
    """The mappers' transit events in, the EKF's estimates out (module doc)."""

    ekf: TransitEKF
    mappers: tuple[str, ...]
    end_ns: int
    buffer: list[tuple[float, str, int, float, int]] = field(default_factory=list)
    marks: dict[str, int] = field(default_factory=dict)
    released_ns: int = -1
    log: list[tuple[Observation, int, UpdateResult]] = field(default_factory=list)
    """Every transit handed to the EKF: the observation, the true star id of the event (scoring
    only; the EKF never sees it) and what became of it."""
    finished: bool = False

    def transit(self, mapper: str, row: tuple[float, int, int, float]) -> None:
        """One transit event ``(time s, slit, star id, magnitude)`` of ``mapper``."""
        time, slit, star_id, magnitude = row
        self.buffer.append((float(time), mapper, int(slit), float(magnitude), int(star_id)))

    def end_mark(self, mapper: str, t_ns: int) -> list[Output]:
        """``mapper``'s window ended at ``t_ns``: release what every mapper has closed."""
        self.marks[mapper] = max(int(t_ns), self.marks.get(mapper, -1))
        if self.finished or any(m not in self.marks for m in self.mappers):
            return []
        release = min(self.marks[m] for m in self.mappers)
        if release <= self.released_ns:
            return []
        self.released_ns = release
        final = release >= self.end_ns
        limit = math.inf if final else (release - GUARD_NS) * 1e-9
        ready = sorted((b for b in self.buffer if b[0] < limit), key=lambda b: b[:3])
        self.buffer = [b for b in self.buffer if b[0] >= limit]
        out = [o for o in (self._update(b) for b in ready) if o is not None]
        if final:
            self.finished = True
            t_end = max(self.end_ns, self.ekf.state.i * self.ekf.model.h_ns)
            e = self.ekf.predict(t_end * 1e-9)
            out.append(Output(t_end, e.q, e.omega, e.covariance, None))
        return out

    def _update(self, b: tuple[float, str, int, float, int]) -> Output | None:
        time, mapper, slit, magnitude, star_id = b
        kind = MAPPERS[mapper]
        obs = Observation(time, kind, slit, magnitude if kind == STAR else float("nan"))
        res = self.ekf.update(obs)
        self.log.append((obs, star_id, res))
        if res.star_id is None:
            return None
        st = self.ekf.state
        return Output(st.i * self.ekf.model.h_ns, st.x[:4].copy(), st.x[4:].copy(), st.cov[:6, :6].copy(), res)
