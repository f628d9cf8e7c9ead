"""The node graph of a scenario: which nodes run, with which ROS parameters (SI).

This is what a launch file would hold.  ``graph(scenario, bag)`` returns one :class:`NodeSpec`
per node; the runner starts them in one process or one process each, and a user can start any
of them by hand with the same parameters (``spacecraft-sim graph SCENARIO`` prints them).
"""

from __future__ import annotations

from spacecraft_sim import contract
from spacecraft_sim.initial import initial_state
from spacecraft_sim.scenario import Scenario
from spacecraft_sim.sensors.registry import sensor_params, steps_between_samples
from spacecraft_sim.torques import source_params

from .node_spec import NodeSpec

TRANSIT_EVENTS = ("star_mapper", "sun_mapper")
"""Mappers: with the windowed exchange, one message per transit (``msgs_doc/topics/transits.md``)."""


def windowed(scenario: Scenario) -> bool:
    return scenario.plant.exchange == "stages"


def derived_topics(scenario: Scenario) -> dict[str, str]:
    """Topic -> type of the per-sample topics the recorder writes from the windowed exchange's
    messages (none with the per-step exchange, where the nodes publish them)."""
    if not windowed(scenario):
        return {}
    out = {t: ty for t, ty in contract.TYPES.items() if t != contract.CLOCK}
    for source in scenario.torques:
        out[contract.torque(source)] = contract.TORQUE_TYPE
    return out


def recorded_topics(scenario: Scenario) -> dict[str, tuple[str, int, bool]]:
    """Topic -> (type, last stamp, lock-stepped) of everything the recorder writes.

    Lock-stepped topics have one message per exchange step (last stamp: the end) and gate the
    recorder's acknowledgement; a sensor has one per sample step (last stamp: its last sample at
    or before the end)."""
    end = scenario.end_ns
    if windowed(scenario):
        out = {contract.CLOCK: (contract.TYPES[contract.CLOCK], end, False)}
        for t in (contract.PLANT_STAGES, contract.PLANT_TRAJECTORY, contract.ENV_STAGES,
                  *(contract.torque_stages(s) for s in scenario.torques)):
            out[t] = (contract.WINDOW_TYPE, end, False)
        # not lock-stepped here: the recorder acknowledges whole windows (WindowRecords)
        out.update({t: (ty, last, False) for t, (ty, last, _step) in _closed_loop_topics(scenario).items()})
        return out
    out = {t: (ty, end, True) for t, ty in contract.TYPES.items()}
    for source in scenario.torques:
        out[contract.torque(source)] = (contract.TORQUE_TYPE, end, True)
    out.update(_closed_loop_topics(scenario))
    return out


