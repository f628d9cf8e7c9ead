"""Agena plant node (seed 002, ``kind: agena``): the rigid body with its CMGs; owns ``/clock``.

One state, one integrator: :class:`spacecraft_sim.agena.simulate.AgenaStepper` (the library's
:class:`~spacecraft_sim.agena.plant.AgenaPlant`, gravity gradient inside at every RK4 stage).
Lock-step: at step k the plant publishes ``/clock``, ``/plant/state`` (eci), ``/plant/orbit_attitude``
(the body relative to the orbit frame: what the torques, the sensors and the controller read),
``/plant/gimbals`` and ``/plant/wall_clock``, all stamped ``t_k``; it waits for every
``/torque/<source>`` and ``/control/gimbal_torque`` stamped ``t_k``, steps to ``t_k+1`` and publishes
again (``msgs_doc/topics/agena.md``).  An input missing for ``input_timeout`` wall seconds stops
the run naming the silent node; at most ``RECORDER_WINDOW`` steps run ahead of the recorder.

Parameters: ``scenario_text`` (the scenario, as the runner passes it), the waits below.
"""

from __future__ import annotations

import sys
import time
from typing import Any

import numpy as np
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState, TimeReference

from spacecraft_sim import contract
from spacecraft_sim.agena.simulate import AgenaStepper
from spacecraft_sim.scenario import loads

from .common import DATA_QOS, PlantBase, set_quat, set_stamp, set_vec, stamp_ns, vec
from .main import run_node

DEFAULTS: dict[str, Any] = {
    "scenario_text": "",
    "input_timeout": 120.0,
    "startup_timeout": 30.0,
    "min_clock_subscribers": 0,
    "min_attitude_subscribers": 0,
    "min_gimbal_subscribers": 0,
    "wait_for_controller": True,  # False (an external controller): start without its publisher
    "wait_for_recorder": False,
}


def cmg_names(n: int) -> list[str]:
    """Joint names of ``/plant/gimbals`` and ``/control/gimbal_torque``: ``cmg1`` .. ``cmgN`` (Table order)."""
    return [f"cmg{i + 1}" for i in range(n)]


