"""Tension controller node (seed 001's tether): ``/tether/state`` in, ``/control/tension`` out.

For every step ``t_k``, in order, once it holds ``/tether/state`` stamped ``t_k`` it publishes the
tension of Eq. (8)'s law (:class:`spacecraft_sim.tether_plant.TensionLaw`, via
:class:`spacecraft_sim.tether.AngleHold`), which holds the tether angle at ``controller.angle``:
``geometry_msgs/WrenchStamped`` stamped ``t_k``, frame ``tether``, ``wrench.force.x`` the tension in
N.  A user's controller replaces this node by the same rule (``spacecraft-sim run SCENARIO
--controller external``; ``msgs_doc/topics/tether.md``).

Parameters: ``scenario_text`` (the runner passes it) or ``scenario`` (a path).
"""

from __future__ import annotations

import sys
from typing import Any

from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState

from spacecraft_sim import contract
from spacecraft_sim.scenario import load, loads
from spacecraft_sim.tether_plant import TensionLaw

from .common import DATA_QOS, SimNode, set_stamp, stamp_ns
from .main import run_node

DEFAULTS: dict[str, Any] = {"scenario": "", "scenario_text": ""}


class TetherControllerNode(SimNode):
    def __init__(self, **kwargs: Any):
        super().__init__("controller", DEFAULTS, **kwargs)
        text = self.param("scenario_text")
        scenario = loads(text) if text else load(self.param("scenario"))
        self.law = TensionLaw.from_scenario(scenario)
        self.step_ns = scenario.step_ns
        self.pub = self.create_publisher(WrenchStamped, contract.TENSION_COMMAND, DATA_QOS)
        self.pending: dict[int, float] = {}
        self.done = -1
        self.create_subscription(JointState, contract.TETHER_STATE, self.on_state, DATA_QOS)

    def on_state(self, msg: JointState) -> None:
        t_ns = stamp_ns(msg.header.stamp)
        if t_ns <= self.done:
            return
        self.pending[t_ns] = float(msg.position[0])
        while (t_next := self.done + self.step_ns if self.done >= 0 else 0) in self.pending:
            out = WrenchStamped()
            set_stamp(out.header.stamp, t_next)
            out.header.frame_id = contract.TETHER_FRAME
            out.wrench.force.x = self.law.tension(self.pending.pop(t_next))
            self.send(self.pub, out)
            self.done = t_next


def main(args: list[str] | None = None) -> int:
    return run_node(TetherControllerNode, args)


if __name__ == "__main__":
    sys.exit(main())
