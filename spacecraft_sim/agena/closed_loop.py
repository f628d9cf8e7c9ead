"""ROS-free closed loop of the paper's procedure: fly one orbit, identify, command the compensating
moments, fly on to 30 orbits; and the libration measures of Figs. 3-4 (seed 002, first paper).

:func:`run_compensation` is the whole sequence; the graph's compensation controller node is meant to
call the same three library steps (:func:`~.identification.identify`,
:func:`~.identification.compensating_moments`, then the magnetic actuator command).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .environment import EnvironmentTorque, OrbitEnvironment, SwitchOn
from .identification import (
    INITIAL_NAMES,
    Estimate,
    ModelRunner,
    compensating_moments,
    gyro_parameters_from_telemetry,
    identify,
    initial_state_from_telemetry,
)
from .parameters import Craft
from .plant import AgenaPlant
from .sensors import SensorSpec, sample

Array = NDArray[np.float64]

INITIAL_SCALES = np.array([math.radians(0.5), math.radians(0.5), math.radians(2.0), 1e-5, 1e-5, 1e-5])
"""Nominal perturbations (and scales) of the initial-state offsets roll, pitch, yaw (rad), rates (rad/s)."""


def libration_measures(t: Array, values: Array, period: float, first_orbit: int = 3,
                       last_orbit: int = 30) -> dict[str, Array]:
    """Half peak-to-peak and maximum |value| over orbits ``first_orbit``..``last_orbit`` (1-based,
    inclusive) of each column of ``values`` (N, c): ``{"half_pp": (c,), "max": (c,), "mean": (c,)}``."""
    sel = (t >= (first_orbit - 1) * period - 1e-6) & (t <= last_orbit * period + 1e-6)
    v = values[sel]
    return {"half_pp": 0.5 * (v.max(0) - v.min(0)), "max": np.abs(v).max(0), "mean": v.mean(0)}


@dataclass(frozen=True)
class CompensationRun:
    """Results of :func:`run_compensation` (angles in rad, moments in A m^2)."""

    craft: Craft
    estimate: Estimate
    delta_m: Array
    t: Array
    baseline: Array  # (N, 3 + n): roll, pitch, yaw, gimbals, no compensation
    compensated: Array  # the same with the compensating moments from the end of orbit 1
    before: dict[str, Array]
    after: dict[str, Array]
    wall_time: float

    @property
    def real_time_factor(self) -> float:
        return float(self.t[-1] / self.wall_time)


def _history(plant: AgenaPlant, xs: Array) -> Array:
    return np.column_stack([plant.angles(xs), xs[:, 7:]])


def run_compensation(craft: Craft, *, orbits: int = 30, step: float = 10.0, noise_std: float = math.radians(0.05),
                     sample_interval: float = 30.0, seed: int = 0, horizon_orbits: int = 3,
                     field: str = "igrf", warmup_orbits: int = 8,
                     data_orbits: int = 1, weights: tuple[float, float, float] = (1.0, 1.0, 1.0),
                     estimate_initial_state: bool = False, criterion: str = "least_squares",
                     ramp_orbits: float = 0.0, shaping: int = 0, shaping_limit: float = 5.0) -> CompensationRun:
    """Fly ``craft`` from the nominal state for ``warmup_orbits`` (so that the free librations excited
    by switching the disturbances on have decayed: the flight data of the paper are of a craft long in
    orbit; the run's orbit 1 starts after the warm-up), then for one orbit, identify the magnetic and area moments
    from its noisy roll, pitch and gimbal telemetry (area moments start from -- and, where not
    observable, stay at -- the craft's nominal values: the ground estimate; magnetic moments start
    from zero), predict ``horizon_orbits`` from the model's state at the end of orbit 1, command the
    compensating moments that minimise the predicted librations, and fly on to ``orbits``.

    ``estimate_initial_state``: the model starts from the state the telemetry gives
    (:func:`~.identification.initial_state_from_telemetry` with the gyro parameters of Eqs. 14-16
    from the same data) with offsets on its angles and rates estimated after the moments (experimental:
    see docs/agena_equations.md); otherwise it starts from the true state.

    ``criterion``, ``ramp_orbits``, ``shaping``, ``shaping_limit``: the controller's ``criterion``,
    ``ramp``, ``shaping`` and ``shaping_limit`` (the moment comes on as a raised cosine over that many
    orbits from the end of orbit 1, with ``shaping`` pulses per axis over the next orbit, predicted and
    flown alike; :class:`~.environment.SwitchOn`)."""
    wall0 = time.perf_counter()
    plant = AgenaPlant(craft)
    period = craft.orbit.period
    per_orbit = math.ceil(period / sample_interval)
    t_orbit = per_orbit * sample_interval  # one telemetry orbit, on the sample grid
    n_total = math.ceil(orbits * period / step)
    n_warm = round(warmup_orbits * t_orbit / step)
    t_w = n_warm * step
    env = OrbitEnvironment.build(plant, t_w + n_total * step + t_orbit * (horizon_orbits + 1), 0.5 * step, field=field)
    truth = EnvironmentTorque(craft, env)
    _, xw = plant.propagate(0.0, plant.nominal_state(), step, n_warm, truth, every=max(n_warm, 1))
    x0 = xw[-1]
    n1 = round(data_orbits * t_orbit / step)
    ts1, xs1 = plant.propagate(t_w, x0, step, n1, truth)
    tel = sample(ts1, xs1, np.random.default_rng(seed), SensorSpec(noise_std, sample_interval),
                 SensorSpec(noise_std, sample_interval))
    p0 = np.concatenate([np.zeros(3), craft.area_moment])
    dp = np.array([5.0, 5.0, 5.0, 20.0, 20.0, 20.0])
    if estimate_initial_state:
        d, tau = gyro_parameters_from_telemetry(plant, tel.t, tel.pitch, tel.sigma)
        x_start = initial_state_from_telemetry(plant, tel.t, tel.roll, tel.pitch, tel.sigma, d, tau)
        runner = ModelRunner(craft, env, x_start, tel.t, step=step, t_start=t_w, initial=INITIAL_NAMES)
        p0 = np.append(p0, np.zeros(len(INITIAL_NAMES)))
        dp = np.append(dp, INITIAL_SCALES)
    else:  # the model starts from the true state at the start of the data orbit
        runner = ModelRunner(craft, env, x0, tel.t, step=step, t_start=t_w)
    est = identify(runner, tel.channels(), p0, dp, noise_std=noise_std)
    p_hat = est.p_full
    _, x_model_end = runner.run(p_hat[None, :])
    t_on = t_w + n1 * step
    t_pred = t_on + sample_interval * np.arange(horizon_orbits * per_orbit + 1)
    switch_on = SwitchOn(t_on, ramp_orbits * period, shaping, period)
    shaped = switch_on if switch_on.shaped else None
    predictor = ModelRunner(craft, env, x_model_end[0], t_pred, step=step, t_start=t_on, switch_on=shaped)
    theta, _ = compensating_moments(predictor, p_hat[:6], per_orbit=per_orbit, weights=weights, criterion=criterion,
                                    pulse_limit=shaping_limit)
    delta_m = theta[0:3]
    # fly on: baseline and compensated from the true state at the end of orbit 1
    rest = n_total - n1
    x_both = np.stack([xs1[-1], xs1[-1]])
    both = EnvironmentTorque(craft, env, compensating_moment=np.stack([np.zeros_like(theta), theta]),
                             switch_on=shaped)
    ts2, xs2 = plant.propagate(t_on, x_both, step, rest, both)
    t = np.concatenate([ts1, ts2[1:]]) - t_w
    base = _history(plant, np.concatenate([xs1, xs2[1:, 0]]))
    compd = _history(plant, np.concatenate([xs1, xs2[1:, 1]]))
    wall = time.perf_counter() - wall0
    return CompensationRun(craft, est, delta_m, t, base, compd, libration_measures(t, base, period, 3, orbits),
                           libration_measures(t, compd, period, 3, orbits), wall)


def report_lines(run: CompensationRun) -> list[str]:
    """A plain-text summary of :func:`run_compensation`: estimate, compensating moments, libration
    amplitudes (deg) before and after, wall time and real-time factor."""
    est = run.estimate
    lines = [f"{run.craft.name}: identified from orbit 1"]
    for name, value, std in zip(est.names, est.values, est.std, strict=True):
        text = "not observable" if value is None else f"{value:10.4f} +- {std:.3g}"
        lines.append(f"  {name:4s} {text}")
    lines.append("  compensating moment (A m^2): " + ", ".join(f"{v:.3f}" for v in run.delta_m))
    labels = ["roll", "pitch", "yaw"] + [f"gimbal{i + 1}" for i in range(run.baseline.shape[1] - 3)]
    lines.append("  orbits 3-30       half p-p before/after (deg)   max before/after (deg)")
    for k, lab in enumerate(labels):
        b, a = run.before, run.after
        lines.append(f"  {lab:8s}  {math.degrees(b['half_pp'][k]):8.3f} {math.degrees(a['half_pp'][k]):8.3f}"
                     f"   {math.degrees(b['max'][k]):8.3f} {math.degrees(a['max'][k]):8.3f}")
    lines.append(f"  wall time {run.wall_time:.1f} s, real-time factor {run.real_time_factor:.0f}")
    return lines
