"""Eddy-current torque node: sphere model K (w x B) x B (seed 000, Eq. 2) or the ARRS 3-coefficient model (Eq. 4) with p1..p3.

Parameters (SI): see ``DEFAULTS``; ``spacecraft-sim graph SCENARIO`` prints a scenario's.
"""

from __future__ import annotations

import sys
from typing import Any

from .main import run_node
from .torque_node import TorqueNode

DEFAULTS: dict[str, Any] = {"model": "sphere", "k": 0.0, "p": [0.0, 0.0, 0.0]}


class EddyCurrentNode(TorqueNode):
    source = "eddy_current"
    defaults = DEFAULTS


def main(args: list[str] | None = None) -> int:
    return run_node(EddyCurrentNode, args)


if __name__ == "__main__":
    sys.exit(main())
