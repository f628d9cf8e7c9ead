"""The gravity-gradient Agena of seed 002 (first paper): CMG plant, environment, sensors and the
on-orbit identification and magnetic compensation, ROS-free (``docs/agena_equations.md``)."""

from .parameters import CMG, Craft, OrbitSpec, SolarSeries, table1_agena_a, table2_typical, table3_agena_b
from .plant import AgenaPlant

__all__ = [
    "CMG",
    "AgenaPlant",
    "Craft",
    "OrbitSpec",
    "SolarSeries",
    "table1_agena_a",
    "table2_typical",
    "table3_agena_b",
]