def _closed_loop_topics(scenario: Scenario) -> dict[str, tuple[str, int, bool]]:
    """The actuator's, the controller's and the sensors' topics (one message per exchange step,
    or per sample step), in either exchange."""
    end = scenario.end_ns
    out = {}
    if "magnetic_actuator" in scenario.torques:
        out[contract.APPLIED_DIPOLE] = (contract.APPLIED_DIPOLE_TYPE, end, True)
    if scenario.controller is not None:
        out[contract.DIPOLE_COMMAND] = (contract.DIPOLE_COMMAND_TYPE, end, True)
    for name, cfg in scenario.sensors.items():
        every = steps_between_samples(cfg.rate, scenario.step)
        last = (scenario.steps // every) * every * scenario.step_ns
        if windowed(scenario) and name in TRANSIT_EVENTS:
            last = end  # transit events, the last window's end mark at the end (msgs_doc/topics/transits.md)
        out[contract.sensor(name)] = (contract.SENSOR_TYPES[name], last, False)
    if scenario.estimator is not None:
        out[contract.ESTIMATE] = (contract.ESTIMATE_TYPE, end, False)  # its last estimate is the run's end
    return out


def graph(scenario: Scenario, bag: str | None) -> list[NodeSpec]:
    if getattr(scenario, "kind", "") == "tether":  # seed 001's tether: a graph of its own
        from .graph_tether import tether_graph

        return tether_graph(scenario, bag)  # type: ignore[arg-type]
    if getattr(scenario, "kind", "") == "agena":  # seed 002's Agena with CMGs: a graph of its own
        from .graph_agena import agena_graph

        return agena_graph(scenario, bag)  # type: ignore[arg-type]
    inertia = [float(x) for x in scenario.spacecraft.inertia.ravel()]
    q0, omega0 = initial_state(scenario)
    step_ns, end_ns = scenario.step_ns, scenario.end_ns
    specs = [
        NodeSpec(
            "environment",
            "environment",
            {
                **contract.environment_parameters(scenario),
                "step_ns": step_ns,
                "exchange": scenario.plant.exchange,
                "integration_step_ns": scenario.integration_step_ns,
            },
        )
    ]
    for source in scenario.torques:
        params = source_params(source, scenario)
        if source == "magnetic_actuator":
            params["step_ns"] = step_ns
        if windowed(scenario):
            params["exchange"] = "stages"
        specs.append(NodeSpec(f"torque_{source}", f"torque_{source}", params))
    for name in scenario.sensors:
        params = {"seed": scenario.seed, "step_ns": step_ns, **sensor_params(name, scenario)}
        if windowed(scenario):
            params.update(exchange="stages", integration_step_ns=scenario.integration_step_ns)
        specs.append(NodeSpec(f"sensor_{name}", f"sensor_{name}", params))
    if scenario.estimator is not None:  # issue 12: the EKF on the mappers' transits
        specs.append(NodeSpec("estimator", "estimator", {
            "scenario_text": scenario.source_text,
            "mappers": [m for m in TRANSIT_EVENTS if m in scenario.sensors],
        }))
    if scenario.controller is not None and scenario.controller.type != "external":
        specs.append(NodeSpec("controller", "controller",
                              {"scenario_text": scenario.source_text, "kind": scenario.controller.type}))
    recording = bag is not None and scenario.recorder.enabled
    if windowed(scenario):
        specs.append(NodeSpec("plant", "plant_windowed", {
            "inertia": inertia,
            "q0": [float(x) for x in q0],
            "omega0": [float(x) for x in omega0],
            "integration_step_ns": scenario.integration_step_ns,
            "window_steps": scenario.integration_substeps,
            "total_steps": scenario.steps * scenario.integration_substeps,
            "tolerance": scenario.plant.tolerance,
            "torque_sources": sorted(scenario.torques) or [""],
            "input_timeout": scenario.plant.input_timeout,
            "min_stage_subscribers": 1 + len(scenario.torques) + int(recording),
            "wait_for_recorder": recording,
            "min_trajectory_subscribers": len(scenario.sensors) + int(recording),
            "wait_for_publishers": ([f"{contract.ESTIMATE}:{contract.ESTIMATE_TYPE}"] if scenario.estimator is not None
                                    else [""]),
        }))
    else:
        actuator = scenario.torques.magnetic_actuator
        lag = actuator.latency_steps if actuator is not None else -1
        specs.append(NodeSpec("plant", "plant", {
            "inertia": inertia,
            "q0": [float(x) for x in q0],
            "omega0": [float(x) for x in omega0],
            "step_ns": step_ns,
            "substeps": scenario.integration_substeps,
            "end_ns": end_ns,
            "torque_sources": sorted(scenario.torques) or [""],
            "torque_hold": scenario.plant.torque_hold,
            "input_timeout": scenario.plant.input_timeout,
            "min_clock_subscribers": 1 + int(recording),
            "min_state_subscribers": len(scenario.torques) + len(scenario.sensors) + int(recording),
            "wait_for_recorder": recording,
            "command_lag_steps": lag,
        }))
    if recording:
        # recorder.windows: none -- the window messages are read (for the per-sample topics), not written
        read_only = set(recorded_topics(scenario)) - {contract.CLOCK} if windowed(scenario) and \
            scenario.recorder.windows == "none" else set()
        specs.append(
            NodeSpec(
                "recorder",
                "recorder",
                {
                    "bag": str(bag),
                    "topics": [
                        f"{t}:{ty}:{last}" + (":step" if step else "") + (":read" if t in read_only else "")
                        for t, (ty, last, step) in recorded_topics(scenario).items()
                    ],
                    "end_ns": end_ns,
                    "scenario_text": scenario.source_text,
                    "chunk_size": scenario.recorder.chunk_size,
                    "exchange": scenario.plant.exchange,
                    "integration_step_ns": scenario.integration_step_ns,
                    "record_every": scenario.record_every,
                    "torque_sources": sorted(scenario.torques) or [""],
                    "derived": [f"{t}:{ty}" for t, ty in derived_topics(scenario).items()] or [""],
                    "time_offset_ns": epoch_unix_ns(scenario.epoch),
                },
            )
        )
    return specs


def epoch_unix_ns(epoch: str) -> int:
    """The scenario epoch's Unix time in ns: the bag's log times are stamps plus this, so Foxglove,
    ``ros2 bag info`` and rosbags show the run at its date (0 for an epoch before 1970, which MCAP's
    unsigned times cannot hold: that bag counts from the epoch as 1970-01-01).  POSIX time: a leap
    second during the run is not counted."""
    import datetime as dt

    text = epoch.strip()
    when = dt.datetime.fromisoformat(text[:-1] + "+00:00" if text.endswith(("Z", "z")) else text)
    if when.tzinfo is None:
        when = when.replace(tzinfo=dt.UTC)
    delta = when - dt.datetime(1970, 1, 1, tzinfo=dt.UTC)
    ns = (delta.days * 86400 + delta.seconds) * 1_000_000_000 + delta.microseconds * 1000
    return max(0, ns)



def add_foxglove_bridge(specs: list[NodeSpec], scenario: Scenario, port: int, period: float = 1.0) -> list[NodeSpec]:
    """``--foxglove [PORT]``: the graph plus the live-view bridge (``nodes/foxglove_bridge.py``,
    ``msgs_doc/foxglove.md``), which forwards every topic the recorder records -- with the windowed
    exchange, the per-sample topics it derives from the windows.  Best-effort: it never holds the
    lock-step.  A per-step plant counts the subscribers of its state topic at start-up; the
    bridge is one of them, so the count it waits for goes up by one (else it could start before
    the recorder matched)."""
    if getattr(scenario, "kind", "") == "tether":
        from .graph_tether import recorded_topics as tether_topics

        recorded = tether_topics(scenario)  # type: ignore[arg-type]
    elif getattr(scenario, "kind", "") == "agena":
        from .graph_agena import recorded_topics as agena_topics

        recorded = agena_topics(scenario)  # type: ignore[arg-type]
    else:
        recorded = recorded_topics(scenario)
    window_topics = {contract.PLANT_TRAJECTORY, contract.ENV_STAGES,
                     *(contract.torque_stages(s) for s in scenario.torques)}
    stages = windowed(scenario)
    raw = {t: ty for t, (ty, _last, _step) in recorded.items()
           if t != contract.CLOCK and t != contract.PLANT_STAGES and not (stages and t in window_topics)}
    params = {
        "port": int(port),
        "period": float(period),
        "topics": [f"{t}:{ty}" for t, ty in raw.items()] or [""],
        "windows": [f"{t}:{contract.WINDOW_TYPE}" for t in sorted(window_topics)] if stages else [""],
        "derived": [f"{t}:{ty}" for t, ty in derived_topics(scenario).items()] or [""],
        "exchange": scenario.plant.exchange,
        "integration_step_ns": scenario.integration_step_ns,
        "record_every": getattr(scenario, "record_every", 1),
        "torque_sources": sorted(scenario.torques) or [""],
        "end_ns": scenario.end_ns,
        "time_offset_ns": epoch_unix_ns(scenario.epoch) if hasattr(scenario, "epoch") else 0,
    }
    for spec in specs:
        if spec.name == "plant" and "min_state_subscribers" in spec.params:
            spec.params["min_state_subscribers"] += 1
    return [*specs, NodeSpec("foxglove_bridge", "foxglove_bridge", params)]
