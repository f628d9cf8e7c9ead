"""The Agena graph's sensor nodes (seed 002, ``kind: agena``): horizon-sensor roll and pitch, CMG
gimbal pick-offs and the optional sun-sensor yaw, each at its ``interval`` with white Gaussian
noise of ``noise_std`` (scenario ``sensors``; :class:`spacecraft_sim.agena.simulate.AgenaSensors`,
the noise drawn from a generator seeded by ``(seed, sensor, k)``).

* ``sensor_horizon``: ``/sensors/horizon`` (``geometry_msgs/Vector3Stamped``, frame ``orbit``):
  ``x`` roll, ``y`` pitch (rad), ``z`` 0; input ``/plant/orbit_attitude``.
* ``sensor_gimbals``: ``/sensors/gimbals`` (``sensor_msgs/JointState``): ``position`` the gimbal
  angles (rad), ``cmg1`` .. ``cmgN``; input ``/plant/gimbals``.
* ``sensor_sun_yaw``: ``/sensors/sun_yaw`` (``geometry_msgs/Vector3Stamped``): ``z`` yaw (rad);
  input ``/plant/orbit_attitude``.

Each publishes at its sample steps (``k`` a multiple of ``interval / step``) stamped ``t_k``.
Parameters: ``scenario_text`` (the runner passes it) or ``scenario`` (a path).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState

from spacecraft_sim import contract
from spacecraft_sim.agena.simulate import AgenaSensors

from .common import DATA_QOS, SimNode, quat_from_msg, set_stamp, set_vec, stamp_ns
from .torque_agena import scenario_of

DEFAULTS: dict[str, Any] = {"scenario": "", "scenario_text": ""}


class AgenaSensorNode(SimNode):
    sensor = ""

    def __init__(self, **kwargs: Any):
        super().__init__(f"sensor_{self.sensor}", DEFAULTS, **kwargs)
        s = scenario_of(self)
        self.model = AgenaSensors(s)
        self.step_ns = s.step_ns
        self.n_cmg = len(s.craft.cmgs)
        self.done = -1
        msg_type = JointState if self.sensor == "gimbals" else Vector3Stamped
        self.pub = self.create_publisher(msg_type, contract.sensor(self.sensor), DATA_QOS)
        if self.sensor == "gimbals":
            self.create_subscription(JointState, contract.GIMBALS, self.on_gimbals, DATA_QOS)
        else:
            self.create_subscription(Odometry, contract.ORBIT_ATTITUDE, self.on_attitude, DATA_QOS)

    def _state(self, q: np.ndarray | None = None, sigma: np.ndarray | None = None) -> np.ndarray:
        x = np.zeros(7 + self.n_cmg)
        x[0] = 1.0
        if q is not None:
            x[0:4] = q
        if sigma is not None:
            x[7:] = sigma
        return x

    def _due(self, t_ns: int) -> int | None:
        k = t_ns // self.step_ns
        if t_ns <= self.done or not self.model.due(self.sensor, k):
            return None
        self.done = t_ns
        return k

    def on_attitude(self, msg: Odometry) -> None:
        t_ns = stamp_ns(msg.header.stamp)
        k = self._due(t_ns)
        if k is None:
            return
        y = self.model.measure(self.sensor, k, self._state(q=quat_from_msg(msg.pose.pose.orientation)))
        out = Vector3Stamped()
        set_stamp(out.header.stamp, t_ns)
        out.header.frame_id = contract.ORBIT_FRAME
        set_vec(out.vector, (y[0], y[1], 0.0) if self.sensor == "horizon" else (0.0, 0.0, y[0]))
        self.send(self.pub, out)

    def on_gimbals(self, msg: JointState) -> None:
        t_ns = stamp_ns(msg.header.stamp)
        k = self._due(t_ns)
        if k is None:
            return
        y = self.model.measure("gimbals", k, self._state(sigma=np.array(msg.position, dtype=float)))
        out = JointState()
        set_stamp(out.header.stamp, t_ns)
        out.header.frame_id = contract.BODY
        out.name = list(msg.name)
        out.position = [float(v) for v in y]
        self.send(self.pub, out)


class HorizonNode(AgenaSensorNode):
    """Agena sensor node ``sensor_horizon`` (seed 002, ``kind: agena``): roll and pitch against the orbit frame."""

    sensor = "horizon"


class GimbalsNode(AgenaSensorNode):
    """Agena sensor node ``sensor_gimbals`` (seed 002, ``kind: agena``): the gimbal pick-offs."""

    sensor = "gimbals"


class SunYawNode(AgenaSensorNode):
    """Agena sensor node ``sensor_sun_yaw`` (seed 002, ``kind: agena``): yaw from the sun sensor."""

    sensor = "sun_yaw"
