"""The tether plant step, the tension law as a controller, and the plain loop of a tether scenario.

The tether plant node (``nodes/plant_tether.py``), the tension controller node
(``nodes/controller_tether.py``) and :func:`simulate_tether` call these very objects, so the graph
and the plain loop agree to the bit.

Exchange (per step ``[t_k, t_{k+1})``, as for the torques of the rigid-body graph): the plant
publishes the state of ``t_k``, the controller answers with the tension command stamped ``t_k``
(``/control/tension``), and the plant integrates Eqs. (3) (:func:`spacecraft_sim.tether.equations_of_motion`,
in the orbit angle ``phi = phi1_dot t``) over the step in ``substeps`` RK4 steps with the tension
held by ``tension_hold``: ``linear`` extrapolates it from the commands of ``t_{k-1}`` and ``t_k``
(second order, like ``plant.torque_hold: linear``; held at ``k = 0``), ``zoh`` holds it constant
(first order: a law applied with a lag of half a step).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from . import tether as te
from .dynamics import rk4_step
from .scenario_tether import TetherScenario

Array = NDArray[np.float64]
HOLDS = ("linear", "zoh")


@dataclass(frozen=True)
class TensionLaw:
    """Eq. (8) as a controller: ``F = m~ phi1_dot^2 l_max tau_sigma``, ``tau_sigma`` from
    :meth:`spacecraft_sim.tether.AngleHold.tension` at ``sigma = l / l_max`` (N; it reads the
    length only)."""

    hold: te.AngleHold
    max_length: float
    reduced_mass: float
    orbit_rate: float

    @classmethod
    def from_scenario(cls, s: TetherScenario) -> TensionLaw:
        return cls(te.AngleHold(s.lambda_max, s.controller.angle), s.max_length, s.reduced_mass, s.orbit_rate)

    def tension(self, length: float) -> float:
        x = np.array([length / self.max_length, self.hold.theta_set, 0.0, 0.0])
        return float(te.tension_force(self.hold.tension(x), self.reduced_mass, self.orbit_rate, self.max_length))


class TetherPlant:
    """The subsatellite's in-plane state, stepped by one exchange interval at a time.

    State ``x = [sigma, theta, sigma', theta']`` (dimensionless, primes ``d/dphi``); SI views:
    :attr:`length` (m), :attr:`angle` (rad), :attr:`length_rate` (m/s), :attr:`angle_rate` (rad/s).
    """

    def __init__(self, scenario: TetherScenario) -> None:
        s = scenario
        self.lambda_max, self.max_length = s.lambda_max, s.max_length
        self.rate, self.reduced_mass = s.orbit_rate, s.reduced_mass
        self.step_ns, self.substeps = s.step_ns, s.integration_substeps
        self.hold = s.plant.tension_hold
        if self.hold not in HOLDS:
            raise ValueError(f"tension_hold must be one of {HOLDS}, got {self.hold!r}")
        l_dot, theta_dot = s.initial_rates()
        t = s.tether
        self.x = np.array([t.initial_length / self.max_length, t.initial_angle,
                           l_dot / (self.max_length * self.rate), theta_dot / self.rate])
        self.k = 0
        self.previous: float | None = None

    @property
    def t_ns(self) -> int:
        return self.k * self.step_ns

    @property
    def length(self) -> float:
        return float(self.x[0] * self.max_length)

    @property
    def angle(self) -> float:
        return float(self.x[1])

    @property
    def length_rate(self) -> float:
        return float(self.x[2] * self.max_length * self.rate)

    @property
    def angle_rate(self) -> float:
        return float(self.x[3] * self.rate)

    def tension_parameter(self, force: float) -> float:
        """``tau_sigma = F / (m~ phi1_dot^2 l_max)``, Eq. (6b)."""
        return force / (self.reduced_mass * self.rate**2 * self.max_length)

    def advance(self, force: float) -> None:
        """Step from ``t_k`` to ``t_{k+1}`` under the tension command ``force`` (N) stamped ``t_k``."""
        tau_k = self.tension_parameter(force)
        slope = 0.0
        if self.hold == "linear" and self.previous is not None:
            slope = tau_k - self.previous  # per exchange interval
        self.previous = tau_k
        h_phi = self.rate * self.step_ns * 1e-9
        dphi = h_phi / self.substeps
        lam = self.lambda_max

        def f(phi: float, x: Array) -> Array:
            return te.equations_of_motion(x, tau_k + slope * phi / h_phi, lam)

        x = self.x
        for i in range(self.substeps):
            x = rk4_step(f, i * dphi, x, dphi)
        if not np.all(np.isfinite(x)) or x[0] <= 0.0:
            raise FloatingPointError(
                f"the tether state stopped being physical at t = {(self.k + 1) * self.step_ns * 1e-9:.3f} s "
                f"(sigma = {x[0]:.3g}): the subsatellite reached the station or the step is too long")
        self.x = x
        self.k += 1


@dataclass
class TetherTrajectory:
    """Every exchange time of a tether run, SI: ``t`` s, ``length`` m, ``angle`` rad, rates m/s and
    rad/s, ``tension`` N (the command stamped ``t_k``)."""

    t: Array
    length: Array
    angle: Array
    length_rate: Array
    angle_rate: Array
    tension: Array


def simulate_tether(scenario: TetherScenario) -> TetherTrajectory:
    """The tether graph in one loop (built-in controller only): the bag's values, to the bit."""
    if scenario.controller.type != "angle_hold":
        raise ValueError("the plain loop runs the built-in controller only (angle_hold), not 'external'")
    plant = TetherPlant(scenario)
    law = TensionLaw.from_scenario(scenario)
    n = scenario.steps
    out = np.empty((n + 1, 5))
    for k in range(n + 1):
        force = law.tension(plant.length)
        out[k] = (plant.length, plant.angle, plant.length_rate, plant.angle_rate, force)
        if k < n:
            plant.advance(force)
    t = np.arange(n + 1) * (scenario.step_ns * 1e-9)
    return TetherTrajectory(t, *out.T)
