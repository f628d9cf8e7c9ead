"""The same physics as the node graph, in one plain loop without messaging.

It calls the very functions the nodes call -- the environment in the same batches
(:class:`~spacecraft_sim.environment.EnvironmentBatches`), :func:`spacecraft_sim.torques.build_source`,
the sensors of :func:`spacecraft_sim.sensors.registry.build_sensor`, the scenario's controller
(:func:`spacecraft_sim.control.from_scenario.build_controller`) and the one plant step
(:class:`spacecraft_sim.plant.Plant`) -- so its trajectory equals the recorded one to the bit, in
open and in closed loop.  It is the benchmark's "no messaging" reference and a quick way to run
campaigns.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numpy as np

from .environment import EnvironmentBatches, environment_model
from .initial import initial_state
from .plant import HeldDipole, Plant, exchanged_sources, sum_torques
from .scenario import Scenario
from .sensors.registry import build_sensor, published_vector, sensor_params
from .torques import actuator_from_params, build_source, source_params

CONTROL_SENSORS = ("magnetometer", "gyro", "spinner_horizon")
"""What the built-in controller reads (``nodes/controller.py``)."""


@dataclass
class Trajectory:
    t: np.ndarray  # (N+1,) s
    q: np.ndarray  # (N+1, 4) attitude, body -> eci
    omega: np.ndarray  # (N+1, 3) rad/s, body
    torques: dict[str, np.ndarray]  # source -> (N+1, 3) N m, body, at t_k
    commands: np.ndarray | None = None
    """Closed loop: the controller's ``/control/dipole`` at each step, (N+1, 3) A m^2."""
    dipoles: np.ndarray | None = None
    """With the magnetic actuator: the dipole applied over ``[t_k, t_{k+1})``, (N+1, 3) A m^2."""
    sensors: dict[str, dict[int, tuple[float, float, float]]] = field(default_factory=dict)
    """Vector-like sensors: step -> the published x, y, z."""
    transits: dict[str, list[tuple[float, int, int, float]]] = field(default_factory=dict)
    """The windowed exchange's mappers: every transit (time s, slit, star id, magnitude) in the
    order the mapper node publishes them (``msgs_doc/topics/transits.md``)."""


class _Loop:
    """The sensors, the controller and the actuator's latency rule of a plain-loop run, as the
    graph's sensor, controller and actuator nodes run them (both exchanges share this)."""

    def __init__(self, scenario: Scenario, names: list[str], controller: str | None, windowed: bool = False) -> None:
        self.actuator = None
        self.lag = 0
        if "magnetic_actuator" in names:
            self.actuator = actuator_from_params(source_params("magnetic_actuator", scenario))
            self.lag = 1 + self.actuator.latency_steps
        kind = controller or (scenario.controller.type if scenario.controller is not None else None)
        closed = self.actuator is not None and kind is not None
        if closed and kind == "external":
            raise ValueError("the plain loop runs built-in controllers only (kalman, simple); not 'external'")
        self.sensors = {s: build_sensor(s, sensor_params(s, scenario), scenario.seed, scenario.step)
                        for s in sorted(scenario.sensors)}
        self.previous: dict[str, tuple[float, np.ndarray] | None] = {s: None for s in self.sensors}
        self.readings: dict[str, dict[int, tuple[float, float, float]]] = {s: {} for s in self.sensors}
        # The windowed exchange: the mappers read every integration step of a converged window
        # (sample_window), not the exchange steps (sensors/mapper_steps.py).
        self.stepped = {s for s, m in self.sensors.items() if windowed and m.read_steps is not None}
        self.transits: dict[str, list[tuple[float, int, int, float]]] = {s: [] for s in self.stepped}
        self.ctrl = None
        if closed:
            from .control.from_scenario import build_controller

            missing = [s for s in CONTROL_SENSORS if s not in self.sensors]
            if missing:
                raise ValueError(f"the controller needs the sensors {', '.join(missing)}")
            self.ctrl = build_controller(scenario, kind)
        n = scenario.steps
        self.commands = np.zeros((n + 1, 3)) if closed else None
        self.dipoles = np.zeros((n + 1, 3)) if self.actuator is not None else None

    def sample(self, k: int, t: float, x: np.ndarray, env: object) -> None:
        """Exchange step ``k`` at ``t`` s: the sensors due read the state ``x``, the controller commands."""
        for s, model in self.sensors.items():
            if k % model.every or s in self.stepped:
                continue
            reading = model.read(t, x[:4], x[4:], env, self.previous[s])
            self.previous[s] = (t, x[:4].copy())
            values = published_vector(model, reading)
            if values is not None:
                self.readings[s][k] = values
        if self.ctrl is not None and self.commands is not None:
            r = self.readings
            h = r["spinner_horizon"].get(k) if k % self.sensors["spinner_horizon"].every == 0 else None
            meas = {"roll": h[0] if h is not None else None, "b_body": np.array(r["magnetometer"][k]),
                    "omega_body": np.array(r["gyro"][k])}
            self.commands[k] = self.ctrl.step(t, meas)

    def sample_window(self, t0_ns: int, h_ns: int, states: np.ndarray, rows: np.ndarray) -> None:
        """The mappers' transits of one converged window (``M + 1`` grid states, its ``/env/stages``
        rows), as the mapper nodes publish them."""
        from .sensors.mapper_steps import window_transits

        for s in sorted(self.stepped):
            self.transits[s].extend(window_transits(self.sensors[s].read_steps, t0_ns, h_ns, states, rows))

    def applied(self, k: int) -> np.ndarray:
        """The dipole held over exchange step ``k``: the command stamped ``t_{k-1-latency}``, saturated."""
        assert self.actuator is not None and self.dipoles is not None
        cmd = self.commands[k - self.lag] if self.commands is not None and k - self.lag >= 0 else np.zeros(3)
        self.dipoles[k] = self.actuator.saturate(cmd)
        return self.dipoles[k]


