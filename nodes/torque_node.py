"""The shape every torque node shares: wait for a step's stamped inputs, call one model, publish.

A torque node subscribes to ``/plant/state`` and the ``/env/*`` topics its model needs; when it
holds all of them for one stamp it publishes ``/torque/<source>`` (``geometry_msgs/WrenchStamped``,
frame ``body``, N m) with that stamp.  The plant integrates a step only when every torque for that
step has arrived.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry

from . import topics
from .common import DATA_QOS, SimNode, StampedInputs, message_class, quat_from_msg, set_stamp, set_vec, stamp_ns, vec


class TorqueNode(SimNode):
    source: str = ""
    env_inputs: tuple[str, ...] = ()
    defaults: dict[str, Any] = {}

    def __init__(self, **kwargs: Any):
        super().__init__(f"torque_{self.source}", self.defaults, **kwargs)
        self.topic = topics.torque(self.source)
        self.pub = self.create_publisher(WrenchStamped, self.topic, DATA_QOS)
        self.inputs = StampedInputs((topics.STATE, *self.env_inputs))
        self.create_subscription(Odometry, topics.STATE, lambda m: self.on_input(topics.STATE, m), DATA_QOS)
        for topic in self.env_inputs:
            cls = message_class(topics.ENVIRONMENT_TOPICS[topic])
            self.create_subscription(cls, topic, lambda m, t=topic: self.on_input(t, m), DATA_QOS)
        self.published = 0

    def on_input(self, topic: str, msg: Any) -> None:
        self.inputs.add(topic, stamp_ns(msg.header.stamp), msg)
        for t_ns, msgs in self.inputs.complete():
            state = msgs[topics.STATE]
            q = quat_from_msg(state.pose.pose.orientation)
            omega = vec(state.twist.twist.angular)
            torque = self.compute(t_ns, q, omega, msgs)
            out = WrenchStamped()
            set_stamp(out.header.stamp, t_ns)
            out.header.frame_id = "body"
            set_vec(out.wrench.torque, torque)
            self.pub.publish(out)
            self.published += 1

    def compute(self, t_ns: int, q: np.ndarray, omega: np.ndarray, msgs: dict[str, Any]) -> np.ndarray:
        raise NotImplementedError
