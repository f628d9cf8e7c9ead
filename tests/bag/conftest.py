"""Shared helpers for the bag tests: ROS messages (tests may use rclpy; the package may not)."""

from __future__ import annotations

import math

import numpy as np
import pytest


def sample_messages(n: int = 20) -> list[tuple[str, str, object, int]]:
    """(topic, type_name, rclpy message, log_time_ns) of several types, interleaved in time."""
    from builtin_interfaces.msg import Time
    from geometry_msgs.msg import QuaternionStamped, Vector3Stamped, WrenchStamped
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, MagneticField
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension, String

    out = []
    t0 = 1_700_000_000_000_000_000
    for i in range(n):
        t = t0 + i * 10_000_000
        stamp = Time(sec=t // 10**9, nanosec=t % 10**9)
        out.append(("/clock", "rosgraph_msgs/msg/Clock", Clock(clock=stamp), t))
        w = WrenchStamped()
        w.header.stamp, w.header.frame_id = stamp, "body"
        w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z = 1e-6 * i, -2.5e-7, math.pi * i
        out.append(("/torque/gravity_gradient", "geometry_msgs/msg/WrenchStamped", w, t + 1))
        q = QuaternionStamped()
        q.header.stamp, q.header.frame_id = stamp, "eci"
        q.quaternion.w, q.quaternion.x = math.cos(0.01 * i), math.sin(0.01 * i)
        out.append(("/attitude", "geometry_msgs/msg/QuaternionStamped", q, t + 2))
        if i % 2 == 0:
            o = Odometry()
            o.header.stamp, o.header.frame_id, o.child_frame_id = stamp, "eci", "body"
            o.pose.pose.position.x = 7e6 + i
            o.pose.covariance = [float(k) for k in range(36)]
            o.twist.twist.angular.y = 0.1 * i
            out.append(("/odom", "nav_msgs/msg/Odometry", o, t + 3))
        m = MagneticField()
        m.header.stamp = stamp
        m.magnetic_field.x, m.magnetic_field.z = 2.1e-5, -3.3e-5 * i
        m.magnetic_field_covariance = [1e-12] * 9
        out.append(("/sensors/magnetometer", "sensor_msgs/msg/MagneticField", m, t + 4))
        imu = Imu()
        imu.header.stamp = stamp
        imu.angular_velocity.y = 2 * math.pi * 0.5
        imu.orientation_covariance[0] = -1.0
        out.append(("/sensors/imu", "sensor_msgs/msg/Imu", imu, t + 5))
        v = Vector3Stamped()
        v.header.stamp, v.vector.x = stamp, float(i)
        out.append(("/control/dipole", "geometry_msgs/msg/Vector3Stamped", v, t + 6))
        a = Float64MultiArray()
        a.layout.dim = [MultiArrayDimension(label="state", size=3, stride=3)]
        a.data = [float(i), 2.0 * i, -1.0]
        out.append(("/state", "std_msgs/msg/Float64MultiArray", a, t + 7))
        if i % 5 == 0:
            out.append(("/log", "std_msgs/msg/String", String(data=f"step {i}: ünïcode ✓"), t + 8))
    return out


def rosbags_rihs01(type_name: str) -> str:
    """The RIHS01 hash as rosbags computes it (sha256 of its own type-description JSON) from its
    built-in Jazzy type definitions: an outside oracle, reading neither our code nor the .json files."""
    from rosbags.typesys import Stores, get_typestore

    pkg, *_, name = type_name.split("/")
    return get_typestore(Stores.ROS2_JAZZY).hash_rihs01(f"{pkg}/msg/{name}")


def assert_same(ros_msg: object, other: object, path: str = "msg") -> None:
    """Field-by-field equality of an rclpy message and a rosbags-decoded one."""
    for name in ros_msg.get_fields_and_field_types():  # type: ignore[attr-defined]
        a = getattr(ros_msg, name)
        b = getattr(other, name)
        where = f"{path}.{name}"
        if hasattr(a, "get_fields_and_field_types"):
            assert_same(a, b, where)
        elif isinstance(a, (list, tuple)) and a and hasattr(a[0], "get_fields_and_field_types"):
            assert len(a) == len(b), where
            for k, (x, y) in enumerate(zip(a, b, strict=True)):
                assert_same(x, y, f"{where}[{k}]")
        elif isinstance(a, (str, int, float, bool)):
            assert a == b, where
        else:
            np.testing.assert_array_equal(np.asarray(a), np.asarray(b), err_msg=where)


@pytest.fixture
def messages() -> list[tuple[str, str, object, int]]:
    return sample_messages()
