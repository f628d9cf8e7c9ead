"""Help text: every command and option says what it does, and `node NAME --help` lists exactly the
ROS parameters the node declares."""

from __future__ import annotations

import argparse
import re

import pytest

from .conftest import cli


def test_every_command_and_option_has_help():
    from spacecraft_sim_nodes.cli import _parser

    missing = []

    def walk(parser, path):
        for a in parser._actions:
            if isinstance(a, argparse._HelpAction):
                continue
            if isinstance(a, argparse._SubParsersAction):
                helps = {c.dest: c.help for c in a._choices_actions}
                for name, sub in a.choices.items():
                    if not helps.get(name):
                        missing.append(f"{path} {name}")
                    walk(sub, f"{path} {name}")
            elif not a.help:
                missing.append(f"{path} {a.dest}")

    walk(_parser(), "spacecraft-sim")
    assert missing == []


@pytest.mark.ros
@pytest.mark.parametrize("name,module,cls", [
    ("torque_residual_magnetic", "torque_node", "ResidualMagneticNode"),
    ("torque_magnetic_actuator", "torque_magnetic_actuator", "MagneticActuatorNode"),
    ("sensor_gyro", "sensor_node", "GyroNode"),
    ("environment", "environment", "EnvironmentNode"),
    ("plant", "plant", "PlantNode"),
])
def test_node_help_lists_the_parameters_the_node_declares(name, module, cls):
    import importlib

    import rclpy
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions

    from spacecraft_sim_nodes import domain

    res = cli("node", name, "--help")
    assert res.returncode == 0, res.stderr
    listed = set(re.findall(r"^  (\w+)  ", res.stdout, flags=re.M))
    lease = domain.acquire()
    context = Context()
    rclpy.init(args=[], context=context, domain_id=lease.domain_id, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = getattr(importlib.import_module(f"spacecraft_sim_nodes.{module}"), cls)(context=context)
        declared = set(node._parameters) - {"use_sim_time", "start_type_description_service"}  # rclpy's own
        node.destroy_node()
    finally:
        context.try_shutdown()
        lease.release()
    assert listed == declared
