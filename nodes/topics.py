"""Topic names and types: the contract written down in msgs_doc/ (keep both in step)."""

CLOCK = "/clock"
STATE = "/plant/state"
ORBIT = "/env/orbit"
MAGNETIC_FIELD = "/env/magnetic_field"
SUN_DIRECTION = "/env/sun_direction"
SOLAR_PRESSURE = "/env/solar_pressure"
AIR_VELOCITY = "/env/air_velocity"
DYNAMIC_PRESSURE = "/env/dynamic_pressure"
RECORDER_PROGRESS = "/recorder/progress"
DIPOLE_COMMAND = "/control/dipole"
DIPOLE_COMMAND_TYPE = "geometry_msgs/msg/Vector3Stamped"
APPLIED_DIPOLE = "/actuator/dipole"
APPLIED_DIPOLE_TYPE = "geometry_msgs/msg/Vector3Stamped"


def torque(source: str) -> str:
    return f"/torque/{source}"


# The windowed exchange (plant.exchange: stages; msgs_doc/topics/windows.md)
PLANT_STAGES = "/plant/stages"
PLANT_TRAJECTORY = "/plant/trajectory"
ENV_STAGES = "/env/stages"
WINDOW_TYPE = "std_msgs/msg/Float64MultiArray"


def torque_stages(source: str) -> str:
    return f"/torque/{source}/stages"


ENVIRONMENT_TOPICS = {
    ORBIT: "nav_msgs/msg/Odometry",
    MAGNETIC_FIELD: "sensor_msgs/msg/MagneticField",
    SUN_DIRECTION: "geometry_msgs/msg/Vector3Stamped",
    SOLAR_PRESSURE: "sensor_msgs/msg/FluidPressure",
    AIR_VELOCITY: "geometry_msgs/msg/Vector3Stamped",
    DYNAMIC_PRESSURE: "sensor_msgs/msg/FluidPressure",
}
TYPES = {
    CLOCK: "rosgraph_msgs/msg/Clock",
    STATE: "nav_msgs/msg/Odometry",
    **ENVIRONMENT_TOPICS,
}
TORQUE_TYPE = "geometry_msgs/msg/WrenchStamped"

# The attitude estimator on the mappers' transits (issue 12; msgs_doc/topics/estimator.md)
ESTIMATE = "/estimator/attitude"
ESTIMATE_TYPE = "nav_msgs/msg/Odometry"

# Seed 001's tether graph (kind: tether; msgs_doc/topics/tether.md)
TETHER_STATE = "/tether/state"
TETHER_STATE_TYPE = "sensor_msgs/msg/JointState"
TENSION_COMMAND = "/control/tension"
TENSION_COMMAND_TYPE = "geometry_msgs/msg/WrenchStamped"

# Seed 002's Agena graph (kind: agena; msgs_doc/topics/agena.md)
ORBIT_ATTITUDE = "/plant/orbit_attitude"
ORBIT_ATTITUDE_TYPE = "nav_msgs/msg/Odometry"
GIMBALS = "/plant/gimbals"
GIMBALS_TYPE = "sensor_msgs/msg/JointState"
WALL_CLOCK = "/plant/wall_clock"
WALL_CLOCK_TYPE = "sensor_msgs/msg/TimeReference"
GIMBAL_TORQUE_COMMAND = "/control/gimbal_torque"
GIMBAL_TORQUE_COMMAND_TYPE = "sensor_msgs/msg/JointState"
AGENA_SENSOR_TYPES = {
    "horizon": "geometry_msgs/msg/Vector3Stamped",
    "gimbals": "sensor_msgs/msg/JointState",
    "sun_yaw": "geometry_msgs/msg/Vector3Stamped",
}
