"""The topic contract in code: topic names, message types (as ``pkg/msg/Name`` strings), frames,
the environment-field -> topic map, the scenario -> environment-node parameters and the environment's
batch size -- defined once, read by the nodes, the analysis (bag readers), the plain loop and the controller.

ROS-free (no rclpy, no message classes: a type is its name) and light: importing it loads nothing
but the standard library.  ``msgs_doc/`` is the human contract: ``tests/test_contract.py`` checks
that every topic here is documented there with the same type, and that every topic documented there
is here, so the two cannot drift.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Final

# --- frames (header.frame_id / child_frame_id; msgs_doc/README.md "Frames") -------------------
ECI: Final = "eci"
BODY: Final = "body"
LVLH: Final = "lvlh"
ORBIT_FRAME: Final = "orbit"
TETHER_FRAME: Final = "tether"

# --- the rigid-body graph ------------------------------------------------------------------------
CLOCK: Final = "/clock"
CLOCK_TYPE: Final = "rosgraph_msgs/msg/Clock"
STATE: Final = "/plant/state"
STATE_TYPE: Final = "nav_msgs/msg/Odometry"
ORBIT: Final = "/env/orbit"
MAGNETIC_FIELD: Final = "/env/magnetic_field"
SUN_DIRECTION: Final = "/env/sun_direction"
SOLAR_PRESSURE: Final = "/env/solar_pressure"
AIR_VELOCITY: Final = "/env/air_velocity"
DYNAMIC_PRESSURE: Final = "/env/dynamic_pressure"
RECORDER_PROGRESS: Final = "/recorder/progress"
RECORDER_PROGRESS_TYPE: Final = "rosgraph_msgs/msg/Clock"

TORQUE_PREFIX: Final = "/torque/"
TORQUE_TYPE: Final = "geometry_msgs/msg/WrenchStamped"


def torque(source: str) -> str:
    """``/torque/<source>``: one torque source's torque (body, N m)."""
    return f"{TORQUE_PREFIX}{source}"


# Seed 002's magnetic control (msgs_doc/topics/control_dipole.md, actuator_dipole.md)
DIPOLE_COMMAND: Final = "/control/dipole"
DIPOLE_COMMAND_TYPE: Final = "geometry_msgs/msg/Vector3Stamped"
APPLIED_DIPOLE: Final = "/actuator/dipole"
APPLIED_DIPOLE_TYPE: Final = "geometry_msgs/msg/Vector3Stamped"

# --- sensors (msgs_doc/topics/sensors.md) --------------------------------------------------------
SENSOR_PREFIX: Final = "/sensors/"


def sensor(name: str) -> str:
    """``/sensors/<name>``: one sensor's measurements."""
    return f"{SENSOR_PREFIX}{name}"


SENSOR_TYPES: Final[Mapping[str, str]] = {
    "magnetometer": "sensor_msgs/msg/MagneticField",
    "horizon": "geometry_msgs/msg/Vector3Stamped",
    "spinner_horizon": "geometry_msgs/msg/Vector3Stamped",
    "sun_sensor": "geometry_msgs/msg/Vector3Stamped",
    "sun_mapper": "sensor_msgs/msg/PointCloud2",
    "star_mapper": "sensor_msgs/msg/PointCloud2",
    "gyro": "sensor_msgs/msg/Imu",
}
"""The rigid-body graph's sensors: name -> the type of ``/sensors/<name>``."""

MAGNETOMETER: Final = sensor("magnetometer")
GYRO: Final = sensor("gyro")
SPINNER_HORIZON: Final = sensor("spinner_horizon")

# --- the environment (msgs_doc/topics/env_*.md) --------------------------------------------------
ENVIRONMENT_TOPICS: Final[Mapping[str, str]] = {
    ORBIT: "nav_msgs/msg/Odometry",
    MAGNETIC_FIELD: "sensor_msgs/msg/MagneticField",
    SUN_DIRECTION: "geometry_msgs/msg/Vector3Stamped",
    SOLAR_PRESSURE: "sensor_msgs/msg/FluidPressure",
    AIR_VELOCITY: "geometry_msgs/msg/Vector3Stamped",
    DYNAMIC_PRESSURE: "sensor_msgs/msg/FluidPressure",
}
"""The six ``/env/*`` topics the environment node publishes each step, and their types."""

FIELD_TOPIC: Final[Mapping[str, str]] = {
    "r": ORBIT,
    "v": ORBIT,
    "b_eci": MAGNETIC_FIELD,
    "sun_direction": SUN_DIRECTION,
    "solar_pressure": SOLAR_PRESSURE,
    "air_velocity": AIR_VELOCITY,
    "dynamic_pressure": DYNAMIC_PRESSURE,
}
"""Environment field (:class:`spacecraft_sim.environment.EnvironmentSample`, a model's ``needs``)
-> the topic that carries it."""

ENV_BATCH: Final = 1000
"""Exchange steps per environment batch (the environment node and the plain loop share it, so both
sample the environment at the same times in the same batches)."""

TYPES: Final[Mapping[str, str]] = {CLOCK: CLOCK_TYPE, STATE: STATE_TYPE, **ENVIRONMENT_TOPICS}
"""The lock-stepped topics every rigid-body run has (besides ``/torque/<source>``)."""

