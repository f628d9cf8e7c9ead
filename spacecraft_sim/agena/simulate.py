"""The Agena graph's pieces, ROS-free, and the plain loop that runs them in one process.

The nodes of ``nodes/graph_agena.py`` call these very objects, so :func:`simulate_agena` gives the
bag's values to the bit (``tests/graph/test_agena_graph.py``).  The exchange, per step
``[t_k, t_k+1)`` (``msgs_doc/topics/agena.md``):

1. the plant publishes the state of ``t_k`` (:class:`AgenaStepper`);
2. the sensors sample it at their sample steps (:class:`AgenaSensors`, noise from a generator seeded
   by ``(seed, sensor, k)``: the same draw whoever takes it, in whatever order);
3. the controller answers with the compensating dipole and the torque-generator commands stamped
   ``t_k`` (:class:`~.compensation.CompensationController`);
4. each torque source gives its body torque at ``t_k`` from the state and the environment at ``t_k``
   (:class:`AgenaTorques`; the residual-magnetic source adds the commanded dipole);
5. the plant sums the torques in a fixed order and integrates one RK4 step of
   :class:`~.plant.AgenaPlant` (gravity gradient inside, at every stage) with the sum held
   ``linear`` (extrapolated from ``t_k-1`` and ``t_k``; constant at ``k = 0``) or ``zoh``, and the
   torque-generator commands held over the step.

Why gravity gradient is inside the plant: it is the restoring torque of the craft (1e-2 N m against
1e-5 N m of the others) and its attitude dependence is the libration itself; held over a 5 s step it
would shift the free-libration frequencies (an error at first order in the step), while formed at
every RK4 stage it costs nothing and keeps the plant fourth order.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .. import quaternion as quat
from ..scenario_agena import AgenaScenario
from .environment import OrbitEnvironment, aerodynamic_torque, magnetic_torque, solar_torque
from .plant import AgenaPlant, body_from_orbit
from .sensors import gimbal_pickoffs, horizon_roll_pitch, sun_sensor_yaw

Array = NDArray[np.float64]
SENSOR_IDS = {"horizon": 1, "gimbals": 2, "sun_yaw": 3}


def initial_state(s: AgenaScenario, plant: AgenaPlant) -> Array:
    """The state at ``t = 0``: the scenario's 3-2-1 angles from the orbit frame, its rate relative
    to the orbit frame, gimbals at null."""
    i = s.initial
    return plant.state_from_angles(0.0, i.roll, i.pitch, i.yaw, omega_rel=i.rate)


class AgenaStepper:
    """The plant node's one state and one integrator: ``x = [q (body -> orbit), omega, sigma]``."""

    def __init__(self, s: AgenaScenario):
        self.plant = AgenaPlant(s.craft)
        self.step_ns, self.h = s.step_ns, s.step_ns * 1e-9
        self.hold = s.plant.torque_hold
        self.sources = tuple(sorted(s.sources))
        self.x = initial_state(s, self.plant)
        self.k = 0
        self.tau = self.plant.tau_nominal.copy()  # the command in effect over the last step
        self.previous: Array | None = None

    @property
    def t_ns(self) -> int:
        return self.k * self.step_ns

    def gimbal_rates(self) -> Array:
        """``sigma'`` at ``t_k`` under the command of the step that ended there (Eq. 10)."""
        return self.plant.gimbal_rates(self.t_ns * 1e-9, self.x, self.tau)

    def eci_attitude(self) -> Array:
        """``q`` body -> eci: the orbit frame's attitude in eci composed with ``x``'s."""
        c = self.plant.orbit_frame_eci(self.t_ns * 1e-9)
        return quat.multiply(quat.from_dcm(c), self.x[0:4])

    def advance(self, torques: dict[str, Array], tau_cmd: Array) -> None:
        """Step from ``t_k`` to ``t_k+1`` under the sources' torques and the commands stamped ``t_k``."""
        total = np.zeros(3)
        for source in self.sources:
            total = total + np.asarray(torques[source], dtype=float)
        t = self.t_ns * 1e-9
        slope = np.zeros(3)
        if self.hold == "linear" and self.previous is not None:
            slope = (total - self.previous) / self.h
        self.previous = total

        def torque(s: float, _x: Array) -> Array:
            return total + slope * (s - t)

        self.tau = np.array(tau_cmd, dtype=float)
        x = self.plant.step(t, self.x, self.h, torque, self.tau)
        if not np.all(np.isfinite(x)):
            raise FloatingPointError(f"the Agena state stopped being finite at t = {t + self.h:.3f} s")
        self.x = x
        self.k += 1


