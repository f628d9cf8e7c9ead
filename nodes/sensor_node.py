"""The shape every sensor node shares: at each of its sample steps, read the true state and
environment of that stamp, call one sensor model, publish the stamped measurement.

Sensors see only ``/plant/state`` and ``/env/*``; they publish ``/sensors/<name>`` every
``every`` exchange steps (their rate), stamped with the step they sampled.  The plant does not
wait for sensors; the controller and actuator chain does (``msgs_doc/``).  With the windowed
exchange (``exchange: stages``) a sensor samples each converged window's ``/plant/trajectory`` and
``/env/stages`` instead (``msgs_doc/topics/windows.md``).
"""

from __future__ import annotations

import math
import struct
from types import SimpleNamespace
from typing import Any

import numpy as np
from geometry_msgs.msg import Vector3Stamped
from rclpy.duration import Duration
from sensor_msgs.msg import Imu, MagneticField, PointCloud2, PointField
from std_msgs.msg import Float64MultiArray

from spacecraft_sim import contract
from spacecraft_sim.sensors.mapper_steps import window_transits
from spacecraft_sim.sensors.registry import build_sensor, published_vector
from spacecraft_sim.window import env_at

from .common import DATA_QOS, SimNode, message_class, quat_from_msg, set_stamp, set_vec, stamp_ns, vec
from .torque_node import environment_from_messages, subscribe_step_inputs
from .windows import unpack

TRANSIT = struct.Struct("<dIIf")
"""One transit in a PointCloud2 row: time (float64, s since the epoch), slit (uint32), star id
(uint32, 0 for the sun), magnitude (float32)."""
TRANSIT_FIELDS = [
    PointField(name="time", offset=0, datatype=PointField.FLOAT64, count=1),
    PointField(name="slit", offset=8, datatype=PointField.UINT32, count=1),
    PointField(name="star_id", offset=12, datatype=PointField.UINT32, count=1),
    PointField(name="magnitude", offset=16, datatype=PointField.FLOAT32, count=1),
]


def transit_stamp(time_s: float) -> int:
    """The stamp of a transit event: its time rounded to the nanosecond (0 before the epoch)."""
    return max(0, round(time_s * 1e9))


BASE_PARAMETERS: dict[str, Any] = {"seed": 0, "step_ns": 100_000_000, "exchange": "held",
                                   "integration_step_ns": 100_000_000}
"""Every sensor node's parameters besides its sensor's."""


