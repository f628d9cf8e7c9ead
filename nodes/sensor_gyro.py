"""Rate gyro node: the body angular rate with bias and white noise (sensor_msgs/Imu angular_velocity).

Parameters (SI): ``DEFAULTS`` plus ``seed`` and ``step_ns``; ``spacecraft-sim graph SCENARIO`` prints a scenario's.
"""

from __future__ import annotations

import sys
from typing import Any

from .main import run_node
from .sensor_node import SensorNode

DEFAULTS: dict[str, Any] = {"rate": 10.0, "noise_std": 0.0}


class GyroNode(SensorNode):
    sensor = "gyro"
    defaults = DEFAULTS


def main(args: list[str] | None = None) -> int:
    return run_node(GyroNode, args)


if __name__ == "__main__":
    sys.exit(main())
