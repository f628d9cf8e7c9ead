"""The recorder's acknowledgement gates the plant on the slowest lock-stepped topic, so a
publisher that matched the recorder late cannot have its keep-last history overflow."""

from __future__ import annotations

import os

import pytest


@pytest.mark.ros
def test_ack_is_the_stamp_every_lock_stepped_topic_has_reached(tmp_path, monkeypatch):
    import rclpy
    from geometry_msgs.msg import WrenchStamped
    from rclpy.context import Context
    from rclpy.serialization import serialize_message
    from rclpy.signals import SignalHandlerOptions
    from rosgraph_msgs.msg import Clock
    from spacecraft_sim_nodes import domain
    from spacecraft_sim_nodes.common import overrides, set_stamp, stamp_ns
    from spacecraft_sim_nodes.recorder import RecorderNode

    lease = domain.acquire()
    monkeypatch.setitem(os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    context = Context()
    rclpy.init(args=[], context=context, domain_id=lease.domain_id, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = RecorderNode(context=context, parameter_overrides=overrides({
            "bag": str(tmp_path / "bag"),
            "end_ns": 300,
            "topics": [
                "/clock:rosgraph_msgs/msg/Clock:300:step",
                "/torque/solar_pressure:geometry_msgs/msg/WrenchStamped:300:step",
                "/sensor/slow:geometry_msgs/msg/WrenchStamped:200",  # a sensor: does not gate
            ],
        }))
        acks = []
        monkeypatch.setattr(node.progress_pub, "publish", lambda m: acks.append(stamp_ns(m.clock)))

        def clock(t):
            m = Clock()
            set_stamp(m.clock, t)
            return serialize_message(m)

        def torque(t):
            m = WrenchStamped()
            set_stamp(m.header.stamp, t)
            return serialize_message(m)

        for t in (0, 100, 200):  # /clock runs ahead; the late torque publisher has sent nothing yet
            node.on_message("/clock", clock(t))
        assert acks == []
        node.on_message("/torque/solar_pressure", torque(0))
        assert acks == [0]
        node.on_message("/torque/solar_pressure", torque(100))
        node.on_message("/sensor/slow", torque(0))
        assert acks == [0, 100]
        node.on_message("/torque/solar_pressure", torque(200))
        node.on_message("/clock", clock(300))
        node.on_message("/torque/solar_pressure", torque(300))
        assert acks == [0, 100, 200, 300]
        assert not node.finished  # the sensor has not reached its last stamp
        node.on_message("/sensor/slow", torque(200))
        assert node.finished
        node.close()
        node.destroy_node()
    finally:
        context.try_shutdown()
        lease.release()
