"""Attitude control (ROS-free): the spinner magnetic controller of seed 002's second paper.

* :mod:`.kalman` -- EKF of the spin-axis error (roll, yaw, drift rates) from horizon roll samples.
* :mod:`.magnetic_controller` -- :class:`SpinnerMagneticController` (filter, minimum-energy
  pointing, spin-speed control, nutation damping, three modes) and :class:`SimpleMagneticController`.
* :mod:`.acquisition` -- large angles: a linear filter of the spin axis valid at any attitude, the
  precession law and the hand-over to the paper's filter.
* :mod:`.closed_loop` -- the deterministic plain-loop harness and its scenario reader.
* :mod:`.robustness` -- the robustness table (``python -m spacecraft_sim.control.robustness``).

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
