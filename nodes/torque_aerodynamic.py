"""Aerodynamic pressure torque node: seed 000 Eq. (12) over the surfaces facing the flow, both shadow regimes (dissipative: Eq. 11's second term).

Parameters (SI): see ``DEFAULTS`` (``surfaces_json``: the scenario's spacecraft.surfaces in SI as
JSON; empty: the built-in ARRS geometry); ``spacecraft-sim graph SCENARIO`` prints a scenario's.
"""

from __future__ import annotations

import sys
from typing import Any

from .main import run_node
from .torque_node import TorqueNode

DEFAULTS: dict[str, Any] = {"surfaces_json": "", "dissipative": False}


class AerodynamicNode(TorqueNode):
    source = "aerodynamic"
    defaults = DEFAULTS


def main(args: list[str] | None = None) -> int:
    return run_node(AerodynamicNode, args)


if __name__ == "__main__":
    sys.exit(main())
