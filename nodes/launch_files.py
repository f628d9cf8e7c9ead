"""What a user needs to run the graph (or part of it) by hand: one ROS params file per node, the
parameters an external controller reads (the documented configuration source,
``msgs_doc/README.md``), and a launch script (``spacecraft-sim graph SCENARIO --out DIR``)."""

from __future__ import annotations

import math
import shlex
import sys
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from spacecraft_sim.orbit import elements_to_state
from spacecraft_sim.scenario import Scenario
from spacecraft_sim.schema import node_params
from spacecraft_sim.sensors.registry import steps_between_samples

from .node_spec import NodeSpec

EXTERNAL_CONTROLLER = "external_controller"
"""Node name of the external controller's params file (the example's node name)."""


def external_controller_params(scenario: Scenario) -> dict[str, Any]:
    """The run's configuration an external controller needs, SI (msgs_doc/README.md, "Configuration
    of an external node"): steps, the actuator, the target, the body, and each sensor's sampling."""
    if getattr(scenario, "kind", "") == "agena":  # seed 002's Agena: its own configuration
        from .graph_agena import external_controller_params as agena_params

        return agena_params(scenario)  # type: ignore[arg-type]
    el = scenario.orbit.elements()
    mu = scenario.orbit.gravitational_parameter
    r, v = elements_to_state(el, mu)
    normal = np.cross(r, v)
    normal /= np.linalg.norm(normal)
    out: dict[str, Any] = {
        "step_ns": scenario.step_ns,
        "end_ns": scenario.end_ns,
        "epoch": scenario.epoch,
        "inertia": [float(x) for x in scenario.spacecraft.inertia.ravel()],
        "spin_axis_body": [0.0, 1.0, 0.0],
        "orbit_normal_eci": [float(x) for x in normal],
        "orbit_period": 2 * math.pi * math.sqrt(el.a**3 / mu),
        "sensors": sorted(scenario.sensors) or [""],
    }
    actuator = scenario.torques.magnetic_actuator
    if actuator is not None:
        out.update(max_dipole=float(actuator.max_dipole), latency_steps=int(actuator.latency_steps))
    if scenario.controller is not None:
        out["nominal_spin_rate"] = float(scenario.controller.nominal_spin_rate)
    for name, cfg in sorted(scenario.sensors.items()):
        out[f"{name}_every_steps"] = steps_between_samples(cfg.rate, scenario.step)
        out[f"{name}_rate"] = float(cfg.rate)
        params = node_params(cfg)
        for key in ("noise_std", "bias", "timing_noise_std"):
            if key in params:
                out[f"{name}_{key}"] = params[key]
    return out


def params_file(path: Path, name: str, params: dict[str, Any]) -> Path:
    path.write_text(yaml.safe_dump({name: {"ros__parameters": params}}, sort_keys=False))
    return path


def write_graph(specs: list[NodeSpec], scenario: Scenario, out: Path, profile: str) -> Path:
    """``out/<node>.yaml`` for every node, ``out/external_controller.yaml`` and ``out/launch.sh``,
    which starts every node in a ROS domain of the user's choice and waits for them all: each node
    exits when the run ends (msgs_doc/README.md, "The end of a run")."""
    out.mkdir(parents=True, exist_ok=True)
    lines = [
        "#!/usr/bin/env bash",
        f"# The graph of scenario {scenario.name!r}, one process per node, as 'spacecraft-sim run --layout multi'",
        "# starts it.  Usage: ./launch.sh [ROS_DOMAIN_ID]   (default 150; choose one no other run uses).",
        "# Leave a node out by deleting its line, and start your own in its place.",
        "set -u",
        'here="$(cd "$(dirname "$0")" && pwd)"',
        'export ROS_DOMAIN_ID="${1:-150}"',
        "export ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT",
        f"export FASTRTPS_DEFAULT_PROFILES_FILE={shlex.quote(profile)}",
        "pids=()",
        "trap 'kill -INT \"${pids[@]}\" 2>/dev/null; wait' INT TERM",
    ]
    for spec in specs:
        params_file(out / f"{spec.name}.yaml", spec.name, spec.params)
        lines.append(f"{shlex.quote(sys.executable)} -m spacecraft_sim_nodes.cli node {spec.module} "
                     f'--ros-args --params-file "$here/{spec.name}.yaml" & pids+=($!)')
    if getattr(scenario, "kind", "") != "tether":  # the tether's controller reads its scenario (tether.md)
        params_file(out / f"{EXTERNAL_CONTROLLER}.yaml", EXTERNAL_CONTROLLER, external_controller_params(scenario))
    lines += ['status=0', 'for p in "${pids[@]}"; do wait "$p" || status=$?; done', 'exit "$status"', ""]
    script = out / "launch.sh"
    script.write_text("\n".join(lines))
    script.chmod(0o755)
    return script
