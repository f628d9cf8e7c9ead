"""Agena sensor node ``sensor_sun_yaw`` (seed 002, ``kind: agena``): see ``nodes/sensor_agena.py``."""

from __future__ import annotations

import sys

from .main import run_node
from .sensor_agena import DEFAULTS, SunYawNode  # noqa: F401  (DEFAULTS: spacecraft-sim node NAME --help)


def main(args: list[str] | None = None) -> int:
    return run_node(SunYawNode, args)


if __name__ == "__main__":
    sys.exit(main())
