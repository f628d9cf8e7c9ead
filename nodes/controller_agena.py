"""Compensation controller node of the Agena graph (seed 002, ``kind: agena``; node name ``controller``).

For every step ``t_k``, in order, once it holds ``/plant/orbit_attitude`` and ``/plant/gimbals``
stamped ``t_k`` and every sensor sample due at ``t_k`` (``/sensors/horizon``, ``/sensors/gimbals``,
``/sensors/sun_yaw``), it publishes ``/control/gimbal_torque`` (``sensor_msgs/JointState``,
``effort`` the torque-generator commands of Eq. (13), N m) and ``/control/dipole``
(``geometry_msgs/Vector3Stamped``, body, A m^2: zero, then from the end of the data orbit the
compensating moment of Eqs. (23)-(24)), both stamped ``t_k``
(:class:`spacecraft_sim.agena.compensation.CompensationController`, the plain loop's object).
A user's controller replaces this node by the same rule (``spacecraft-sim run SCENARIO
--controller external``; ``msgs_doc/topics/agena.md``).

Parameters: ``scenario_text`` (the runner passes it) or ``scenario`` (a path).
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np
from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState

from spacecraft_sim import contract
from spacecraft_sim.agena.compensation import CompensationController
from spacecraft_sim.agena.simulate import AgenaSensors

from .common import DATA_QOS, SimNode, quat_from_msg, set_stamp, set_vec, stamp_ns, vec
from .main import run_node
from .plant_agena import cmg_names
from .torque_agena import scenario_of

DEFAULTS: dict[str, Any] = {"scenario": "", "scenario_text": ""}


class AgenaControllerNode(SimNode):
    def __init__(self, **kwargs: Any):
        super().__init__("controller", DEFAULTS, **kwargs)
        s = scenario_of(self)
        if s.controller.type == "external":  # a hand-started replacement runs ours
            s = s.with_overrides(controller={**s.raw["controller"], "type": "compensation"})
        self.ctl = CompensationController(s)
        self.sensors = AgenaSensors(s)
        self.step_ns = s.step_ns
        self.names = cmg_names(len(s.craft.cmgs))
        self.dipole_pub = self.create_publisher(Vector3Stamped, contract.DIPOLE_COMMAND, DATA_QOS)
        self.torque_pub = self.create_publisher(JointState, contract.GIMBAL_TORQUE_COMMAND, DATA_QOS)
        self.attitude: dict[int, Odometry] = {}
        self.gimbals: dict[int, JointState] = {}
        self.samples: dict[str, dict[int, np.ndarray]] = {name: {} for name in self.sensors.every}
        self.next_ns = 0
        self.create_subscription(Odometry, contract.ORBIT_ATTITUDE, self.on_attitude, DATA_QOS)
        self.create_subscription(JointState, contract.GIMBALS, self.on_gimbals, DATA_QOS)
        for name in self.sensors.every:
            cls = JointState if name == "gimbals" else Vector3Stamped
            self.create_subscription(cls, contract.sensor(name), lambda m, n=name: self.on_sample(n, m), DATA_QOS)

    def on_attitude(self, msg: Odometry) -> None:
        t = stamp_ns(msg.header.stamp)
        if t >= self.next_ns:
            self.attitude[t] = msg
            self.advance()

    def on_gimbals(self, msg: JointState) -> None:
        t = stamp_ns(msg.header.stamp)
        if t >= self.next_ns:
            self.gimbals[t] = msg
            self.advance()

    def on_sample(self, name: str, msg: Any) -> None:
        t = stamp_ns(msg.header.stamp)
        if t < self.next_ns:
            return
        if name == "gimbals":
            y = np.array(msg.position, dtype=float)
        elif name == "horizon":
            y = vec(msg.vector)[0:2]
        else:
            y = vec(msg.vector)[2:3]
        self.samples[name][t] = y
        self.advance()

    def advance(self) -> None:
        while True:
            t = self.next_ns
            k = t // self.step_ns
            if t not in self.attitude or t not in self.gimbals:
                return
            due = [n for n in self.sensors.every if self.sensors.due(n, k)]
            if any(t not in self.samples[n] for n in due):
                return
            att, gim = self.attitude.pop(t), self.gimbals.pop(t)
            x = np.concatenate([quat_from_msg(att.pose.pose.orientation), vec(att.twist.twist.angular),
                                np.array(gim.position, dtype=float)])
            self.ctl.observe_state(k, x)
            for n in due:
                self.ctl.observe(n, k, self.samples[n].pop(t))
            try:
                dipole, tau = self.ctl.command(k)
            except (RuntimeError, ValueError, np.linalg.LinAlgError) as exc:
                self.fail(f"the compensation failed at t = {t * 1e-9:.3f} s: {exc}")
                return
            if self.ctl.estimate is not None and k == self.ctl.k_end:
                est = self.ctl.estimate
                parts = [f"{n} {'not observable' if v is None else f'{v:.4g}'}"
                         for n, v in zip(est.names, est.values, strict=True)]
                self.get_logger().info(f"identified at t = {t * 1e-9:.0f} s in {self.ctl.identification_wall:.1f} s: "
                                       + ", ".join(parts) + "; compensating moment (A m^2) "
                                       + ", ".join(f"{v:.3f}" for v in self.ctl.moment)
                                       + (f" over a {self.ctl.ramp:.0f} s ramp" if self.ctl.ramp > 0 else ""))
            cmd = JointState()
            set_stamp(cmd.header.stamp, t)
            cmd.header.frame_id = contract.BODY
            cmd.name = self.names
            cmd.effort = [float(v) for v in tau]
            self.send(self.torque_pub, cmd)
            out = Vector3Stamped()
            set_stamp(out.header.stamp, t)
            out.header.frame_id = contract.BODY
            set_vec(out.vector, dipole)
            self.send(self.dipole_pub, out)
            self.next_ns = t + self.step_ns


def main(args: list[str] | None = None) -> int:
    return run_node(AgenaControllerNode, args)


if __name__ == "__main__":
    sys.exit(main())
