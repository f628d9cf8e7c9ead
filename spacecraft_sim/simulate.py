"""The same physics as the node graph, in one plain loop without messaging.

It calls the very functions the nodes call (environment batches of the same size and alignment,
:func:`spacecraft_sim.torques.build_source`, :class:`~spacecraft_sim.dynamics.RigidBody` with the
same torque hold), so its trajectory equals the recorded one to the bit.  It is the benchmark's
"no messaging" reference and a quick way to run campaigns.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from .dynamics import RigidBody, torque_hold
from .environment import EnvironmentConfig, EnvironmentModel
from .initial import initial_state, orbit_elements
from .scenario import Scenario
from .timescales import parse_epoch
from .torques import build_source, source_params

ENV_BATCH = 1000
"""Steps per environment batch -- the environment node uses the same (bitwise-equal results)."""


@dataclass
class Trajectory:
    t: np.ndarray  # (N+1,) s
    q: np.ndarray  # (N+1, 4) attitude, body -> eci
    omega: np.ndarray  # (N+1, 3) rad/s, body
    torques: dict[str, np.ndarray]  # source -> (N+1, 3) N m, body


def environment_model(scenario: Scenario) -> EnvironmentModel:
    env = scenario.environment
    return EnvironmentModel(
        EnvironmentConfig(
            epoch=parse_epoch(scenario.epoch),
            elements=orbit_elements(scenario.orbit),
            mu=scenario.orbit["gravitational_parameter"],
            field_model=env["magnetic_field"],
            shadow=env["shadow"],
            atmosphere=env["atmosphere"],
            corotating_atmosphere=env["corotating_atmosphere"],
            solar_constant=env["solar_constant"],
            solar_pressure_override=env["solar_pressure"],
        )
    )


def simulate(scenario: Scenario, sources: Iterable[str] | None = None) -> Trajectory:
    """Integrate ``scenario`` with its torque sources (or the named subset) and return every step."""
    names = sorted(scenario.torques if sources is None else sources)
    models = [build_source(n, source_params(n, scenario)) for n in names]
    model = environment_model(scenario)
    body = RigidBody(scenario.spacecraft["inertia"])
    q0, omega0 = initial_state(scenario)
    x = np.concatenate((q0, omega0))
    n_steps, step_ns = scenario.steps, scenario.step_ns
    dt = step_ns * 1e-9
    hold = scenario.plant["torque_hold"]
    qs = np.empty((n_steps + 1, 4))
    ws = np.empty((n_steps + 1, 3))
    taus = {n: np.empty((n_steps + 1, 3)) for n in names}
    previous = None
    batch = None
    for k in range(n_steps + 1):
        j = k % ENV_BATCH
        if j == 0:
            times_ns = [(k + i) * step_ns for i in range(ENV_BATCH)]
            batch = model.sample(np.array(times_ns, dtype=float) * 1e-9)
        env = batch.at(j)  # type: ignore[union-attr]
        qs[k], ws[k] = x[:4], x[4:]
        total = np.zeros(3)
        for name, m in zip(names, models):
            tau = m.torque(x[:4], x[4:], env)
            taus[name][k] = tau
            total = total + tau
        if k == n_steps:
            break
        current = (total, x[:4].copy())
        fn = torque_hold(hold, previous, current, dt)
        previous = current
        x = body.propagate(x, dt, scenario.integration_substeps, fn)
    t = np.arange(n_steps + 1) * dt
    return Trajectory(t, qs, ws, taus)
