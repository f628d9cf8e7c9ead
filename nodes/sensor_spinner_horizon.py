"""Spinner horizon sensor node: roll error (90 deg - nadir angle of the spin axis) and nadir angle (Vector3Stamped x, y).

Parameters (SI): ``DEFAULTS`` plus ``seed`` and ``step_ns``; ``spacecraft-sim graph SCENARIO`` prints a scenario's.
"""

from __future__ import annotations

import sys
from typing import Any

from .main import run_node
from .sensor_node import SensorNode

DEFAULTS: dict[str, Any] = {"rate": 1.0, "noise_std": 0.0, "bias": 0.0, "mount_angle": 1.5707963267948966}


class SpinnerHorizonNode(SensorNode):
    sensor = "spinner_horizon"
    defaults = DEFAULTS


def main(args: list[str] | None = None) -> int:
    return run_node(SpinnerHorizonNode, args)


if __name__ == "__main__":
    sys.exit(main())
