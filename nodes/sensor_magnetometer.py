"""Magnetometer node: B in the body frame with bias and white noise (sensor_msgs/MagneticField).

Parameters (SI): ``DEFAULTS`` plus ``seed`` and ``step_ns``; ``spacecraft-sim graph SCENARIO`` prints a scenario's.
"""

from __future__ import annotations

import sys
from typing import Any

from .main import run_node
from .sensor_node import SensorNode

DEFAULTS: dict[str, Any] = {"rate": 10.0, "noise_std": 0.0, "bias": [0.0, 0.0, 0.0]}


class MagnetometerNode(SensorNode):
    sensor = "magnetometer"
    defaults = DEFAULTS


def main(args: list[str] | None = None) -> int:
    return run_node(MagnetometerNode, args)


if __name__ == "__main__":
    sys.exit(main())
