"""Gravity-gradient torque node: 3 mu / R^3 r x (I r) with the full inertia dyadic (seed 000, Eq. 9)."""

from __future__ import annotations

import sys
from typing import Any

import numpy as np

from spacecraft_sim import quaternion as quat
from spacecraft_sim.constants import MU_EARTH
from spacecraft_sim.torques.gravity_gradient import gravity_gradient_torque

from . import topics
from .common import vec
from .main import run_node
from .torque_node import TorqueNode


class GravityGradientNode(TorqueNode):
    source = "gravity_gradient"
    env_inputs = (topics.ORBIT,)
    defaults: dict[str, Any] = {
        "gravitational_parameter": MU_EARTH,
        "inertia": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
    }

    def __init__(self, **kwargs: Any):
        super().__init__(**kwargs)
        self.mu = float(self.param("gravitational_parameter"))
        self.inertia = np.array(self.param("inertia"), dtype=float).reshape(3, 3)

    def compute(self, t_ns: int, q: np.ndarray, omega: np.ndarray, msgs: dict[str, Any]) -> np.ndarray:
        r_body = quat.rotate_inverse(q, vec(msgs[topics.ORBIT].pose.pose.position))
        return gravity_gradient_torque(self.mu, r_body, self.inertia)


def main(args: list[str] | None = None) -> int:
    return run_node(GravityGradientNode, args)


if __name__ == "__main__":
    sys.exit(main())
