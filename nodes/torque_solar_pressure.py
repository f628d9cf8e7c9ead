"""Solar radiation pressure torque node: seed 000 Eqs. (6)-(8) in closed form over the sunlit surfaces with self-shadowing (fast_mode: tabulated over a spin cycle).

Parameters (SI): see ``DEFAULTS`` (``surfaces_json``: the scenario's spacecraft.surfaces in SI as
JSON; empty: the built-in ARRS geometry); ``spacecraft-sim graph SCENARIO`` prints a scenario's.
"""

from __future__ import annotations

import sys
from typing import Any

from .main import run_node
from .torque_node import TorqueNode

DEFAULTS: dict[str, Any] = {"surfaces_json": "", "fast_mode": False, "magnitude": 0.0}


class SolarPressureNode(TorqueNode):
    source = "solar_pressure"
    defaults = DEFAULTS


def main(args: list[str] | None = None) -> int:
    return run_node(SolarPressureNode, args)


if __name__ == "__main__":
    sys.exit(main())
