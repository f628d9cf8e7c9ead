"""Horizon sensor node (three-axis craft): roll and pitch against LVLH (geometry_msgs/Vector3Stamped x, y).

Parameters (SI): ``DEFAULTS`` plus ``seed`` and ``step_ns``; ``spacecraft-sim graph SCENARIO`` prints a scenario's.
"""

from __future__ import annotations

import sys
from typing import Any

from .main import run_node
from .sensor_node import SensorNode

DEFAULTS: dict[str, Any] = {"rate": 10.0, "noise_std": 0.0, "bias": 0.0}


class HorizonNode(SensorNode):
    sensor = "horizon"
    defaults = DEFAULTS


def main(args: list[str] | None = None) -> int:
    return run_node(HorizonNode, args)


if __name__ == "__main__":
    sys.exit(main())