def simulate(scenario: Scenario, sources: Iterable[str] | None = None, controller: str | None = None) -> Trajectory:
    """Integrate ``scenario`` with its torque sources (or the named subset) and return every step.

    With a magnetic actuator and a built-in controller (``controller.type`` kalman or simple, or
    ``controller`` to override it) the loop is closed as in the graph: the sensors sample the state
    of ``t_k``, the controller commands, and the torque of ``t_k`` uses the command stamped
    ``t_{k-1-latency}`` (``msgs_doc/topics/control_dipole.md``).  An external controller cannot
    run here (``ValueError``).
    """
    if scenario.plant.exchange == "stages":
        return simulate_windowed(scenario, scenario.step, sources, scenario.plant.tolerance, controller)
    names = sorted(scenario.torques if sources is None else sources)
    models = {n: build_source(n, source_params(n, scenario)) for n in names}
    exchanged = exchanged_sources(names)
    q0, omega0 = initial_state(scenario)
    plant = Plant(scenario.spacecraft.inertia, q0, omega0, scenario.step_ns, scenario.integration_substeps,
                  scenario.plant.torque_hold)
    envs = EnvironmentBatches(environment_model(scenario), scenario.step_ns)
    n_steps = scenario.steps

    loop = _Loop(scenario, names, controller)
    qs = np.empty((n_steps + 1, 4))
    ws = np.empty((n_steps + 1, 3))
    taus = {n: np.empty((n_steps + 1, 3)) for n in names}
    for k in range(n_steps + 1):
        env = envs.at(k)
        x = plant.x
        qs[k], ws[k] = x[:4], x[4:]
        loop.sample(k, k * scenario.step_ns * 1e-9, x, env)
        held = None
        if loop.actuator is not None:
            env.dipole = loop.applied(k)  # type: ignore[attr-defined]
            held = HeldDipole(env.dipole, np.asarray(env.b_eci))  # type: ignore[attr-defined]
        for name in names:
            taus[name][k] = models[name].torque(x[:4], x[4:], env)
        if k == n_steps:
            break
        plant.advance(sum_torques({n: taus[n][k] for n in exchanged}, exchanged), held)
    t = np.arange(n_steps + 1) * (scenario.step_ns * 1e-9)
    return Trajectory(t, qs, ws, taus, loop.commands, loop.dipoles, loop.readings)


@dataclass
class WindowedTrajectory(Trajectory):
    passes: int = 0
    """Source evaluations summed over the windows (one per window and pass)."""
    windows: int = 0


