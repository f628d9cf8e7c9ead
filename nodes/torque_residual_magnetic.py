"""Residual magnetic moment torque node: T = M x B (seed 000, Eq. 1).

In Earth's umbra (``/env/solar_pressure`` = 0) the moment is ``moment + dark_change`` (Table 1:
Delta M_x between sunlight and dark).
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np

from spacecraft_sim import quaternion as quat
from spacecraft_sim.torques.residual_magnetic import residual_magnetic_torque

from . import topics
from .common import vec
from .main import run_node
from .torque_node import TorqueNode


class ResidualMagneticNode(TorqueNode):
    source = "residual_magnetic"
    env_inputs = (topics.MAGNETIC_FIELD, topics.SOLAR_PRESSURE)
    defaults: dict[str, Any] = {"moment": [0.0, 0.0, 0.0], "dark_change": [0.0, 0.0, 0.0]}

    def __init__(self, **kwargs: Any):
        super().__init__(**kwargs)
        self.moment = np.array(self.param("moment"), dtype=float)
        self.dark_change = np.array(self.param("dark_change"), dtype=float)

    def compute(self, t_ns: int, q: np.ndarray, omega: np.ndarray, msgs: dict[str, Any]) -> np.ndarray:
        b_body = quat.rotate_inverse(q, vec(msgs[topics.MAGNETIC_FIELD].magnetic_field))
        sunlit = msgs[topics.SOLAR_PRESSURE].fluid_pressure > 0.0
        moment = self.moment if sunlit else self.moment + self.dark_change
        return residual_magnetic_torque(moment, b_body)


def main(args: list[str] | None = None) -> int:
    return run_node(ResidualMagneticNode, args)


if __name__ == "__main__":
    sys.exit(main())
