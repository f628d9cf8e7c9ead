"""Environment node: orbit, Earth's field, sun, shadow and air at each simulated time.

Subscribes ``/clock``; for each clock time publishes the six ``/env/*`` topics stamped with it.
The environment depends on time only, so the model is sampled in vectorised batches of future
steps (IGRF costs ~10 ms a call but ~50 us a point in a batch).
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np
from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, MagneticField
from std_msgs.msg import Float64MultiArray

from spacecraft_sim import contract
from spacecraft_sim.constants import MU_EARTH, SOLAR_CONSTANT
from spacecraft_sim.environment import EnvironmentBatches, EnvironmentConfig, EnvironmentModel, HalfStepEnvironment
from spacecraft_sim.window import ENV_COLUMNS, env_rows

from .common import DATA_QOS, SimNode, set_stamp, set_vec, stamp_ns
from .main import run_node
from .windows import pack, unpack

DEFAULTS: dict[str, Any] = {
    "epoch": "2026-03-20T12:00:00Z",
    "semi_major_axis": 6878137.0,
    "eccentricity": 0.0,
    "inclination": 1.6996,
    "raan": 0.0,
    "argument_of_perigee": 0.0,
    "true_anomaly": 0.0,
    "gravitational_parameter": MU_EARTH,
    "magnetic_field": "igrf",
    "shadow": "cylindrical",
    "atmosphere": "exponential",
    "corotating_atmosphere": True,
    "solar_constant": SOLAR_CONSTANT,
    "solar_pressure_override": -1.0,
    "step_ns": 100_000_000,
    "batch": contract.ENV_BATCH,
    "exchange": "held",  # stages: answer /plant/stages with /env/stages (msgs_doc/topics/windows.md)
    "integration_step_ns": 100_000_000,
}


class EnvironmentNode(SimNode):
    def __init__(self, **kwargs: Any):
        super().__init__("environment", DEFAULTS, **kwargs)
        p = self.param
        self.model = EnvironmentModel(EnvironmentConfig.from_parameters({k: p(k) for k in DEFAULTS}))
        self.step_ns = int(p("step_ns"))
        self.batches = EnvironmentBatches(self.model, self.step_ns, int(p("batch")))
        self.pub = {
            contract.ORBIT: self.create_publisher(Odometry, contract.ORBIT, DATA_QOS),
            contract.MAGNETIC_FIELD: self.create_publisher(MagneticField, contract.MAGNETIC_FIELD, DATA_QOS),
            contract.SUN_DIRECTION: self.create_publisher(Vector3Stamped, contract.SUN_DIRECTION, DATA_QOS),
            contract.SOLAR_PRESSURE: self.create_publisher(FluidPressure, contract.SOLAR_PRESSURE, DATA_QOS),
            contract.AIR_VELOCITY: self.create_publisher(Vector3Stamped, contract.AIR_VELOCITY, DATA_QOS),
            contract.DYNAMIC_PRESSURE: self.create_publisher(
                FluidPressure, contract.DYNAMIC_PRESSURE, DATA_QOS
            ),
        }
        self._last = -1
        if p("exchange") == "stages":
            self.h_ns = int(p("integration_step_ns"))
            self.half_steps = HalfStepEnvironment(self.model, self.h_ns)
            self.stages_pub = self.create_publisher(Float64MultiArray, contract.ENV_STAGES, DATA_QOS)
            self.create_subscription(Float64MultiArray, contract.PLANT_STAGES, self.on_stages, DATA_QOS)
        else:
            self.create_subscription(Clock, contract.CLOCK, self.on_clock, DATA_QOS)

    def on_stages(self, msg: Float64MultiArray) -> None:
        """A window's first pass: the environment on its half-step grid (it depends on time only)."""
        w = unpack(msg)
        if w.t0_ns <= self._last:
            return
        self._last = w.t0_ns
        k0 = w.t0_ns // self.h_ns
        sample = self.half_steps.take(2 * k0 + np.arange(2 * w.steps + 1))
        self.send(self.stages_pub, pack(w.t0_ns, 0, w.steps, env_rows(sample), ENV_COLUMNS))

    @staticmethod
    def _stamped(cls: type, t_ns: int) -> Any:
        msg = cls()
        set_stamp(msg.header.stamp, t_ns)
        msg.header.frame_id = contract.ECI
        return msg

    def on_clock(self, msg: Clock) -> None:
        t_ns = stamp_ns(msg.clock)
        if t_ns <= self._last:
            return
        self._last = t_ns
        if t_ns % self.step_ns:
            self.fail(f"{contract.CLOCK} t = {t_ns} ns is not a whole number of steps of {self.step_ns} ns")
            return
        s = self.batches.at(t_ns // self.step_ns)
        orbit = self._stamped(Odometry, t_ns)
        orbit.child_frame_id = contract.ECI
        set_vec(orbit.pose.pose.position, s.r)
        orbit.pose.pose.orientation.w = 1.0
        set_vec(orbit.twist.twist.linear, s.v)
        field = self._stamped(MagneticField, t_ns)
        set_vec(field.magnetic_field, s.b_eci)
        sun = self._stamped(Vector3Stamped, t_ns)
        set_vec(sun.vector, s.sun_direction)
        solar = self._stamped(FluidPressure, t_ns)
        solar.fluid_pressure = float(s.solar_pressure)
        air = self._stamped(Vector3Stamped, t_ns)
        set_vec(air.vector, s.air_velocity)
        dyn = self._stamped(FluidPressure, t_ns)
        dyn.fluid_pressure = float(s.dynamic_pressure)
        for topic, m in (
            (contract.ORBIT, orbit),
            (contract.MAGNETIC_FIELD, field),
            (contract.SUN_DIRECTION, sun),
            (contract.SOLAR_PRESSURE, solar),
            (contract.AIR_VELOCITY, air),
            (contract.DYNAMIC_PRESSURE, dyn),
        ):
            self.send(self.pub[topic], m)


def main(args: list[str] | None = None) -> int:
    return run_node(EnvironmentNode, args)


if __name__ == "__main__":
    sys.exit(main())
