"""Tether plant node (seed 001, ``kind: tether``): the subsatellite on its tether; owns ``/clock``.

Lock-step: at step k the plant publishes ``/clock`` and ``/tether/state`` stamped ``t_k``; it waits
for ``/control/tension`` stamped ``t_k`` (the tension controller's, or a user's), integrates
Eqs. (3) to ``t_{k+1}`` with :class:`spacecraft_sim.tether_plant.TetherPlant` (the command held by
``tension_hold``) and publishes again (``msgs_doc/topics/tether.md``).  A command missing for
``input_timeout`` wall seconds stops the run naming the controller; at most ``RECORDER_WINDOW``
steps run ahead of the recorder.

Parameters: ``scenario_text`` (the scenario, as the runner passes it), the waits below.
"""

from __future__ import annotations

import sys
from typing import Any

from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState

from spacecraft_sim import contract
from spacecraft_sim.scenario import loads
from spacecraft_sim.tether_plant import TetherPlant

from .common import DATA_QOS, PlantBase, set_stamp, stamp_ns
from .main import run_node

DEFAULTS: dict[str, Any] = {
    "scenario_text": "",
    "input_timeout": 20.0,
    "startup_timeout": 30.0,
    "min_clock_subscribers": 0,
    "min_state_subscribers": 0,
    "wait_for_controller": True,  # False (an external controller): start without its publisher
    "wait_for_recorder": False,
}
JOINTS = ["length", "angle"]
"""``/tether/state`` names: the tether length (m, m/s) and its angle from the local vertical (rad, rad/s)."""


class TetherPlantNode(PlantBase):
    def __init__(self, **kwargs: Any):
        super().__init__(DEFAULTS, **kwargs)
        p = self.param
        scenario = loads(p("scenario_text"))
        self.plant = TetherPlant(scenario)
        self.step_ns, self.end_ns = scenario.step_ns, scenario.end_ns
        self.min_clock_subs = int(p("min_clock_subscribers"))
        self.min_state_subs = int(p("min_state_subscribers"))
        self.wait_for_controller = bool(p("wait_for_controller"))
        self.state_pub = self.create_publisher(JointState, contract.TETHER_STATE, DATA_QOS)
        self.commands: dict[int, float] = {}
        self.command_sub = self.create_subscription(WrenchStamped, contract.TENSION_COMMAND, self.on_command, DATA_QOS)

    def waiting_for(self) -> list[str]:
        missing = []
        if self.clock_pub.get_subscription_count() < self.min_clock_subs:
            missing.append(f"a subscriber to {contract.CLOCK} (the recorder)")
        missing += self.fewer_subscribers(self.state_pub, self.min_state_subs, contract.TETHER_STATE)
        if self.wait_for_controller and self.command_sub.get_publisher_count() < 1:
            missing.append(f"a publisher of {contract.TENSION_COMMAND} (node controller)")
        return missing

    def describe_stall(self, timeout: float) -> str:
        t = self.t_ns * 1e-9
        if self.t_ns not in self.commands:
            return (f"no {contract.TENSION_COMMAND} stamped t = {t:.3f} s within {timeout:g} s: the controller is "
                    "silent (node 'controller', or your external controller: see msgs_doc/topics/tether.md)")
        return self.stalled()

    def on_command(self, msg: WrenchStamped) -> None:
        t_ns = stamp_ns(msg.header.stamp)
        if t_ns >= self.t_ns:
            self.commands[t_ns] = float(msg.wrench.force.x)
            self.try_advance()

    def inputs_ready(self) -> bool:
        return self.t_ns in self.commands

    def advance(self) -> None:
        self.plant.advance(self.commands.pop(self.t_ns))

    def publish_state(self) -> None:
        self.publish_clock()
        state = JointState()
        set_stamp(state.header.stamp, self.t_ns)
        state.header.frame_id = contract.ORBIT_FRAME
        state.name = JOINTS
        p = self.plant
        state.position = [p.length, p.angle]
        state.velocity = [p.length_rate, p.angle_rate]
        self.send(self.state_pub, state)


def main(args: list[str] | None = None) -> int:
    return run_node(TetherPlantNode, args)


if __name__ == "__main__":
    sys.exit(main())
