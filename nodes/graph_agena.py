"""The node graph of an Agena scenario (seed 002, ``kind: agena``): the CMG plant, one torque node
per environment source, the sensors, the compensation controller (unless ``controller.type:
external``) and the recorder -- no environment node: each torque node samples the orbit's field,
air and density itself, on the step grid, with the library's code (``msgs_doc/topics/agena.md``)."""

from __future__ import annotations

from typing import Any

from spacecraft_sim import contract
from spacecraft_sim.scenario_agena import AgenaScenario

from .node_spec import NodeSpec

STARTUP_TIMEOUT = 60.0
"""Start-up: the torque nodes sample the orbit's environment (IGRF, Harris-Priester) before they match."""


def recorded_topics(s: AgenaScenario) -> dict[str, tuple[str, int, bool]]:
    """Topic -> (type, last stamp, lock-stepped): the plant's, the torques' and the commands' once
    per step (``N + 1`` each), each sensor's on its sample steps."""
    end = s.end_ns
    out = {
        contract.CLOCK: (contract.TYPES[contract.CLOCK], end, True),
        contract.STATE: (contract.TYPES[contract.STATE], end, True),
        contract.ORBIT_ATTITUDE: (contract.ORBIT_ATTITUDE_TYPE, end, True),
        contract.GIMBALS: (contract.GIMBALS_TYPE, end, True),
        contract.WALL_CLOCK: (contract.WALL_CLOCK_TYPE, end, True),
        contract.GIMBAL_TORQUE_COMMAND: (contract.GIMBAL_TORQUE_COMMAND_TYPE, end, True),
        contract.DIPOLE_COMMAND: (contract.DIPOLE_COMMAND_TYPE, end, True),
    }
    for source in s.sources:
        out[contract.torque(source)] = (contract.TORQUE_TYPE, end, True)
    for name in s.agena_sensors:
        every = s.sample_every(name)
        out[contract.sensor(name)] = (contract.AGENA_SENSOR_TYPES[name], (s.steps // every) * every * s.step_ns, False)
    return out


def agena_graph(s: AgenaScenario, bag: str | None) -> list[NodeSpec]:
    ours = s.controller.type != "external"
    recording = bag is not None and s.recorder.enabled
    text = {"scenario_text": s.source_text}
    specs = [NodeSpec(f"torque_{src}", f"agena_torque_{src}", dict(text)) for src in s.sources]
    specs += [NodeSpec(f"sensor_{n}", f"agena_sensor_{n}", dict(text)) for n in s.agena_sensors]
    if ours:
        specs.append(NodeSpec("controller", "controller_agena", dict(text)))
    on_attitude = (len([src for src in s.sources if src != "solar_series"])
                   + len([n for n in s.agena_sensors if n != "gimbals"]) + int(ours) + int(recording))
    on_gimbals = int("gimbals" in s.agena_sensors) + int(ours) + int(recording)
    timeout = s.plant.input_timeout
    plant: dict[str, Any] = {
        **text,
        "input_timeout": timeout,
        "startup_timeout": STARTUP_TIMEOUT if ours else max(STARTUP_TIMEOUT, timeout),
        "min_clock_subscribers": int("solar_series" in s.sources) + int(recording),
        "min_attitude_subscribers": on_attitude,
        "min_gimbal_subscribers": on_gimbals,
        "wait_for_controller": ours,
        "wait_for_recorder": recording,
    }
    specs.append(NodeSpec("plant", "plant_agena", plant))
    if recording:
        specs.append(NodeSpec("recorder", "recorder", {
            "bag": str(bag),
            "topics": [f"{t}:{ty}:{last}" + (":step" if step else "")
                       for t, (ty, last, step) in recorded_topics(s).items()],
            "end_ns": s.end_ns,
            "scenario_text": s.source_text,
            "chunk_size": s.recorder.chunk_size,
        }))
    return specs


def external_controller_params(s: AgenaScenario) -> dict[str, Any]:
    """What an external Agena controller needs (SI): steps, the CMGs, the sensors' sampling, the
    data orbit of the built-in compensation."""
    from spacecraft_sim.agena.plant import AgenaPlant

    plant = AgenaPlant(s.craft)
    out: dict[str, Any] = {
        "step_ns": s.step_ns,
        "end_ns": s.end_ns,
        "epoch": s.craft.orbit.epoch,
        "inertia": [float(x) for x in s.craft.inertia.ravel()],
        "orbit_period": s.period,
        "cmg_names": [f"cmg{i + 1}" for i in range(plant.n_cmg)],
        "nominal_gimbal_torque": [float(v) for v in plant.tau_nominal],
        "sensors": sorted(s.agena_sensors) or [""],
    }
    for name, cfg in sorted(s.agena_sensors.items()):
        out[f"{name}_every_steps"] = s.sample_every(name)
        out[f"{name}_noise_std"] = float(cfg.noise_std)
    return out
