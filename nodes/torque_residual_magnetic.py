"""Residual magnetic moment torque node: T = M x B (seed 000, Eq. 1); in Earth's umbra (/env/solar_pressure = 0) the moment is moment + dark_change (Table 1).

Parameters (SI): see ``DEFAULTS``; ``spacecraft-sim graph SCENARIO`` prints a scenario's.
"""

from __future__ import annotations

import sys
from typing import Any

from .main import run_node
from .torque_node import TorqueNode

DEFAULTS: dict[str, Any] = {"moment": [0.0, 0.0, 0.0], "dark_change": [0.0, 0.0, 0.0]}


class ResidualMagneticNode(TorqueNode):
    source = "residual_magnetic"
    defaults = DEFAULTS


def main(args: list[str] | None = None) -> int:
    return run_node(ResidualMagneticNode, args)


if __name__ == "__main__":
    sys.exit(main())
