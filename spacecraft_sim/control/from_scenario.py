"""The controllers of a loaded scenario (the ROS controller node and any plain loop use this).

The one way from a scenario to a :class:`~.closed_loop.ClosedLoopConfig`: this module imports
:mod:`.closed_loop`, never the other way round.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..scenario import load
from .closed_loop import ClosedLoopConfig, make_controller

PASS_THROUGH = (
    "spin_time_constant", "pointing_horizon", "pointing_gain", "simple_time_constant", "nutation_time_constant",
    "spin_error_high", "spin_error_low", "hysteresis", "q_angle", "q_drift",
    "acquisition", "acquisition_enter", "acquisition_exit", "acquisition_time_constant",
)
"""Scenario ``controller`` keys handed to :class:`~spacecraft_sim.control.magnetic_controller.ControllerParams`."""


def controller_config(scenario: Any) -> ClosedLoopConfig:
    c = scenario.controller
    act = scenario.torques["magnetic_actuator"]
    sensors = scenario.sensors
    horizon = sensors.get("spinner_horizon")
    magnetometer, gyro = sensors.get("magnetometer"), sensors.get("gyro")
    return ClosedLoopConfig(
        epoch=scenario.epoch,
        elements=scenario.orbit.elements(),
        inertia=scenario.spacecraft.inertia,
        initial=scenario.spacecraft.initial.to_plain(),
        nominal_spin_rate=c.nominal_spin_rate,
        max_dipole=act.max_dipole,
        mu=scenario.orbit.gravitational_parameter,
        latency_steps=act.latency_steps,
        field_model=scenario.environment.magnetic_field,
        reference_field_model=c.reference_field,
        horizon_period=1.0 / horizon.rate if horizon is not None else 6.0,
        roll_noise=horizon.noise_std if horizon is not None else 0.0,
        magnetometer_noise=magnetometer.noise_std if magnetometer is not None else 0.0,
        gyro_noise=gyro.noise_std if gyro is not None else 0.0,
        seed=scenario.seed,
        substeps=scenario.integration_substeps,
        gravity_gradient="gravity_gradient" in scenario.torques,
        controller={k: getattr(c, k) for k in PASS_THROUGH if getattr(c, k) is not None},
    )


def build_controller(scenario: Any, kind: str | None = None):  # type: ignore[no-untyped-def]
    """The scenario's controller (``kind`` overrides ``controller.type``: kalman or simple)."""
    kind = kind or scenario.controller.type
    if kind not in ("kalman", "simple"):
        raise ValueError(f"no built-in controller of type {kind!r} (kalman or simple)")
    return make_controller(controller_config(scenario), kind, scenario.step)


def load_config(path: str | Path) -> tuple[ClosedLoopConfig, dict[str, float]]:
    """The closed-loop configuration of a scenario file (``scenarios/spinner_magnetic_control.yaml``)
    and ``{"duration": s, "step": s}``, through the scenario loader."""
    scenario = load(path)
    return controller_config(scenario), {"duration": scenario.duration, "step": scenario.step}