class AgenaPlantNode(PlantBase):
    def __init__(self, **kwargs: Any):
        super().__init__(DEFAULTS, **kwargs)
        p = self.param
        scenario = loads(p("scenario_text"))
        self.plant = AgenaStepper(scenario)
        self.names = cmg_names(self.plant.plant.n_cmg)
        self.step_ns, self.end_ns = scenario.step_ns, scenario.end_ns
        self.sources = self.plant.sources
        self.min_clock_subs = int(p("min_clock_subscribers"))
        self.min_attitude_subs = int(p("min_attitude_subscribers"))
        self.min_gimbal_subs = int(p("min_gimbal_subscribers"))
        self.wait_for_controller = bool(p("wait_for_controller"))
        self.state_pub = self.create_publisher(Odometry, contract.STATE, DATA_QOS)
        self.attitude_pub = self.create_publisher(Odometry, contract.ORBIT_ATTITUDE, DATA_QOS)
        self.gimbal_pub = self.create_publisher(JointState, contract.GIMBALS, DATA_QOS)
        self.wall_pub = self.create_publisher(TimeReference, contract.WALL_CLOCK, DATA_QOS)
        self.torques: dict[int, dict[str, np.ndarray]] = {}
        self.torque_subs = {
            s: self.create_subscription(WrenchStamped, contract.torque(s), lambda m, s=s: self.on_torque(s, m),
                                        DATA_QOS)
            for s in self.sources
        }
        self.commands: dict[int, np.ndarray] = {}
        self.command_sub = self.create_subscription(JointState, contract.GIMBAL_TORQUE_COMMAND, self.on_command,
                                                    DATA_QOS)

    def physics(self) -> dict[str, Any]:
        return {}  # the rigid-body summary (spin axis, rpm) does not apply; agena-report reads the bag

    def waiting_for(self) -> list[str]:
        missing = [*self.fewer_subscribers(self.clock_pub, self.min_clock_subs, contract.CLOCK),
                   *self.fewer_subscribers(self.attitude_pub, self.min_attitude_subs, contract.ORBIT_ATTITUDE),
                   *self.fewer_subscribers(self.gimbal_pub, self.min_gimbal_subs, contract.GIMBALS),
                   *self.silent_torques(self.torque_subs, contract.torque)]
        if self.wait_for_controller and self.command_sub.get_publisher_count() < 1:
            missing.append(f"a publisher of {contract.GIMBAL_TORQUE_COMMAND} (node controller)")
        return missing

    def describe_stall(self, timeout: float) -> str:
        t = self.t_ns * 1e-9
        silent = [s for s in self.sources if s not in self.torques.get(self.t_ns, {})]
        if silent:
            names = ", ".join(f"'torque_{s}' ({contract.torque(s)})" for s in silent)
            extra = (" (it waits for /control/dipole: the controller is silent?)"
                     if "residual_magnetic" in silent else "")
            return f"no torque for t = {t:.3f} s within {timeout:g} s from node(s) {names}{extra}"
        if self.t_ns not in self.commands:
            return (f"no {contract.GIMBAL_TORQUE_COMMAND} stamped t = {t:.3f} s within {timeout:g} s: the controller "
                    "is silent (node 'controller', or your external controller: see msgs_doc/topics/agena.md)")
        return self.stalled()

    def on_torque(self, source: str, msg: WrenchStamped) -> None:
        t_ns = stamp_ns(msg.header.stamp)
        if t_ns >= self.t_ns:
            torque = self.torques.setdefault(t_ns, {})[source] = vec(msg.wrench.torque)
            self.note_torque(source, float(np.linalg.norm(torque)))
            self.try_advance()

    def on_command(self, msg: JointState) -> None:
        t_ns = stamp_ns(msg.header.stamp)
        if t_ns < self.t_ns:
            return
        if list(msg.name) != self.names or len(msg.effort) != len(self.names):
            self.fail(f"{contract.GIMBAL_TORQUE_COMMAND} stamped t = {t_ns * 1e-9:.3f} s: expected joints "
                      f"{self.names} with one effort each, got {list(msg.name)} with {len(msg.effort)}")
            return
        self.commands[t_ns] = np.array(msg.effort, dtype=float)
        self.try_advance()

    def inputs_ready(self) -> bool:
        return len(self.torques.get(self.t_ns, {})) >= len(self.sources) and self.t_ns in self.commands

    def advance(self) -> None:
        self.plant.advance(self.torques.pop(self.t_ns, {}), self.commands.pop(self.t_ns))

    def publish_state(self) -> None:
        p = self.plant
        self.publish_clock()
        omega = p.x[4:7]
        for pub, frame, q in ((self.state_pub, contract.ECI, p.eci_attitude()),
                              (self.attitude_pub, contract.ORBIT_FRAME, p.x[0:4])):
            msg = Odometry()
            set_stamp(msg.header.stamp, self.t_ns)
            msg.header.frame_id = frame
            msg.child_frame_id = contract.BODY
            set_quat(msg.pose.pose.orientation, q)
            set_vec(msg.twist.twist.angular, omega)
            self.send(pub, msg)
        gimbals = JointState()
        set_stamp(gimbals.header.stamp, self.t_ns)
        gimbals.header.frame_id = contract.BODY
        gimbals.name = self.names
        gimbals.position = [float(v) for v in p.x[7:]]
        gimbals.velocity = [float(v) for v in p.gimbal_rates()]
        gimbals.effort = [float(v) for v in p.tau]
        self.send(self.gimbal_pub, gimbals)
        wall = TimeReference()
        set_stamp(wall.header.stamp, self.t_ns)
        set_stamp(wall.time_ref, time.time_ns())
        wall.source = "plant wall clock (UTC) when the state of this stamp was published"
        self.send(self.wall_pub, wall)


def main(args: list[str] | None = None) -> int:
    return run_node(AgenaPlantNode, args)


if __name__ == "__main__":
    sys.exit(main())