class AgenaTorques:
    """The environment torques of one source at the exchange times ``t_k = k h``: the library's
    pure functions (:mod:`.environment`) on the field, air and density sampled once on the step grid
    (:class:`~.environment.OrbitEnvironment` with the spacing ``h``, read by index, never
    interpolated)."""

    def __init__(self, s: AgenaScenario, source: str):
        self.source, self.craft = source, s.craft
        self.step_ns = s.step_ns
        self.omega0 = s.craft.orbit.mean_motion
        self.env: OrbitEnvironment | None = None
        if source in ("aerodynamic", "residual_magnetic"):
            plant = AgenaPlant(s.craft)
            self.env = OrbitEnvironment.build(plant, s.end_ns * 1e-9 + s.step, s.step,
                                              field=s.environment.magnetic_field,
                                              bulge_exponent=s.environment.bulge_exponent)

    def torque(self, t_ns: int, q: Array, dipole: Array | None = None) -> Array:
        """Body torque (N m) at ``t_ns`` for the attitude ``q`` (body -> orbit); ``dipole``: the
        commanded compensating moment (A m^2, residual magnetic only)."""
        if self.source == "solar_series":
            return solar_torque(self.craft.solar, self.omega0, t_ns * 1e-9 - self.craft.orbit.t_node)
        assert self.env is not None
        row = self.env._rows[t_ns // self.step_ns]  # type: ignore[attr-defined]
        a = body_from_orbit(np.asarray(q, dtype=float))
        if self.source == "aerodynamic":
            return aerodynamic_torque(self.craft.area_moment, a @ row[3:6], row[6], self.craft.drag_coefficient)
        return magnetic_torque(self.craft.magnetic_moment, np.zeros(3) if dipole is None else dipole, a @ row[0:3])


class AgenaSensors:
    """Horizon-sensor roll and pitch, gimbal pick-offs and the sun-sensor yaw of the scenario, each
    at its own sample steps with white Gaussian noise (:mod:`.sensors`)."""

    def __init__(self, s: AgenaScenario):
        self.seed = s.seed
        self.every = {name: s.sample_every(name) for name in s.agena_sensors}
        self.noise = {name: cfg.noise_std for name, cfg in s.agena_sensors.items()}

    def due(self, name: str, k: int) -> bool:
        return name in self.every and k % self.every[name] == 0

    def measure(self, name: str, k: int, x: Array) -> Array:
        """The measurement of ``name`` at step ``k`` from the true state ``x`` (rad)."""
        if name == "horizon":
            ideal = horizon_roll_pitch(x)
        elif name == "gimbals":
            ideal = gimbal_pickoffs(x)
        else:
            ideal = np.atleast_1d(sun_sensor_yaw(x))
        rng = np.random.default_rng([self.seed, SENSOR_IDS[name], k])
        return ideal + rng.normal(0.0, self.noise[name], ideal.shape) if self.noise[name] > 0 else ideal.copy()


@dataclass
class AgenaRun:
    """Every exchange time of an Agena run (SI): ``t`` (s), states ``x`` (N, 7 + n), gimbal rates,
    eci attitudes, the torques of each source, the commands, and the sensors' samples."""

    t: Array
    x: Array
    sigma_dot: Array
    q_eci: Array
    torques: dict[str, Array]
    dipole: Array
    tau: Array
    samples: dict[str, tuple[Array, Array]]
    wall_time: float
    estimate: object = None

    def angles(self) -> Array:
        """Roll, pitch, yaw (3-2-1 from the orbit frame) and the gimbal angles, rad: (N, 3 + n)."""
        return np.column_stack([AgenaPlant.angles(self.x), self.x[:, 7:]])

    @property
    def real_time_factor(self) -> float:
        return float(self.t[-1] / self.wall_time) if self.wall_time > 0 else math.inf


def simulate_agena(s: AgenaScenario, *, every: int = 1) -> AgenaRun:
    """The Agena graph in one loop (built-in controllers: ``compensation`` or ``none``): the bag's
    values to the bit.  ``every``: keep every ``every``-th exchange time (the last always)."""
    from .compensation import CompensationController

    if s.controller.type == "external":
        raise ValueError("the plain loop runs the built-in controllers only (compensation, none), not 'external'")
    wall0 = time.perf_counter()
    stepper = AgenaStepper(s)
    torques = {src: AgenaTorques(s, src) for src in stepper.sources}
    sensors = AgenaSensors(s)
    ctl = CompensationController(s)
    n = s.steps
    keep = [k for k in range(n + 1) if k % every == 0 or k == n]
    out_x, out_sd, out_q, out_d, out_tau = [], [], [], [], []
    out_t: dict[str, list[Array]] = {src: [] for src in stepper.sources}
    samples: dict[str, tuple[list[float], list[Array]]] = {name: ([], []) for name in sensors.every}
    for k in range(n + 1):
        x = stepper.x
        ctl.observe_state(k, x)
        for name in sensors.every:
            if sensors.due(name, k):
                y = sensors.measure(name, k, x)
                ctl.observe(name, k, y)
                samples[name][0].append(k * s.step_ns * 1e-9)
                samples[name][1].append(y)
        dipole, tau = ctl.command(k)
        step_torques = {src: m.torque(stepper.t_ns, x[0:4], dipole) for src, m in torques.items()}
        if k % every == 0 or k == n:
            out_x.append(x.copy())
            out_sd.append(stepper.gimbal_rates())
            out_q.append(stepper.eci_attitude())
            out_d.append(dipole.copy())
            out_tau.append(tau.copy())
            for src in stepper.sources:
                out_t[src].append(step_torques[src])
        if k < n:
            stepper.advance(step_torques, tau)
    wall = time.perf_counter() - wall0
    return AgenaRun(np.array(keep) * (s.step_ns * 1e-9), np.array(out_x), np.array(out_sd), np.array(out_q),
                    {src: np.array(v) for src, v in out_t.items()}, np.array(out_d), np.array(out_tau),
                    {name: (np.array(ts), np.array(ys)) for name, (ts, ys) in samples.items()}, wall, ctl.estimate)
