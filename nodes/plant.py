"""Plant node: the rigid body; owns simulated time and publishes ``/clock``.

Lock-step: at step k the plant publishes ``/clock`` and ``/plant/state`` stamped ``t_k``; it then
waits for every ``/torque/<source>`` stamped ``t_k`` (and, with a magnetic actuator, for
``/actuator/dipole`` and ``/env/magnetic_field`` stamped ``t_k``), steps to ``t_{k+1}`` with the one
plant step of :class:`spacecraft_sim.plant.Plant` (the exchanged torques summed and held, ``m x B``
formed at every RK4 stage) and publishes again.  A step's inputs missing for longer than ``input_timeout``
(wall seconds) stop the run with an error that names the silent node.  At most
``RECORDER_WINDOW`` steps run ahead of the recorder, so the recorder cannot fall behind far enough
to lose a sample.
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np
from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import MagneticField

from spacecraft_sim import contract
from spacecraft_sim.dynamics import HOLDS
from spacecraft_sim.plant import HELD_INPUT_SOURCES, HeldDipole, Plant, exchanged_sources, sum_torques

from .common import DATA_QOS, PlantBase, rigid_body, set_quat, set_stamp, set_vec, stamp_ns, vec
from .main import run_node

DEFAULTS: dict[str, Any] = {
    "inertia": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
    "q0": [1.0, 0.0, 0.0, 0.0],
    "omega0": [0.0, 0.0, 0.0],
    "step_ns": 100_000_000,
    "substeps": 1,
    "end_ns": 10_000_000_000,
    "torque_sources": [""],
    "torque_hold": "linear",
    "input_timeout": 20.0,
    "startup_timeout": 30.0,
    "min_clock_subscribers": 1,
    "min_state_subscribers": 0,
    "wait_for_recorder": False,
    "environment_probe": contract.ORBIT,
    "command_lag_steps": -1,  # >= 0: the magnetic actuator's commands are awaited with this lag
}


class PlantNode(PlantBase):
    def __init__(self, **kwargs: Any):
        super().__init__(DEFAULTS, **kwargs)
        p = self.param
        self.step_ns = int(p("step_ns"))
        self.end_ns = int(p("end_ns"))
        hold = p("torque_hold")
        if hold not in HOLDS:
            raise ValueError(f"parameter torque_hold: {hold!r} is not one of {HOLDS}")
        self.plant = Plant(*rigid_body(p), self.step_ns, int(p("substeps")), hold)
        all_sources = sorted(s for s in p("torque_sources") if s)
        self.sources = exchanged_sources(all_sources)
        self.held_inputs = [s for s in all_sources if s in HELD_INPUT_SOURCES]
        self.min_clock_subs = int(p("min_clock_subscribers"))
        self.min_state_subs = int(p("min_state_subscribers"))

        self.state_pub = self.create_publisher(Odometry, contract.STATE, DATA_QOS)
        self.torque_subs = {}
        self.torques: dict[int, dict[str, np.ndarray]] = {}
        for source in self.sources:
            topic = contract.torque(source)
            self.torque_subs[source] = self.create_subscription(
                WrenchStamped, topic, lambda m, s=source: self.on_torque(s, m), DATA_QOS
            )
        self.dipoles: dict[int, np.ndarray] = {}
        self.fields: dict[int, np.ndarray] = {}
        if self.held_inputs:
            self.dipole_sub = self.create_subscription(Vector3Stamped, contract.APPLIED_DIPOLE, self.on_dipole,
                                                       DATA_QOS)
            self.field_sub = self.create_subscription(MagneticField, contract.MAGNETIC_FIELD, self.on_field, DATA_QOS)
        self.env_probe = p("environment_probe")
        self.env_seen_ns = -1
        if self.env_probe:
            self.create_subscription(Odometry, self.env_probe, self.on_env_probe, DATA_QOS)

        self.command_lag = int(p("command_lag_steps"))
        self.command_seen_ns = -1
        if self.command_lag >= 0:
            self.create_subscription(Vector3Stamped, contract.DIPOLE_COMMAND, self.on_command_probe, DATA_QOS)

    # --- start-up: every consumer and producer matched before t0 ------------------------------
    def waiting_for(self) -> list[str]:
        missing = []
        if self.clock_pub.get_subscription_count() < self.min_clock_subs:
            missing.append(f"a subscriber to {contract.CLOCK} (the environment node)")
        missing += self.fewer_subscribers(self.state_pub, self.min_state_subs, contract.STATE)
        missing += self.silent_torques(self.torque_subs, contract.torque)
        if self.held_inputs:
            if self.dipole_sub.get_publisher_count() < 1:
                missing.append(f"a publisher of {contract.APPLIED_DIPOLE} (node torque_magnetic_actuator)")
            if self.field_sub.get_publisher_count() < 1:
                missing.append(f"a publisher of {contract.MAGNETIC_FIELD} (node environment)")
        return missing

    def describe_stall(self, timeout: float) -> str:
        have = self.torques.get(self.t_ns, {})
        silent = [s for s in self.sources if s not in have]
        if self.held_inputs and self.t_ns not in self.dipoles:
            silent.append("magnetic_actuator")
        t = self.t_ns * 1e-9
        if self.env_probe and self.env_seen_ns < self.t_ns:
            return (
                f"no {self.env_probe} for t = {t:.3f} s within {timeout:g} s: "
                "node 'environment' is silent (the torque nodes wait for it)"
            )
        needed_cmd = self.t_ns - (1 + self.command_lag) * self.step_ns
        if (self.command_lag >= 0 and "magnetic_actuator" in silent and needed_cmd >= 0
                and self.command_seen_ns < needed_cmd):
            return (
                f"no {contract.DIPOLE_COMMAND} stamped t = {needed_cmd * 1e-9:.3f} s within {timeout:g} s: "
                "the controller is silent (node 'controller', or your external controller: see "
                "msgs_doc/topics/control_dipole.md)"
            )
        if silent:
            names = ", ".join(f"'torque_{s}' ({contract.torque(s)})" for s in silent)
            return f"no torque for t = {t:.3f} s within {timeout:g} s from node(s) {names}"
        return self.stalled()

    # --- inputs -------------------------------------------------------------------------------
    def on_torque(self, source: str, msg: WrenchStamped) -> None:
        t_ns = stamp_ns(msg.header.stamp)
        if t_ns < self.t_ns:
            return
        torque = self.torques.setdefault(t_ns, {})[source] = vec(msg.wrench.torque)
        self.note_torque(source, float(np.linalg.norm(torque)))
        self.try_advance()

    def on_dipole(self, msg: Vector3Stamped) -> None:
        t_ns = stamp_ns(msg.header.stamp)
        if t_ns >= self.t_ns:
            self.dipoles[t_ns] = vec(msg.vector)
            self.try_advance()

    def on_field(self, msg: MagneticField) -> None:
        t_ns = stamp_ns(msg.header.stamp)
        if t_ns >= self.t_ns:
            self.fields[t_ns] = vec(msg.magnetic_field)
            self.try_advance()

    def on_command_probe(self, msg: Any) -> None:
        self.command_seen_ns = max(self.command_seen_ns, stamp_ns(msg.header.stamp))

    def on_env_probe(self, msg: Odometry) -> None:
        self.env_seen_ns = max(self.env_seen_ns, stamp_ns(msg.header.stamp))

    # --- the step (PlantBase.try_advance is the loop) ------------------------------------------
    def inputs_ready(self) -> bool:
        """Every torque of ``t_ns`` is in, and (with a magnetic actuator) the applied dipole and the
        field, which the end of the run does not wait for."""
        if len(self.torques.get(self.t_ns, {})) < len(self.sources):
            return False
        return (not self.held_inputs or self.t_ns >= self.end_ns
                or (self.t_ns in self.dipoles and self.t_ns in self.fields))

    def advance(self) -> None:
        have = self.torques.get(self.t_ns, {})
        held = None
        if self.held_inputs:
            held = HeldDipole(self.dipoles.pop(self.t_ns), self.fields.pop(self.t_ns))
        total = sum_torques(have, self.sources)
        self.torques.pop(self.t_ns, None)
        self.plant.advance(total, held)

    def publish_state(self) -> None:
        self.publish_clock()
        state = Odometry()
        set_stamp(state.header.stamp, self.t_ns)
        state.header.frame_id = contract.ECI
        state.child_frame_id = contract.BODY
        set_quat(state.pose.pose.orientation, self.plant.q)
        set_vec(state.twist.twist.angular, self.plant.omega)
        self.send(self.state_pub, state)


def main(args: list[str] | None = None) -> int:
    return run_node(PlantNode, args)


if __name__ == "__main__":
    sys.exit(main())
