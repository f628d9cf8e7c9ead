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
        node.ack_every = 1  # acknowledge every step (the grouping: the test below)
        acks = []
        on_disk = []  # at each acknowledgement: were all messages written so far out of the open chunk?
        monkeypatch.setattr(node.progress_pub, "publish", lambda m: (
            acks.append(stamp_ns(m.clock)),
            on_disk.append(node.writer.flushed_message_count == sum(node.counts.values()))))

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
        assert all(on_disk)
        assert not node.finished  # the sensor has not reached its last stamp
        node.on_message("/sensor/slow", torque(200))
        assert node.finished
        node.close()
        node.destroy_node()
    finally:
        context.try_shutdown()
        lease.release()


@pytest.mark.ros
def test_acks_come_every_half_window_and_at_the_end_each_after_a_flush(tmp_path, monkeypatch):
    """The recorder flushes its open chunk and acknowledges every RECORDER_WINDOW // 2 steps (the
    plant, at most RECORDER_WINDOW steps ahead, never waits for it) and at the last step."""
    import rclpy
    from rclpy.context import Context
    from rclpy.serialization import serialize_message
    from rclpy.signals import SignalHandlerOptions
    from rosgraph_msgs.msg import Clock

    from spacecraft_sim_nodes import domain
    from spacecraft_sim_nodes.common import RECORDER_WINDOW, overrides, set_stamp, stamp_ns
    from spacecraft_sim_nodes.recorder import RecorderNode

    lease = domain.acquire()
    context = Context()
    rclpy.init(args=[], context=context, domain_id=lease.domain_id, signal_handler_options=SignalHandlerOptions.NO)
    try:
        n = 60
        node = RecorderNode(context=context, parameter_overrides=overrides({
            "bag": str(tmp_path / "bag"), "end_ns": (n - 1) * 100,
            "topics": [f"/clock:rosgraph_msgs/msg/Clock:{(n - 1) * 100}:step"],
        }))
        acks, on_disk = [], []
        monkeypatch.setattr(node.progress_pub, "publish", lambda m: (
            acks.append(stamp_ns(m.clock)),
            on_disk.append(node.writer.flushed_message_count == sum(node.counts.values()))))
        for k in range(n):
            m = Clock()
            set_stamp(m.clock, 100 * k)
            node.on_message("/clock", serialize_message(m))
        every = RECORDER_WINDOW // 2
        assert acks == [100 * (k - 1) for k in range(every, n + 1, every)] + [100 * (n - 1)]
        assert all(on_disk) and node.finished
        node.close()
        node.destroy_node()
    finally:
        context.try_shutdown()
        lease.release()