# --- the windowed exchange (plant.exchange: stages; msgs_doc/topics/windows.md) ------------------
PLANT_STAGES: Final = "/plant/stages"
PLANT_TRAJECTORY: Final = "/plant/trajectory"
ENV_STAGES: Final = "/env/stages"
WINDOW_TYPE: Final = "std_msgs/msg/Float64MultiArray"


def torque_stages(source: str) -> str:
    """``/torque/<source>/stages``: a torque source's answers to ``/plant/stages``."""
    return f"{TORQUE_PREFIX}{source}/stages"


# --- the attitude estimator (issue 12; msgs_doc/topics/estimator.md) -----------------------------
ESTIMATE: Final = "/estimator/attitude"
ESTIMATE_TYPE: Final = "nav_msgs/msg/Odometry"

# --- seed 001's tether graph (kind: tether; msgs_doc/topics/tether.md) ---------------------------
TETHER_STATE: Final = "/tether/state"
TETHER_STATE_TYPE: Final = "sensor_msgs/msg/JointState"
TENSION_COMMAND: Final = "/control/tension"
TENSION_COMMAND_TYPE: Final = "geometry_msgs/msg/WrenchStamped"

# --- seed 002's Agena graph (kind: agena; msgs_doc/topics/agena.md) ------------------------------
ORBIT_ATTITUDE: Final = "/plant/orbit_attitude"
ORBIT_ATTITUDE_TYPE: Final = "nav_msgs/msg/Odometry"
GIMBALS: Final = "/plant/gimbals"
GIMBALS_TYPE: Final = "sensor_msgs/msg/JointState"
WALL_CLOCK: Final = "/plant/wall_clock"
WALL_CLOCK_TYPE: Final = "sensor_msgs/msg/TimeReference"
GIMBAL_TORQUE_COMMAND: Final = "/control/gimbal_torque"
GIMBAL_TORQUE_COMMAND_TYPE: Final = "sensor_msgs/msg/JointState"
AGENA_SENSOR_TYPES: Final[Mapping[str, str]] = {
    "horizon": "geometry_msgs/msg/Vector3Stamped",
    "gimbals": "sensor_msgs/msg/JointState",
    "sun_yaw": "geometry_msgs/msg/Vector3Stamped",
}
"""The Agena graph's sensors: name -> the type of ``/sensors/<name>``."""

# --- everything, for the documentation check ----------------------------------------------------
TORQUE_TOPIC: Final = torque("<source>")
TORQUE_STAGES_TOPIC: Final = torque_stages("<source>")
SENSOR_TOPIC: Final = sensor("<name>")
"""The sensors' family as msgs_doc names it (each sensor's topic and type: :data:`SENSOR_TYPES`)."""

ALL_TOPICS: Final[Mapping[str, str]] = {
    **TYPES,
    RECORDER_PROGRESS: RECORDER_PROGRESS_TYPE,
    TORQUE_TOPIC: TORQUE_TYPE,
    DIPOLE_COMMAND: DIPOLE_COMMAND_TYPE,
    APPLIED_DIPOLE: APPLIED_DIPOLE_TYPE,
    **{sensor(n): t for n, t in SENSOR_TYPES.items()},
    **{sensor(n): t for n, t in AGENA_SENSOR_TYPES.items()},
    PLANT_STAGES: WINDOW_TYPE,
    PLANT_TRAJECTORY: WINDOW_TYPE,
    ENV_STAGES: WINDOW_TYPE,
    TORQUE_STAGES_TOPIC: WINDOW_TYPE,
    ESTIMATE: ESTIMATE_TYPE,
    TETHER_STATE: TETHER_STATE_TYPE,
    TENSION_COMMAND: TENSION_COMMAND_TYPE,
    ORBIT_ATTITUDE: ORBIT_ATTITUDE_TYPE,
    GIMBALS: GIMBALS_TYPE,
    WALL_CLOCK: WALL_CLOCK_TYPE,
    GIMBAL_TORQUE_COMMAND: GIMBAL_TORQUE_COMMAND_TYPE,
}
"""Every topic of every graph -> its type (``<source>``: one topic per torque source)."""


# --- the scenario -> the environment node's parameters -----------------------------------------
def environment_parameters(scenario: Any) -> dict[str, Any]:
    """The environment of a loaded scenario as the environment node's ROS parameters (SI; the
    epoch as ISO 8601 text, ``solar_pressure_override`` -1 for none), which
    :meth:`spacecraft_sim.environment.EnvironmentConfig.from_parameters` builds the environment of."""
    el = scenario.orbit.elements()
    env = scenario.environment
    return {
        "epoch": scenario.epoch,
        "semi_major_axis": float(el.a),
        "eccentricity": float(el.e),
        "inclination": float(el.i),
        "raan": float(el.raan),
        "argument_of_perigee": float(el.argp),
        "true_anomaly": float(el.nu0),
        "gravitational_parameter": float(scenario.orbit.gravitational_parameter),
        "magnetic_field": str(env.magnetic_field),
        "shadow": str(env.shadow),
        "atmosphere": str(env.atmosphere),
        "corotating_atmosphere": bool(env.corotating_atmosphere),
        "solar_constant": float(env.solar_constant),
        "solar_pressure_override": -1.0 if env.solar_pressure is None else float(env.solar_pressure),
    }
