"""The node graph of a tether scenario (seed 001, ``kind: tether``): the tether plant, the tension
controller (unless ``controller.type: external``) and the recorder -- no environment or torque
nodes: the station's circular orbit is the plant's own frame (``msgs_doc/topics/tether.md``)."""

from __future__ import annotations

from spacecraft_sim import contract
from spacecraft_sim.scenario_tether import TetherScenario

from .node_spec import NodeSpec

STARTUP_TIMEOUT = 30.0


def recorded_topics(scenario: TetherScenario) -> dict[str, tuple[str, int, bool]]:
    """Topic -> (type, last stamp, lock-stepped): every topic once per step, ``N + 1`` in all."""
    end = scenario.end_ns
    return {
        contract.CLOCK: (contract.TYPES[contract.CLOCK], end, True),
        contract.TETHER_STATE: (contract.TETHER_STATE_TYPE, end, True),
        contract.TENSION_COMMAND: (contract.TENSION_COMMAND_TYPE, end, True),
    }


def tether_graph(scenario: TetherScenario, bag: str | None) -> list[NodeSpec]:
    ours = scenario.controller.type != "external"
    recording = bag is not None and scenario.recorder.enabled
    specs = []
    if ours:
        specs.append(NodeSpec("controller", "controller_tether",
                              {"scenario_text": scenario.source_text}))
    timeout = scenario.plant.input_timeout
    specs.append(NodeSpec("plant", "plant_tether", {
        "scenario_text": scenario.source_text,
        "input_timeout": timeout,
        # t = 0 waits for the first command within the start-up timeout: a person starting an
        # external controller by hand gets the input timeout (120 s from the CLI) for it
        "startup_timeout": STARTUP_TIMEOUT if ours else max(STARTUP_TIMEOUT, timeout),
        "min_clock_subscribers": int(recording),
        "min_state_subscribers": int(ours) + int(recording),
        "wait_for_controller": ours,
        "wait_for_recorder": recording,
    }))
    if recording:
        specs.append(NodeSpec("recorder", "recorder", {
            "bag": str(bag),
            "topics": [f"{t}:{ty}:{last}" + (":step" if step else "")
                       for t, (ty, last, step) in recorded_topics(scenario).items()],
            "end_ns": scenario.end_ns,
            "scenario_text": scenario.source_text,
            "chunk_size": scenario.recorder.chunk_size,
        }))
    return specs