class SensorNode(SimNode):
    sensor: str = ""
    defaults: dict[str, Any] = {}

    def __init__(self, **kwargs: Any):
        base = {**BASE_PARAMETERS, **self.defaults}
        super().__init__(f"sensor_{self.sensor}", base, **kwargs)
        self.step_ns = int(self.param("step_ns"))
        params = {k: self.param(k) for k in self.defaults}
        self.model = build_sensor(self.sensor, params, int(self.param("seed")), self.step_ns * 1e-9)
        self.noise_std = float(params.get("noise_std", 0.0))
        self.topic = contract.sensor(self.sensor)
        self.pub = self.create_publisher(message_class(contract.SENSOR_TYPES[self.sensor]), self.topic, DATA_QOS)
        self.previous: tuple[float, np.ndarray] | None = None
        if self.param("exchange") == "stages":
            self._windowed()
            return
        self.inputs = subscribe_step_inputs(self, self.model.needs, self.on_input)

    # --- the windowed exchange: sample the converged trajectory (msgs_doc/topics/windows.md) ----
    def _windowed(self) -> None:
        self.h_ns = int(self.param("integration_step_ns"))
        self.trajectories: dict[int, Any] = {}
        self.env_windows: dict[int, Any] = {}
        self.sampled = -1
        self.create_subscription(Float64MultiArray, contract.PLANT_TRAJECTORY, self.on_trajectory, DATA_QOS)
        self.create_subscription(Float64MultiArray, contract.ENV_STAGES, self.on_env_stages, DATA_QOS)

    def on_trajectory(self, msg: Any) -> None:
        w = unpack(msg)
        if w.t0_ns > self.sampled:
            self.trajectories[w.t0_ns] = w
            self.sample_windows()

    def on_env_stages(self, msg: Any) -> None:
        w = unpack(msg)
        if w.t0_ns > self.sampled:
            self.env_windows[w.t0_ns] = w
            self.sample_windows()

    def sample_windows(self) -> None:
        for t0 in sorted(self.trajectories):
            if t0 not in self.env_windows:
                return  # windows are sampled in order
            traj, env = self.trajectories.pop(t0), self.env_windows.pop(t0)
            if self.model.read_steps is not None:  # a mapper: every integration step
                self.publish_transits(traj, env)
                self.sampled = t0
                continue
            rows = range(traj.steps) if traj.steps else range(1)
            for i in rows:
                t_ns = t0 + i * self.h_ns
                if t_ns % self.step_ns:
                    continue
                self.sample(t_ns, traj.rows[i, :4], traj.rows[i, 4:], env_at(env.rows, 2 * i))
            self.sampled = t0

    def _watch_for_the_end(self) -> None:
        """A windowed mapper's last end mark goes out as the run ends: finish once it is acknowledged
        (a participant destroyed earlier can take unacknowledged samples with it)."""
        stepped = self.param("exchange") == "stages" and self.model.read_steps is not None
        if not stepped or self.pub.wait_for_all_acked(Duration(seconds=0)):
            super()._watch_for_the_end()
        elif self.count_publishers(contract.CLOCK):
            self._clock_seen = True

    def publish_transits(self, traj: Any, env: Any) -> None:
        """A mapper in the windowed exchange: one message per transit of the window, stamped at
        its time, then the window's end mark (no rows, stamped at the window's end):
        ``msgs_doc/topics/transits.md``."""
        if traj.steps == 0:
            return  # the final zero-step window: the previous window's end mark was the run's end
        for row in window_transits(self.model.read_steps, traj.t0_ns, self.h_ns, traj.rows, env.rows):
            self.send(self.pub, self.message(transit_stamp(row[0]), SimpleNamespace(transits=(row,))))
        self.send(self.pub, self.message(traj.t0_ns + traj.steps * self.h_ns, SimpleNamespace(transits=())))

    def sample(self, t_ns: int, q: np.ndarray, omega: np.ndarray, env: Any) -> None:
        """One sample of the sensor at ``t_ns`` (on its sample steps): read the model, publish."""
        if (t_ns // self.step_ns) % self.model.every:
            return
        t = t_ns * 1e-9
        reading = self.model.read(t, q, omega, env, self.previous)
        self.previous = (t, q)
        self.send(self.pub, self.message(t_ns, reading))

    def on_input(self, topic: str, msg: Any) -> None:
        self.inputs.add(topic, stamp_ns(msg.header.stamp), msg)
        for t_ns, msgs in self.inputs.complete():
            state = msgs[contract.STATE]
            self.sample(t_ns, quat_from_msg(state.pose.pose.orientation), vec(state.twist.twist.angular),
                        environment_from_messages(msgs))

    def message(self, t_ns: int, reading: Any) -> Any:
        if self.model.kind == "transits":
            msg = PointCloud2()
            msg.header.frame_id = contract.BODY
            msg.height, msg.width = 1, len(reading.transits)
            msg.fields = TRANSIT_FIELDS
            msg.is_bigendian, msg.point_step, msg.is_dense = False, TRANSIT.size, True
            msg.row_step = TRANSIT.size * msg.width
            msg.data = b"".join(TRANSIT.pack(*row) for row in reading.transits)
        elif self.sensor == "gyro":
            msg = Imu()
            msg.header.frame_id = contract.BODY
            msg.orientation_covariance[0] = -1.0  # no orientation (REP 145)
            msg.linear_acceleration_covariance[0] = -1.0  # no acceleration
            set_vec(msg.angular_velocity, published_vector(self.model, reading))
            var = self.noise_std**2
            msg.angular_velocity_covariance = [var, 0.0, 0.0, 0.0, var, 0.0, 0.0, 0.0, var]
        elif self.sensor == "magnetometer":
            msg = MagneticField()
            msg.header.frame_id = contract.BODY
            set_vec(msg.magnetic_field, published_vector(self.model, reading))
            var = self.noise_std**2
            msg.magnetic_field_covariance = [var, 0.0, 0.0, 0.0, var, 0.0, 0.0, 0.0, var]
        else:
            msg = Vector3Stamped()
            msg.header.frame_id = contract.LVLH if self.model.kind == "angles" else contract.BODY
            set_vec(msg.vector, published_vector(self.model, reading))
        set_stamp(msg.header.stamp, t_ns)
        return msg


# --- the sensor nodes, one model each (started by name: nodes/node.py) ------------------------
# Parameters (SI): ``defaults`` plus BASE_PARAMETERS; ``spacecraft-sim graph SCENARIO`` prints a
# scenario's.


class MagnetometerNode(SensorNode):
    """Magnetometer node: B in the body frame with bias and white noise (sensor_msgs/MagneticField)."""

    sensor = "magnetometer"
    defaults = {"rate": 10.0, "noise_std": 0.0, "bias": [0.0, 0.0, 0.0]}


class HorizonNode(SensorNode):
    """Horizon sensor node (three-axis craft): roll and pitch against LVLH (geometry_msgs/Vector3Stamped x, y)."""

    sensor = "horizon"
    defaults = {"rate": 10.0, "noise_std": 0.0, "bias": 0.0}


class SpinnerHorizonNode(SensorNode):
    """Spinner horizon sensor node: roll error (90 deg - nadir angle of the spin axis) and nadir
    angle (Vector3Stamped x, y)."""

    sensor = "spinner_horizon"
    defaults = {"rate": 1.0, "noise_std": 0.0, "bias": 0.0, "mount_angle": math.pi / 2}


class SunSensorNode(SensorNode):
    """Sun sensor node: the sun unit vector in the body (zero in eclipse)."""

    sensor = "sun_sensor"
    defaults = {"rate": 10.0, "noise_std": 0.0}


class SunMapperNode(SensorNode):
    """Sun mapper node (spinner): V-slit transit times of the sun (sensor_msgs/PointCloud2 rows)."""

    sensor = "sun_mapper"
    defaults = {"rate": 10.0, "timing_noise_std": 0.0, "tilt": 0.6108652381980153,
                "half_length": math.radians(60.0)}  # the sensor model's default


class StarMapperNode(SensorNode):
    """Star mapper node (spinner): slit transit times of catalogue stars with ids and magnitudes
    (PointCloud2 rows)."""

    sensor = "star_mapper"
    defaults = {"rate": 10.0, "timing_noise_std": 0.0, "limiting_magnitude": 3.5,
                # the sensor model's defaults (spacecraft_sim/sensors/star_mapper.py)
                "slit_tilts": [0.0, math.radians(30.0)], "half_length": math.radians(5.0),
                "magnitude_noise_std": 0.0, "earth_margin": 0.0}


class GyroNode(SensorNode):
    """Rate gyro node: the body angular rate with bias and white noise (sensor_msgs/Imu angular_velocity)."""

    sensor = "gyro"
    defaults = {"rate": 10.0, "noise_std": 0.0}
