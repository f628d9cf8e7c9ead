"""Closed-loop harness (ROS-free): rigid body + environment + sensors + magnetic actuator + controller.

A plain, deterministic loop (seeded ``numpy`` generators, fixed-step RK4) for the spinner magnetic
control scenario (seed 002, second paper; ``scenarios/spinner_magnetic_control.yaml``): the same
controller, sensor models and plant step the graph's nodes and :func:`spacecraft_sim.simulate.simulate`
run, in a loop of its own for the controller's studies.

Per control step ``k`` (``t_k = k * step``):

1. sensors read the true state at ``t_k``: magnetometer (every step), rate gyro (every step),
   horizon-sensor roll error (every ``horizon_period`` seconds, rounded to whole steps);
2. ``controller.step(t_k, measurements)`` returns the dipole command;
3. the command enters the latency FIFO (:func:`~spacecraft_sim.torques.magnetic_actuator.command_queue`)
   and the dipole popped from it is held in the body over ``[t_k, t_{k+1})`` -- a command
   computed from measurements stamped ``t_k`` acts over ``[t_{k+1+L}, t_{k+2+L})``;
4. the one plant step (:class:`spacecraft_sim.plant.Plant`, the same as the graph's and the plain
   loop's) integrates ``substeps`` RK4 steps: ``m x B_body`` formed at every stage (the dipole held
   in the body, the field extrapolated in eci) plus, optionally, the gravity-gradient torque of
   ``t_k`` held linearly.

Recorded: spin-axis angle to the orbit normal (the body spin axis, so nutation shows), spin rate,
applied dipole, mode, true and estimated yaw/roll, and the dipole "energy"
``E2 = int |m|^2 dt`` (A^2 m^4 s; proportional to the coil's ohmic energy ``R I^2`` for a fixed
coil) beside ``E1 = int |m| dt`` (A m^2 s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import quaternion as quat
from ..analysis.control import dipole_energy, settling_time
from ..constants import MU_EARTH
from ..environment import EnvironmentBatches, EnvironmentConfig, EnvironmentModel
from ..initial import spinner_initial_state
from ..orbit import KeplerElements, elements_to_state
from ..plant import HeldDipole, Plant
from ..sensors import Magnetometer, SpinnerHorizonSensor
from ..torques.gravity_gradient import gravity_gradient_torque
from ..torques.magnetic_actuator import MagneticActuator, command_queue
from ._vec import cross
from .magnetic_controller import (
    ControllerParams,
    SimpleMagneticController,
    SpinnerMagneticController,
)

Array = NDArray[np.float64]

__all__ = [
    "ClosedLoopConfig",
    "ClosedLoopResult",
    "make_controller",
    "reference_field_fn",
    "run_closed_loop",
]


@dataclass(frozen=True)
class ClosedLoopConfig:
    """Everything the loop needs (SI).  ``initial``: the keys of
    :func:`spacecraft_sim.initial.spinner_initial_state` (``spin_rate``, ``tilt_from_orbit_normal``,
    ``tilt_azimuth``, ``cone_angle``, ``spin_phase``)."""

    epoch: str
    elements: KeplerElements
    inertia: Array
    initial: dict[str, float]
    nominal_spin_rate: float
    max_dipole: float | tuple[float, float, float]
    mu: float = MU_EARTH
    latency_steps: int = 0
    field_model: str = "dipole"
    reference_field_model: str = "dipole"
    gravity_gradient: bool = True
    horizon_period: float = 6.0
    roll_noise: float = math.radians(0.1)
    roll_bias: float = 0.0
    magnetometer_noise: float = 1e-7
    gyro_noise: float = 1e-5
    seed: int = 0
    substeps: int = 2
    spin_axis_body: tuple[float, float, float] = (0.0, 1.0, 0.0)
    controller: dict[str, Any] = field(default_factory=dict)
    """Overrides of :class:`ControllerParams` fields (SI)."""


@dataclass
class ClosedLoopResult:
    t: Array
    angle: Array
    """Angle (rad) between the body spin axis and the orbit normal."""
    spin_rate: Array
    dipole: Array
    """Dipole applied over ``[t_k, t_{k+1})`` (body, A m^2)."""
    mode: Array
    roll_true: Array
    yaw_true: Array
    yaw_estimate: Array
    """NaN for controllers without a filter."""
    omega: Array
    """True body rate (rad/s), (N, 3)."""
    energy_sq: float
    """``int |m|^2 dt`` of the applied dipole, A^2 m^4 s."""
    energy_abs: float
    """``int |m| dt``, A m^2 s."""
    nominal_spin_rate: float
    wall_time: float = 0.0

    def settling_time(self, angle_tol: float = math.radians(1.0), spin_tol: float = 0.01) -> float:
        """First time after which the angle stays below ``angle_tol`` and the relative spin error
        below ``spin_tol`` to the end of the run (inf if never):
        :func:`spacecraft_sim.analysis.control.settling_time`."""
        ok = (self.angle < angle_tol) & (np.abs(self.spin_rate / self.nominal_spin_rate - 1.0) < spin_tol)
        return settling_time(self.t, ok)

    def energy_until(self, t_end: float, squared: bool = True) -> float:
        """Dipole energy accumulated over ``[0, t_end)``
        (:func:`spacecraft_sim.analysis.control.dipole_energy`; the loop holds its last sample for a
        whole step)."""
        return dipole_energy(self.t, self.dipole, t_end, self.t[-1] + (self.t[1] - self.t[0]), squared)


def reference_field_fn(config: ClosedLoopConfig, model: str | None = None):
    """``B_eci(t)`` (N, 3) of the field model ``model`` (default the controller's reference)."""
    env = EnvironmentModel(
        EnvironmentConfig(
            epoch=config.epoch,
            elements=config.elements,
            mu=config.mu,
            field_model=model or config.reference_field_model,
            shadow="none",
            atmosphere="none",
        )
    )
    return lambda t: env.sample(t).b_eci


def make_controller(config: ClosedLoopConfig, kind: str = "kalman", step: float = 0.5, **overrides: Any):
    """The paper's (``kind="kalman"``) or the simple (``"simple"``) controller for ``config``."""
    inertia = np.asarray(config.inertia, dtype=float)
    s = np.asarray(config.spin_axis_body, dtype=float)
    ia = float(s @ inertia @ s)
    it = float(np.trace(inertia) - ia) / 2.0
    kw: dict[str, Any] = {
        "axial_inertia": ia,
        "transverse_inertia": it,
        "nominal_spin_rate": config.nominal_spin_rate,
        "max_dipole": config.max_dipole,
        "control_step": step,
        "latency_steps": config.latency_steps,
        "spin_axis_body": tuple(config.spin_axis_body),
        "roll_sigma": math.hypot(config.roll_noise, 0.5 * math.radians(0.1)),
        "magnetometer_sigma": max(config.magnetometer_noise, 1e-9),
    }
    kw.update(config.controller)
    kw.update(overrides)
    params = ControllerParams(**kw)
    cls = {"kalman": SpinnerMagneticController, "simple": SimpleMagneticController}[kind]
    return cls(params, config.elements, reference_field_fn(config), mu=config.mu, t0=0.0)


def _orbit_axes(r: Array, v: Array) -> Array:
    x = r / np.linalg.norm(r)
    z = cross(r, v)
    z /= np.linalg.norm(z)
    return np.stack((x, cross(z, x), z))


def run_closed_loop(
    config: ClosedLoopConfig,
    controller: Any,
    duration: float,
    step: float,
) -> ClosedLoopResult:
    """Run ``controller`` in the loop for ``duration`` s with control step ``step`` (module doc)."""
    import time as _time

    wall0 = _time.perf_counter()
    n = math.floor(duration / step + 1e-9)
    inertia = np.asarray(config.inertia, dtype=float)
    s_body = np.asarray(config.spin_axis_body, dtype=float)
    env = EnvironmentModel(
        EnvironmentConfig(
            epoch=config.epoch,
            elements=config.elements,
            mu=config.mu,
            field_model=config.field_model,
            shadow="none",
            atmosphere="none",
        )
    )
    ss = np.random.SeedSequence(config.seed)
    rng_h, rng_m, rng_g = (np.random.default_rng(s) for s in ss.spawn(3))
    horizon = SpinnerHorizonSensor(
        rng=rng_h,
        rate_hz=1.0 / config.horizon_period,
        noise_std=config.roll_noise,
        bias=config.roll_bias,
        spin_axis=s_body,
    )
    mag = Magnetometer(rng=rng_m, rate_hz=1.0 / step, noise_std=config.magnetometer_noise)
    actuator = MagneticActuator(config.max_dipole, config.latency_steps)
    fifo = command_queue(config.latency_steps)
    roll_every = max(1, round(config.horizon_period / step))

    r0, v0 = elements_to_state(config.elements, config.mu)
    q0, w0 = spinner_initial_state(r0, v0, inertia, config.initial)
    step_ns = round(step * 1e9)
    plant = Plant(inertia, q0, w0, step_ns, config.substeps, "linear")
    envs = EnvironmentBatches(env, step_ns)
    normal = cross(r0, v0)
    normal /= np.linalg.norm(normal)

    out_t = step * np.arange(n)
    angle = np.empty(n)
    spin = np.empty(n)
    omega = np.empty((n, 3))
    dip = np.empty((n, 3))
    mode = np.full(n, -1, dtype=int)
    roll_true = np.empty(n)
    yaw_true = np.empty(n)
    yaw_est = np.full(n, np.nan)
    mu = config.mu
    for k in range(n):
        e = envs.at(k)
        r, v, b_eci = e.r, e.v, e.b_eci
        x = plant.x
        q, w = x[:4], x[4:]
        c_bi = quat.dcm(q)
        s_eci = c_bi @ s_body
        axes = _orbit_axes(r, v)
        s_orb = axes @ s_eci
        angle[k] = math.atan2(math.hypot(s_orb[0], s_orb[1]), s_orb[2])
        spin[k] = float(w @ s_body)
        omega[k] = w
        roll_true[k] = math.asin(-s_orb[0])
        yaw_true[k] = math.asin(s_orb[1])

        meas: dict[str, Any] = {
            "b_body": mag.measure(q, b_eci),
            "omega_body": w + config.gyro_noise * rng_g.standard_normal(3),
            "roll": None,
        }
        if k % roll_every == 0:
            rd = horizon.measure(q, r)
            meas["roll"] = rd.roll if rd.valid else None
        m_cmd = controller.step(float(out_t[k]), meas)
        fifo.append(actuator.saturate(m_cmd))
        m = fifo.popleft()
        dip[k] = m
        last = getattr(controller, "last", {})
        mode[k] = last.get("mode", -1)
        kf = getattr(controller, "kf", None)
        if kf is not None:
            yaw_est[k] = kf.yaw
        gg = gravity_gradient_torque(mu, quat.rotate_inverse(q, r), inertia) if config.gravity_gradient else np.zeros(3)
        plant.advance(gg, HeldDipole(m, np.asarray(b_eci)))

    run_end = n * step  # the last sample's dipole is held over [t_{n-1}, t_n) too
    return ClosedLoopResult(
        t=out_t,
        angle=angle,
        spin_rate=spin,
        omega=omega,
        dipole=dip,
        mode=mode,
        roll_true=roll_true,
        yaw_true=yaw_true,
        yaw_estimate=yaw_est,
        energy_sq=dipole_energy(out_t, dip, run_end=run_end),
        energy_abs=dipole_energy(out_t, dip, run_end=run_end, squared=False),
        nominal_spin_rate=config.nominal_spin_rate,
        wall_time=_time.perf_counter() - wall0,
    )
