"""One node of a graph: its ROS name, which node it is and its ROS parameters (SI).

Its own module so that the graphs of every kind (:mod:`.graph` for the spinner, :mod:`.graph_tether`,
:mod:`.graph_agena`) build it, and :mod:`.graph` picks the kind's graph, without an import circle.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass
class NodeSpec:
    name: str  # the ROS node's name
    module: str  # which node it is: its name in node.NODES (spacecraft-sim node MODULE)
    params: dict[str, Any] = field(default_factory=dict)

    def command(self, python: str, params_file: str) -> list[str]:
        return [python, "-m", "spacecraft_sim_nodes.node", self.module, "--ros-args", "--params-file", params_file]
