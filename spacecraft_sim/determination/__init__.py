"""ARRS attitude determination from star- and sun-mapper transits (seed 000; issue 12), ROS-free.

* :mod:`.transits` -- the mappers' transits of a truth run, from the sensor models.
* :mod:`.model` -- the estimator's vehicle model: a torque subset, estimated coefficients, the
  error-state covariance.
* :mod:`.identify` -- the transit measurement and star identification against the catalogue.
* :mod:`.ekf` -- the multiplicative EKF (``update(observation)`` / ``predict(t)``).
* :mod:`.batch` -- batch least squares over an arc.
* :mod:`.prediction` -- the prediction-time study, table and figure.
* :mod:`.run` -- feeding a transit stream and scoring against a truth run.

``docs/attitude_determination.md`` has the derivations, the assumptions and the achieved numbers.
"""

from ..scenario_estimator import SUBSETS
from .ekf import Estimate, FilterTuning, TransitEKF, UpdateResult
from .model import ALL_SOURCES, VehicleModel
from .transits import MapperConfig, Observation, TransitSet, simulate_transits

__all__ = [
    "ALL_SOURCES",
    "Estimate",
    "FilterTuning",
    "MapperConfig",
    "Observation",
    "SUBSETS",
    "TransitEKF",
    "TransitSet",
    "UpdateResult",
    "VehicleModel",
    "simulate_transits",
]
