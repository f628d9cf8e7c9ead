"""Star mapper node (spinner): slit transit times of catalogue stars with ids and magnitudes (PointCloud2 rows).

Parameters (SI): ``DEFAULTS`` plus ``seed`` and ``step_ns``; ``spacecraft-sim graph SCENARIO`` prints a scenario's.
"""

from __future__ import annotations

import math
import sys
from typing import Any

from .main import run_node
from .sensor_node import SensorNode

DEFAULTS: dict[str, Any] = {"rate": 10.0, "timing_noise_std": 0.0, "limiting_magnitude": 3.5,
                            # the sensor model's defaults (spacecraft_sim/sensors/star_mapper.py)
                            "slit_tilts": [0.0, math.radians(30.0)], "half_length": math.radians(5.0),
                            "magnitude_noise_std": 0.0, "earth_margin": 0.0}


class StarMapperNode(SensorNode):
    sensor = "star_mapper"
    defaults = DEFAULTS


def main(args: list[str] | None = None) -> int:
    return run_node(StarMapperNode, args)


if __name__ == "__main__":
    sys.exit(main())
