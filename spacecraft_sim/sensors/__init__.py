"""Sensor models (ROS-free): horizon sensors, sun sensor and sun mapper, star mapper, magnetometer.

Every sensor is constructed with its parameters and a seeded ``numpy.random.Generator`` (``rng``),
and has a noise-free ``ideal(...)`` and a noisy ``measure(...)`` of the true state (SI units,
attitude quaternion ``[w, x, y, z]`` body -> eci).  See each module for the frame definitions.
"""

from .horizon import (
    HorizonReading,
    HorizonSensor,
    SpinnerHorizonReading,
    SpinnerHorizonSensor,
    attitude_from_lvlh_euler321,
    earth_angular_radius,
    earth_chord_half_width,
    lvlh_matrix,
    nadir_angle_from_chord,
)
from .magnetometer import Magnetometer
from .star_mapper import StarCatalogue, StarMapper, Transit, load_catalogue, radec_to_unit
from .sun_sensor import SunMapper, SunReading, SunSensor, SunTransit, in_earth_shadow, sun_line
from .transit import Slit, find_transits, slerp, v_slits

__all__ = [
    "HorizonReading",
    "HorizonSensor",
    "Magnetometer",
    "Slit",
    "SpinnerHorizonReading",
    "SpinnerHorizonSensor",
    "StarCatalogue",
    "StarMapper",
    "SunMapper",
    "SunReading",
    "SunSensor",
    "SunTransit",
    "Transit",
    "attitude_from_lvlh_euler321",
    "earth_angular_radius",
    "earth_chord_half_width",
    "find_transits",
    "in_earth_shadow",
    "load_catalogue",
    "lvlh_matrix",
    "nadir_angle_from_chord",
    "radec_to_unit",
    "slerp",
    "sun_line",
    "v_slits",
]
