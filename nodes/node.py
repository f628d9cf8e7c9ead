"""Every node of every graph in one table, and the one way to start one by name.

``spacecraft-sim node NAME --ros-args ...`` and ``python -m spacecraft_sim_nodes.node NAME --ros-args
...`` start the node ``NAME`` of :data:`NODES` (the runner's ``multi`` layout starts each child so;
its ``single`` layout builds :func:`node_class` in its own process).  A node module with a
``main()`` of its own (``python -m spacecraft_sim_nodes.plant``, ...) still runs the same way.
"""

from __future__ import annotations

import importlib
import sys
from typing import Any

NODES: dict[str, tuple[str, str]] = {
    "environment": ("environment", "EnvironmentNode"),
    "plant": ("plant", "PlantNode"),
    "plant_windowed": ("plant_windowed", "WindowedPlantNode"),  # plant.exchange: stages (node name "plant")
    "plant_tether": ("plant_tether", "TetherPlantNode"),  # seed 001's tether (kind: tether; node name "plant")
    "controller_tether": ("controller_tether", "TetherControllerNode"),  # its tension controller
    "plant_agena": ("plant_agena", "AgenaPlantNode"),  # seed 002's Agena with CMGs (kind: agena)
    "controller_agena": ("controller_agena", "AgenaControllerNode"),  # its compensation controller
    "agena_torque_aerodynamic": ("torque_agena", "AerodynamicNode"),
    "agena_torque_solar_series": ("torque_agena", "SolarSeriesNode"),
    "agena_torque_residual_magnetic": ("torque_agena", "ResidualMagneticNode"),
    "agena_sensor_horizon": ("sensor_agena", "HorizonNode"),
    "agena_sensor_gimbals": ("sensor_agena", "GimbalsNode"),
    "agena_sensor_sun_yaw": ("sensor_agena", "SunYawNode"),
    "recorder": ("recorder", "RecorderNode"),
    "foxglove_bridge": ("foxglove_bridge", "FoxgloveBridgeNode"),  # the live view (msgs_doc/foxglove.md)
    "torque_residual_magnetic": ("torque_node", "ResidualMagneticNode"),
    "torque_eddy_current": ("torque_node", "EddyCurrentNode"),
    "torque_gravity_gradient": ("torque_node", "GravityGradientNode"),
    "torque_magnetic_actuator": ("torque_magnetic_actuator", "MagneticActuatorNode"),
    "torque_solar_pressure": ("torque_node", "SolarPressureNode"),
    "torque_aerodynamic": ("torque_node", "AerodynamicNode"),
    "controller": ("controller", "ControllerNode"),
    "estimator": ("estimator", "EstimatorNode"),  # issue 12: the EKF on the mappers' transits
    "sensor_magnetometer": ("sensor_node", "MagnetometerNode"),
    "sensor_horizon": ("sensor_node", "HorizonNode"),
    "sensor_spinner_horizon": ("sensor_node", "SpinnerHorizonNode"),
    "sensor_sun_sensor": ("sensor_node", "SunSensorNode"),
    "sensor_sun_mapper": ("sensor_node", "SunMapperNode"),
    "sensor_star_mapper": ("sensor_node", "StarMapperNode"),
    "sensor_gyro": ("sensor_node", "GyroNode"),
}
"""Node name (as ``spacecraft-sim node NAME`` takes it) -> (its module in spacecraft_sim_nodes, its class)."""


def node_class(name: str) -> type:
    module, cls = NODES[name]
    return getattr(importlib.import_module(f"{__package__}.{module}"), cls)  # type: ignore[no-any-return]


def parameters(name: str) -> dict[str, Any]:
    """The ROS parameters node ``name`` declares, with their defaults (SI)."""
    from . import sensor_node, torque_node

    cls = node_class(name)
    module = sys.modules[cls.__module__]
    # a model node's class holds its model's parameters; any other node's module its DEFAULTS
    params: dict[str, Any] = dict(getattr(cls, "defaults", None) or getattr(module, "DEFAULTS", None) or {})
    params.update(getattr(module, "EXTRA", None) or {})
    for base, common in ((torque_node.TorqueNode, torque_node.BASE_PARAMETERS),
                         (sensor_node.SensorNode, sensor_node.BASE_PARAMETERS)):
        if issubclass(cls, base):
            params.update(common)
    return params


def describe(name: str) -> str:
    """``spacecraft-sim node NAME --help``: the first paragraph of the node's docstring (its
    class's, else its module's) and its ROS parameters with their defaults."""
    cls = node_class(name)
    doc = cls.__dict__.get("__doc__") or sys.modules[cls.__module__].__doc__ or ""
    head = " ".join(doc.strip().split("\n\n")[0].split())
    params = parameters(name)
    lines = [f"spacecraft-sim node {name}: {head}", "", "ROS parameters (SI) and defaults:"]
    width = max((len(k) for k in params), default=0)
    lines += [f"  {k:<{width}}  {v!r}" for k, v in params.items()]
    lines += ["", f"start it: spacecraft-sim node {name} --ros-args --params-file FILE  (or -p key:=value ...)"]
    return "\n".join(lines)


def run(name: str, args: list[str]) -> int:
    """Run node ``name`` until it finishes (``args``: ``argv[0]`` and the ROS arguments)."""
    from .main import run_node

    return run_node(node_class(name), args)


def main(argv: list[str] | None = None) -> int:
    """``python -m spacecraft_sim_nodes.node NAME [--help | --ros-args ...]``."""
    argv = list(sys.argv if argv is None else argv)
    if len(argv) < 2 or argv[1] not in NODES:
        print(f"usage: python -m {__package__}.node NAME [--help | --ros-args ...]; NAME one of "
              + ", ".join(sorted(NODES)), file=sys.stderr)
        return 2
    if argv[2:3] in (["--help"], ["-h"]):
        print(describe(argv[1]))
        return 0
    return run(argv[1], [argv[0], *argv[2:]])


if __name__ == "__main__":
    sys.exit(main())
