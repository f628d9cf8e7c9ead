"""Magnetic actuator node: the commanded dipole, saturated per axis, is held in the body over a step.

It publishes the applied dipole on ``/actuator/dipole`` (the held input the plant forms ``m x B``
with at every RK4 stage, :mod:`spacecraft_sim.plant`) and, like the other torque sources, its
torque at the step's start on ``/torque/magnetic_actuator`` (for the record).  One more input than
the others: the command on ``/control/dipole``.  Latency rule (``msgs_doc/topics/control_dipole.md``): the torque
published for ``t_k`` uses the command stamped ``t_{k-1-latency_steps}`` (zero before the first),
and the node waits for that command -- so an external controller's delay in wall time never
changes the recorded values.  With the windowed exchange a window is one step: the node answers a
window's passes with ``m x B`` at every stage once it holds the command in effect.
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np
from geometry_msgs.msg import Vector3Stamped

from spacecraft_sim import contract
from spacecraft_sim.torques import actuator_from_params

from .common import DATA_QOS, set_stamp, set_vec, stamp_ns, vec
from .main import run_node
from .torque_node import TorqueNode

DEFAULTS: dict[str, Any] = {"max_dipole": 1.0, "latency_steps": 0}
EXTRA = {"step_ns": 100_000_000}


class MagneticActuatorNode(TorqueNode):
    source = "magnetic_actuator"
    defaults = DEFAULTS

    def __init__(self, **kwargs: Any):
        super().__init__(**kwargs)
        self.declare_parameter("step_ns", EXTRA["step_ns"])
        self.step_ns = int(self.get_parameter("step_ns").value)
        self.lag_ns = (1 + int(self.param("latency_steps"))) * self.step_ns
        self.actuator = actuator_from_params({k: self.param(k) for k in DEFAULTS})
        self.dipole_pub = self.create_publisher(Vector3Stamped, contract.APPLIED_DIPOLE, DATA_QOS)
        self.commands: dict[int, np.ndarray] = {}
        self.held: list[tuple[int, dict[str, Any]]] = []
        self.windowed = self.param("exchange") == "stages"
        self.applied_ns = -1
        self.create_subscription(Vector3Stamped, contract.DIPOLE_COMMAND, self.on_command, DATA_QOS)

    def window_inputs(self, t0_ns: int) -> dict[str, Any] | None:
        """The windowed exchange: the dipole held over the window at ``t0_ns`` (a window is one
        exchange step), by the same latency rule; published once a window on /actuator/dipole."""
        t_cmd = t0_ns - self.lag_ns
        if t_cmd >= 0 and t_cmd not in self.commands:
            return None  # wait for the command in effect
        dipole = self.actuator.saturate(self.commands[t_cmd] if t_cmd >= 0 else np.zeros(3))
        if t0_ns > self.applied_ns:
            self.applied_ns = t0_ns
            self.publish_applied(t0_ns, dipole)
            for old in [t for t in self.commands if t < t_cmd]:
                del self.commands[old]
        return {"dipole": dipole}

    def on_command(self, msg: Vector3Stamped) -> None:
        self.commands[stamp_ns(msg.header.stamp)] = vec(msg.vector)
        if self.windowed:
            self.answer()
        else:
            self.release()

    def on_input(self, topic: str, msg: Any) -> None:
        self.inputs.add(topic, stamp_ns(msg.header.stamp), msg)
        self.held.extend(self.inputs.complete())
        self.release()

    def release(self) -> None:
        while self.held:
            t_ns, msgs = self.held[0]
            t_cmd = t_ns - self.lag_ns
            if t_cmd >= 0 and t_cmd not in self.commands:
                return  # wait for the command in effect
            self.held.pop(0)
            command = self.commands.pop(t_cmd, np.zeros(3)) if t_cmd >= 0 else np.zeros(3)
            dipole = self.actuator.saturate(command)
            self.publish_applied(t_ns, dipole)
            self.publish_torque(t_ns, msgs, dipole=dipole)

    def publish_applied(self, t_ns: int, dipole: np.ndarray) -> None:
        """``/actuator/dipole``: the dipole held in the body over the step (or window) from ``t_ns``."""
        applied = Vector3Stamped()
        set_stamp(applied.header.stamp, t_ns)
        applied.header.frame_id = contract.BODY
        set_vec(applied.vector, dipole)
        self.send(self.dipole_pub, applied)


def main(args: list[str] | None = None) -> int:
    return run_node(MagneticActuatorNode, args)


if __name__ == "__main__":
    sys.exit(main())
