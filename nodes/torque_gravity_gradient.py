"""Gravity-gradient torque node: 3 mu / R^3 r x (I r) with the full inertia dyadic (seed 000, Eq. 9).

Parameters (SI): see ``DEFAULTS``; ``spacecraft-sim graph SCENARIO`` prints a scenario's.
"""

from __future__ import annotations

import sys
from typing import Any

from spacecraft_sim.constants import MU_EARTH

from .main import run_node
from .torque_node import TorqueNode

DEFAULTS: dict[str, Any] = {"gravitational_parameter": MU_EARTH, "inertia": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]}


class GravityGradientNode(TorqueNode):
    source = "gravity_gradient"
    defaults = DEFAULTS


def main(args: list[str] | None = None) -> int:
    return run_node(GravityGradientNode, args)


if __name__ == "__main__":
    sys.exit(main())
