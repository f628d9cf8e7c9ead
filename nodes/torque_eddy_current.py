"""Eddy-current torque node: sphere model K (w x B) x B (seed 000, Eq. 2) or the ARRS
3-coefficient model (Eq. 4) with p1..p3."""

from __future__ import annotations

import sys
from typing import Any

import numpy as np

from spacecraft_sim import quaternion as quat
from spacecraft_sim.torques.eddy_current import eddy_sphere_torque, eddy_three_coefficient_torque

from . import topics
from .common import vec
from .main import run_node
from .torque_node import TorqueNode


class EddyCurrentNode(TorqueNode):
    source = "eddy_current"
    env_inputs = (topics.MAGNETIC_FIELD,)
    defaults: dict[str, Any] = {"model": "sphere", "k": 0.0, "p": [0.0, 0.0, 0.0]}

    def __init__(self, **kwargs: Any):
        super().__init__(**kwargs)
        self.model = self.param("model")
        if self.model not in ("sphere", "three_coefficient"):
            raise ValueError(f"parameter model: {self.model!r} is not sphere or three_coefficient")
        self.k = float(self.param("k"))
        self.p = np.array(self.param("p"), dtype=float)

    def compute(self, t_ns: int, q: np.ndarray, omega: np.ndarray, msgs: dict[str, Any]) -> np.ndarray:
        b_body = quat.rotate_inverse(q, vec(msgs[topics.MAGNETIC_FIELD].magnetic_field))
        if self.model == "sphere":
            return eddy_sphere_torque(self.k, omega, b_body)
        return eddy_three_coefficient_torque(self.p, omega, b_body)


def main(args: list[str] | None = None) -> int:
    return run_node(EddyCurrentNode, args)


if __name__ == "__main__":
    sys.exit(main())
