"""Every node is started by name from one table (``nodes/node.py``): each name there resolves to a
node class, and every node of every shipped scenario's graph is in it."""

from __future__ import annotations

from pathlib import Path

import pytest

from spacecraft_sim_nodes.common import SimNode
from spacecraft_sim_nodes.graph import graph
from spacecraft_sim_nodes.node import NODES, describe, node_class

SCENARIOS = sorted((Path(__file__).resolve().parents[1] / "scenarios").glob("*.yaml"))


@pytest.mark.parametrize("name", sorted(NODES))
def test_every_name_is_a_node_class_with_a_description(name):
    assert issubclass(node_class(name), SimNode)
    assert describe(name).startswith(f"spacecraft-sim node {name}: ") and "ROS parameters" in describe(name)


def test_every_node_of_every_scenario_is_in_the_table():
    from spacecraft_sim.scenario import load

    assert SCENARIOS
    for path in SCENARIOS:
        for spec in graph(load(path), "BAG"):
            assert spec.module in NODES, (path.name, spec.module)
            assert spec.command("python", "p.yaml")[:4] == ["python", "-m", "spacecraft_sim_nodes.node", spec.module]
