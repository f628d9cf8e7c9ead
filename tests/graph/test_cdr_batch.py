"""Messages serialized in bulk (nodes/cdr_batch.py) are rclpy's own serialization, byte for byte once
rclpy's uninitialised alignment padding is zeroed, and decode to the values written."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.mark.parametrize("kind", ["odometry", "wrench", "vector", "field", "pressure"])
def test_bulk_bytes_are_rclpy_bytes(kind):
    from geometry_msgs.msg import Vector3Stamped, WrenchStamped
    from nav_msgs.msg import Odometry
    from rclpy.serialization import deserialize_message, serialize_message
    from sensor_msgs.msg import FluidPressure, MagneticField

    from spacecraft_sim_nodes.cdr_batch import CdrTemplate, _canonical, vector_fields

    cls, fixed, fields = {
        "odometry": (Odometry, {"header.frame_id": "eci", "child_frame_id": "body"},
                     [*vector_fields("pose.pose.position"), "pose.pose.orientation.w",
                      *vector_fields("pose.pose.orientation"), *vector_fields("twist.twist.angular"),
                      *vector_fields("twist.twist.linear")]),
        "wrench": (WrenchStamped, {"header.frame_id": "body"}, list(vector_fields("wrench.torque"))),
        "vector": (Vector3Stamped, {"header.frame_id": "eci"}, list(vector_fields("vector"))),
        "field": (MagneticField, {"header.frame_id": "eci"}, list(vector_fields("magnetic_field"))),
        "pressure": (FluidPressure, {"header.frame_id": "eci"}, ["fluid_pressure"]),
    }[kind]
    template = CdrTemplate(cls, fixed, fields)
    rng = np.random.default_rng(1)
    n = 50
    stamps = rng.integers(0, 2**31 - 1, n) * 1_000_000_000 + rng.integers(0, 999_999_999, n)
    values = {f: rng.standard_normal(n) * 10.0 ** rng.integers(-300, 300, n) for f in fields}
    rows = template.many(stamps, values)
    for i in range(n):
        msg = cls()
        for path, value in fixed.items():
            obj = msg
            *parents, leaf = path.split(".")
            for p in parents:
                obj = getattr(obj, p)
            setattr(obj, leaf, value)
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(int(stamps[i]), 1_000_000_000)
        for path in fields:
            obj = msg
            *parents, leaf = path.split(".")
            for p in parents:
                obj = getattr(obj, p)
            setattr(obj, leaf, float(values[path][i]))
        ours = rows[i].tobytes()
        assert ours == _canonical(bytes(serialize_message(msg)), template_type(cls)), (kind, i)
        back = deserialize_message(ours, cls)
        for path in fields:
            obj = back
            for p in path.split("."):
                obj = getattr(obj, p)
            assert obj == float(values[path][i])
        assert (back.header.stamp.sec, back.header.stamp.nanosec) == divmod(int(stamps[i]), 1_000_000_000)


def template_type(cls):
    return f"{cls.__module__.split('.')[0]}/msg/{cls.__name__}"
