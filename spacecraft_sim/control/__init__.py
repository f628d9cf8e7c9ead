"""Attitude control (ROS-free): the spinner magnetic controller of seed 002's second paper.

* :mod:`.kalman` -- EKF of the spin-axis error (roll, yaw, drift rates) from horizon roll samples.
* :mod:`.magnetic_controller` -- :class:`SpinnerMagneticController` (filter, minimum-energy
  pointing, spin-speed control, nutation damping, three modes) and :class:`SimpleMagneticController`.
* :mod:`.closed_loop` -- the deterministic plain-loop harness and the draft scenario reader.

Derivation: ``docs/magnetic_controller.md``.
"""

from .kalman import OrbitGeometry, SpinAxisKalmanFilter
from .magnetic_controller import (
    MODE_COMBINED,
    MODE_POINT,
    MODE_SPIN,
    ControllerParams,
    ModeLogic,
    SimpleMagneticController,
    SpinnerMagneticController,
)

__all__ = [
    "MODE_COMBINED",
    "MODE_POINT",
    "MODE_SPIN",
    "ControllerParams",
    "ModeLogic",
    "OrbitGeometry",
    "SimpleMagneticController",
    "SpinAxisKalmanFilter",
    "SpinnerMagneticController",
]
