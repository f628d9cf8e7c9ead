"""The compensation controller of the Agena graph, ROS-free (seed 002, first paper).

It commands, at every exchange step ``t_k``, the torque-generator commands (Eq. 13, held) and the
compensating magnetic moment: zero until the end of the data orbit, then the moment of
Eqs. (23)-(24) (``controller.criterion: least_squares``) or of the constrained criterion
(``constrained``: pitch's predicted half peak-to-peak minimised, roll and yaw held within
:data:`~.identification.ROLL_GROWTH` and :data:`~.identification.YAW_GROWTH` of their predicted values
without compensation), applied over ``controller.ramp`` orbits as a raised cosine (0: a step) plus
``controller.shaping`` raised-cosine pulses per axis over the next orbit (each within
``controller.shaping_limit``; constrained criterion only) -- all predicted as applied, so that the
moment chosen is the best for what is flown.  With ``controller.type: compensation`` it keeps one
orbit of horizon-sensor roll and pitch and gimbal pick-offs, from ``data_start`` orbits on (on the
sample grid), and at the
last sample of that orbit identifies the residual magnetic and area moments
(:func:`~.identification.identify`, Eqs. 20-22 iterated) and the compensating moment
(:func:`~.identification.compensating_moments`) -- the same three library steps as
:func:`~.closed_loop.run_compensation`, which the graph's node and the plain loop call alike.

Its model starts from the **true** state at the start of the data orbit (read on ``/plant/orbit_attitude``
and ``/plant/gimbals``), as :func:`~.closed_loop.run_compensation` does by default; the paper starts it
from its filtered telemetry, which the library offers as experimental
(``estimate_initial_state``; docs/agena_equations.md).  ``none`` commands a zero moment (the baseline).
"""

from __future__ import annotations

import math
import time

import numpy as np
from numpy.typing import NDArray

from ..scenario_agena import AgenaScenario
from .environment import OrbitEnvironment, SwitchOn
from .identification import Estimate, ModelRunner, compensating_moments, identify
from .plant import AgenaPlant

Array = NDArray[np.float64]
PERTURBATIONS = np.array([5.0, 5.0, 5.0, 20.0, 20.0, 20.0])
"""``dP_j`` of Eq. (20): 5 A m^2 for the magnetic, 20 m^3 for the area moments (as run_compensation)."""


class CompensationController:
    def __init__(self, s: AgenaScenario):
        self.s = s
        self.kind = s.controller.type
        self.plant = AgenaPlant(s.craft)
        self.tau = self.plant.tau_nominal.copy()
        self.dipole = np.zeros(3)
        self.moment = np.zeros(3)  # the compensating moment chosen (A m^2): the dipole once the ramp is over
        self.theta = np.zeros(3)  # the switch-on's parameters (moment, shaping pulses)
        self.switch_on = SwitchOn(math.inf)
        self.ramp = s.controller.ramp * s.period  # s
        self.pulses = s.controller.shaping
        self.estimate: Estimate | None = None
        self.identification_wall = 0.0
        self.k_start = self.k_end = -1
        if self.kind == "compensation":
            every = s.sample_every("horizon")
            interval = s.agena_sensors["horizon"].interval
            self.per_orbit = math.ceil(s.period / interval)
            self.every = every
            self.k_start = round(s.controller.data_start * s.period / interval) * every
            self.k_end = self.k_start + self.per_orbit * every
        self.x_start: Array | None = None
        self.data: dict[int, dict[str, Array]] = {}

    @property
    def data_steps(self) -> list[int]:
        """The sample steps of the data orbit (both ends included)."""
        if self.kind != "compensation":
            return []
        return list(range(self.k_start, self.k_end + 1, self.every))

    def observe_state(self, k: int, x: Array) -> None:
        """The true state (the model's start) at the start of the data orbit."""
        if k == self.k_start:
            self.x_start = np.array(x, dtype=float)

    def observe(self, sensor: str, k: int, y: Array) -> None:
        if self.kind == "compensation" and sensor in ("horizon", "gimbals") and self.k_start <= k <= self.k_end:
            self.data.setdefault(k, {})[sensor] = np.array(y, dtype=float)

    def missing(self, k: int) -> list[str]:
        """What the command of step ``k`` still waits for (empty: ready)."""
        if self.kind != "compensation" or k != self.k_end or self.estimate is not None:
            return []
        out = [] if self.x_start is not None else [f"the true state at step {self.k_start}"]
        for j in self.data_steps:
            have = self.data.get(j, {})
            out += [f"{name} at step {j}" for name in ("horizon", "gimbals") if name not in have]
        return out

    def command(self, k: int) -> tuple[Array, Array]:
        """``(dipole A m^2 body, tau N m per CMG)`` for step ``k`` (identifies at the data orbit's end)."""
        if self.kind == "compensation" and k == self.k_end and self.estimate is None:
            missing = self.missing(k)
            if missing:
                raise RuntimeError("the compensation cannot identify yet: missing " + ", ".join(missing[:3]))
            self._identify()
        if self.estimate is None:
            return self.dipole.copy(), self.tau.copy()
        return self.switch_on.moment(k * self.s.step_ns * 1e-9, self.theta), self.tau.copy()

    def _identify(self) -> None:
        wall0 = time.perf_counter()
        s, c = self.s, self.s.controller
        h = s.step_ns * 1e-9
        steps = self.data_steps
        t = np.array(steps, dtype=float) * h
        rows = [self.data[j] for j in steps]
        channels = np.array([np.concatenate([r["horizon"], r["gimbals"]]) for r in rows])
        model_step = c.model_step
        interval = s.agena_sensors["horizon"].interval
        t_end = t[-1] + interval * (c.horizon_orbits * self.per_orbit + 2)
        env = OrbitEnvironment.build(self.plant, t_end, 0.5 * model_step, field=s.environment.magnetic_field,
                                     bulge_exponent=s.environment.bulge_exponent)
        assert self.x_start is not None
        runner = ModelRunner(s.craft, env, self.x_start, t, step=model_step, t_start=float(t[0]))
        p0 = np.concatenate([np.zeros(3), s.craft.area_moment])
        noise = max(s.agena_sensors["horizon"].noise_std, s.agena_sensors["gimbals"].noise_std)
        est = identify(runner, channels, p0, PERTURBATIONS, noise_std=noise)
        p_hat = est.p_full
        _, x_end = runner.run(p_hat[None, :])
        t_pred = t[-1] + interval * np.arange(c.horizon_orbits * self.per_orbit + 1)
        t_on = float(t[-1])
        self.switch_on = SwitchOn(t_on, self.ramp, self.pulses, s.period)
        predictor = ModelRunner(s.craft, env, x_end[0], t_pred, step=model_step, t_start=t_on,
                                switch_on=self.switch_on if self.switch_on.shaped else None)
        theta, _ = compensating_moments(predictor, p_hat[:6], per_orbit=self.per_orbit, weights=c.weights,
                                        criterion=c.criterion,
                                        pulse_limit=c.shaping_limit)
        self.theta = np.zeros(self.switch_on.size)
        self.theta[:len(theta)] = theta
        self.moment = self.theta[0:3].copy()
        self.estimate = est
        self.identification_wall = time.perf_counter() - wall0