def simulate_windowed(scenario: Scenario, window: float, sources: Iterable[str] | None = None,
                      tolerance: float = 1e-12, controller: str | None = None) -> WindowedTrajectory:
    """The windowed exchange (:mod:`spacecraft_sim.window`) in one plain loop: windows of ``window``
    seconds (a whole number of integration steps), every torque at every RK4 stage, recorded at every
    integration step, and a final zero-step window (the torques of the final state).

    In closed loop (a magnetic actuator and a built-in controller) a window is one exchange step: the
    actuator holds the command in effect by the latency rule over the window, and once the window has
    converged the sensors sample its state and the controller commands, as in the graph."""
    from .environment import HalfStepEnvironment
    from .window import EnvRows, WindowedPlant, env_at, env_rows

    names = sorted(scenario.torques if sources is None else sources)
    models = [build_source(n, source_params(n, scenario)) for n in names]
    h_ns = scenario.step_ns // scenario.integration_substeps
    m = round(window * 1e9 / h_ns)
    if m < 1 or abs(m * h_ns - window * 1e9) > 1.0:
        raise ValueError(f"window {window} s is not a whole number of integration steps of {h_ns * 1e-9:g} s")
    n_steps = scenario.steps * scenario.integration_substeps
    q0, omega0 = initial_state(scenario)
    plant = WindowedPlant(scenario.spacecraft.inertia, q0, omega0, h_ns, m, tolerance)
    envs = HalfStepEnvironment(environment_model(scenario), h_ns)

    def evaluator(window_env: EnvRows, extra: dict[str, object],
                  last: dict[str, np.ndarray]) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
        """The torque sum over one window's stages; each source's torques kept in ``last``."""

        def evaluate(grid: np.ndarray, states: np.ndarray) -> np.ndarray:
            env = window_env.take(grid)
            env.__dict__.update(extra)
            total = np.zeros((len(grid), 3))
            for name, model in zip(names, models, strict=True):
                last[name] = model.batch(states[:, :4], states[:, 4:], env)
                total = total + last[name]
            return total

        return evaluate

    loop = _Loop(scenario, names, controller, windowed=True)
    if loop.actuator is not None and m * h_ns != scenario.step_ns:
        raise ValueError("with a magnetic actuator a window is one exchange step (the command's hold)")
    qs = np.empty((n_steps + 1, 4))
    ws = np.empty((n_steps + 1, 3))
    taus = {n: np.zeros((n_steps + 1, 3)) for n in names}
    qs[0], ws[0] = plant.x[:4], plant.x[4:]
    passes = windows = 0
    while True:
        first = plant.steps_done
        steps = min(m, n_steps - first)
        t0_ns = first * h_ns
        last: dict[str, np.ndarray] = {}
        # What /env/stages carries for this window, and what a torque node reads from it.
        rows = env_rows(envs.take(2 * first + np.arange(2 * steps + 1)))
        window_env = EnvRows(rows)
        extra = {} if loop.actuator is None else {"dipole": loop.applied(t0_ns // scenario.step_ns)}

        res = plant.window(evaluator(window_env, extra, last), steps)
        passes += res.passes
        windows += 1
        if steps:
            qs[first + 1:first + steps + 1] = res.states[1:, :4]
            ws[first + 1:first + steps + 1] = res.states[1:, 4:]
        for name in names:
            taus[name][first:first + max(steps, 1)] = last[name].reshape(-1, 4, 3)[:, 0] if steps else last[name][:1]
        for i in range(steps) if steps else range(1):  # the sensors sample the converged window
            t_ns = t0_ns + i * h_ns
            if t_ns % scenario.step_ns:
                continue
            loop.sample(t_ns // scenario.step_ns, t_ns * 1e-9, res.states[i], env_at(rows, 2 * i))
        if steps:
            loop.sample_window(t0_ns, h_ns, res.states, rows)
        if steps == 0:
            break
    t = np.arange(n_steps + 1) * (h_ns * 1e-9)
    return WindowedTrajectory(t, qs, ws, taus, loop.commands, loop.dipoles, loop.readings, loop.transits,
                              passes=passes, windows=windows)
