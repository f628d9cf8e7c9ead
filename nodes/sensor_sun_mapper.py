"""Sun mapper node (spinner): V-slit transit times of the sun (sensor_msgs/PointCloud2 rows).

Parameters (SI): ``DEFAULTS`` plus ``seed`` and ``step_ns``; ``spacecraft-sim graph SCENARIO`` prints a scenario's.
"""

from __future__ import annotations

import math
import sys
from typing import Any

from .main import run_node
from .sensor_node import SensorNode

DEFAULTS: dict[str, Any] = {"rate": 10.0, "timing_noise_std": 0.0, "tilt": 0.6108652381980153,
                            "half_length": math.radians(60.0)}  # the sensor model's default


class SunMapperNode(SensorNode):
    sensor = "sun_mapper"
    defaults = DEFAULTS


def main(args: list[str] | None = None) -> int:
    return run_node(SunMapperNode, args)


if __name__ == "__main__":
    sys.exit(main())
