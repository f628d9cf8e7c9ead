"""Magnetic attitude controller node (seed 002, second paper): sensors in, dipole command out.

At every exchange step ``t_k`` it waits for ``/sensors/magnetometer`` and ``/sensors/gyro``
stamped ``t_k`` (and ``/sensors/spinner_horizon`` on the steps that sensor samples), calls the
controller (``kind``: ``kalman``, the paper's with its Kalman filter, or ``simple``, without), and
publishes ``/control/dipole`` (``geometry_msgs/Vector3Stamped``, frame ``body``, A m^2) stamped
``t_k``.  A user's controller replaces this node by publishing the same topic by the same rule
(``msgs_doc/topics/control_dipole.md``).

Parameters: ``scenario`` (path of the scenario file) or ``scenario_text`` (its text; the runner
passes this): the on-board models -- orbit, inertia, reference field, limits -- come from it;
``kind`` (default: the scenario's ``controller.type``).
"""

from __future__ import annotations

import sys
from typing import Any

from geometry_msgs.msg import Vector3Stamped
from sensor_msgs.msg import Imu, MagneticField

from spacecraft_sim import contract
from spacecraft_sim.control.from_scenario import build_controller
from spacecraft_sim.scenario import load, loads
from spacecraft_sim.sensors.registry import steps_between_samples

from .common import DATA_QOS, SimNode, set_stamp, set_vec, stamp_ns, vec
from .main import run_node

DEFAULTS: dict[str, Any] = {"scenario": "", "scenario_text": "", "kind": ""}
HORIZON, MAGNETOMETER, GYRO = contract.SPINNER_HORIZON, contract.MAGNETOMETER, contract.GYRO


class ControllerNode(SimNode):
    def __init__(self, **kwargs: Any):
        super().__init__("controller", DEFAULTS, **kwargs)
        text = self.param("scenario_text")
        scenario = loads(text) if text else load(self.param("scenario"))
        self.controller = build_controller(scenario, self.param("kind") or None)
        self.step_ns = scenario.step_ns
        self.horizon_every = steps_between_samples(scenario.sensors["spinner_horizon"].rate, scenario.step)
        self.pub = self.create_publisher(Vector3Stamped, contract.DIPOLE_COMMAND, DATA_QOS)
        self.pending: dict[int, dict[str, Any]] = {}
        self.done = -1
        self.create_subscription(MagneticField, MAGNETOMETER, lambda m: self.on(MAGNETOMETER, m), DATA_QOS)
        self.create_subscription(Imu, GYRO, lambda m: self.on(GYRO, m), DATA_QOS)
        self.create_subscription(Vector3Stamped, HORIZON, lambda m: self.on(HORIZON, m), DATA_QOS)

    def on(self, topic: str, msg: Any) -> None:
        t_ns = stamp_ns(msg.header.stamp)
        if t_ns <= self.done:
            return
        self.pending.setdefault(t_ns, {})[topic] = msg
        # Steps are handled strictly in order: the filter is sequential.
        while True:
            t_next = self.done + self.step_ns if self.done >= 0 else 0
            have = self.pending.get(t_next, {})
            needs_horizon = (t_next // self.step_ns) % self.horizon_every == 0
            if MAGNETOMETER not in have or GYRO not in have or (needs_horizon and HORIZON not in have):
                return
            del self.pending[t_next]
            roll = have[HORIZON].vector.x if needs_horizon else None
            m = self.controller.step(
                t_next * 1e-9,
                {"roll": roll, "b_body": vec(have[MAGNETOMETER].magnetic_field),
                 "omega_body": vec(have[GYRO].angular_velocity)},
            )
            out = Vector3Stamped()
            set_stamp(out.header.stamp, t_next)
            out.header.frame_id = contract.BODY
            set_vec(out.vector, m)
            self.send(self.pub, out)
            self.done = t_next


def main(args: list[str] | None = None) -> int:
    return run_node(ControllerNode, args)


if __name__ == "__main__":
    sys.exit(main())
