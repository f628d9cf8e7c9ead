"""Agena torque node ``torque_solar_series`` (seed 002, ``kind: agena``): see ``nodes/torque_agena.py``."""

from __future__ import annotations

import sys

from .main import run_node
from .torque_agena import DEFAULTS, SolarSeriesNode  # noqa: F401  (DEFAULTS: spacecraft-sim node NAME --help)


def main(args: list[str] | None = None) -> int:
    return run_node(SolarSeriesNode, args)


if __name__ == "__main__":
    sys.exit(main())
