"""Plant node of the windowed exchange (``plant.exchange: stages``): one exchange a window.

For each window ``[t0, t0 + steps h]`` the plant publishes ``/clock`` ``t0`` and ``/plant/stages``
(pass 0: its predicted state at every RK4 stage), waits for every ``/torque/<source>/stages`` of
that pass, integrates and corrects (:class:`spacecraft_sim.window.WindowedPlant`): while the stage
states moved by more than the tolerance it publishes the next pass; once converged it publishes
``/plant/trajectory`` (the state at every integration step, and the final pass) and starts the next
window.  The run ends with a zero-step window at ``t_N`` (the torques of the final state).  The
contract: ``msgs_doc/topics/windows.md``.  A step's inputs missing for ``input_timeout`` stop the
run naming the silent node; the plant never runs more than ``RECORDER_WINDOWS`` windows ahead of
the recorder.
"""

from __future__ import annotations

import sys
import time
from typing import Any

import numpy as np
from std_msgs.msg import Float64MultiArray

from spacecraft_sim import contract
from spacecraft_sim.window import STAGE_COLUMNS, WindowedPlant

from .common import DATA_QOS, RECORDER_WINDOWS, PlantBase, message_class, rigid_body
from .main import run_node
from .windows import pack, unpack

DEFAULTS: dict[str, Any] = {
    "inertia": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
    "q0": [1.0, 0.0, 0.0, 0.0],
    "omega0": [0.0, 0.0, 0.0],
    "integration_step_ns": 100_000_000,
    "window_steps": 600,
    "total_steps": 27000,
    "tolerance": 1e-12,
    "torque_sources": [""],
    "input_timeout": 20.0,
    "startup_timeout": 30.0,
    "min_stage_subscribers": 1,
    "wait_for_recorder": False,
    # start-up: the sensor nodes (and the recorder) on /plant/trajectory, and nodes downstream of
    # them ("topic:type", e.g. the estimator's output): a node that joins after the plant has exited
    # gets nothing of the transient-local histories
    "min_trajectory_subscribers": 0,
    "wait_for_publishers": [""],
}


class WindowedPlantNode(PlantBase):
    def __init__(self, **kwargs: Any):
        super().__init__(DEFAULTS, **kwargs)
        p = self.param
        self.h_ns = int(p("integration_step_ns"))
        self.total = int(p("total_steps"))
        self.plant = WindowedPlant(*rigid_body(p), self.h_ns, int(p("window_steps")), float(p("tolerance")))
        self.sources = sorted(s for s in p("torque_sources") if s)
        self.min_stage_subs = int(p("min_stage_subscribers"))
        self.stages_pub = self.create_publisher(Float64MultiArray, contract.PLANT_STAGES, DATA_QOS)
        self.trajectory_pub = self.create_publisher(Float64MultiArray, contract.PLANT_TRAJECTORY, DATA_QOS)
        self.torque_subs = {
            s: self.create_subscription(Float64MultiArray, contract.torque_stages(s),
                                        lambda m, s=s: self.on_torque(s, m), DATA_QOS)
            for s in self.sources
        }
        self.env_seen_ns = -1
        self.env_sub = self.create_subscription(Float64MultiArray, contract.ENV_STAGES, self.on_env_probe, DATA_QOS)
        self.min_trajectory_subs = int(p("min_trajectory_subscribers"))
        self.publisher_probes = {}
        for spec in (s for s in p("wait_for_publishers") if s):
            name, type_name = spec.split(":")[:2]
            self.publisher_probes[name] = self.create_subscription(message_class(type_name), name, lambda _m: None,
                                                                   DATA_QOS, raw=True)
        self.answers: dict[str, np.ndarray] = {}
        self.steps = -1  # the current window's steps; -1: none begun

    # --- start-up and liveness ---------------------------------------------------------------
    def waiting_for(self) -> list[str]:
        missing = self.fewer_subscribers(self.stages_pub, self.min_stage_subs, contract.PLANT_STAGES)
        missing += self.silent_torques(self.torque_subs, contract.torque_stages)
        missing += self.fewer_subscribers(self.trajectory_pub, self.min_trajectory_subs, contract.PLANT_TRAJECTORY,
                                          " (the sensors)")
        for name, sub in self.publisher_probes.items():
            if sub.get_publisher_count() < 1:
                missing.append(f"a publisher of {name}")
        return missing

    def begin(self) -> None:
        self.next_window()
        self.advance()

    def on_tick(self) -> None:
        if self.steps < 0:
            self.next_window()  # held back by the recorder
            self.advance()

    def describe_stall(self, timeout: float) -> str:
        t = self.t_ns * 1e-9
        if self.steps >= 0 and self.env_seen_ns < self.t_ns:
            return (f"no {contract.ENV_STAGES} for the window at t = {t:.3f} s within {timeout:g} s: "
                    "node 'environment' is silent (the torque nodes wait for it)")
        silent = [s for s in self.sources if s not in self.answers]
        if self.steps >= 0 and silent:
            names = ", ".join(f"'torque_{s}' ({contract.torque_stages(s)})" for s in silent)
            return (f"no torque for the window at t = {t:.3f} s (pass {self.plant.passes}) within {timeout:g} s "
                    f"from node(s) {names}")
        return self.stalled()

    # --- inputs -------------------------------------------------------------------------------
    def on_torque(self, source: str, msg: Float64MultiArray) -> None:
        w = unpack(msg)
        if self.steps < 0 or w.t0_ns != self.t_ns or w.pass_index != self.plant.passes:
            return  # an old pass (or a transient-local replay)
        self.answers[source] = w.rows
        self.advance()

    def on_env_probe(self, msg: Float64MultiArray) -> None:
        self.env_seen_ns = max(self.env_seen_ns, unpack(msg).t0_ns)

    # --- the window -----------------------------------------------------------------------------
    def next_window(self) -> None:
        """Begin the next window (or the final zero-step one) unless the recorder is too far behind."""
        done = self.plant.steps_done
        steps = min(self.plant.window_steps, self.total - done)
        span = self.plant.window_steps * self.h_ns
        if self.held_by_recorder(RECORDER_WINDOWS * span):
            return
        self.steps = steps
        self.plant.begin(steps)
        self.answers = {}
        self.publish_clock()
        self.publish_stages()

    def publish_stages(self) -> None:
        self.send(self.stages_pub, pack(self.t_ns, self.plant.passes, self.steps, self.plant.predicted, STAGE_COLUMNS))

    def advance(self) -> None:
        while self.steps >= 0 and len(self.answers) == len(self.sources):
            total = np.zeros((len(self.plant.predicted), 3))
            for s in self.sources:
                total = total + self.answers[s]
                if len(self.answers[s]):
                    self.note_torque(s, float(np.max(np.linalg.norm(self.answers[s], axis=1))))
            self.answers = {}
            try:
                result = self.plant.offer(total)
            except (RuntimeError, FloatingPointError) as e:  # no convergence, or a non-finite state
                self.fail(str(e))
                return
            self.last_progress = time.monotonic()
            if result is None:
                self.publish_stages()
                if self.sources:
                    return
                continue
            self.send(self.trajectory_pub, pack(self.t_ns, result.passes - 1, self.steps, result.states, STAGE_COLUMNS))
            final = self.steps == 0
            self.k = self.plant.steps_done
            self.t_ns = self.k * self.h_ns
            self.steps = -1
            if final:
                self.finished = True
                self.wall_end = time.monotonic()
                return
            self.next_window()


def main(args: list[str] | None = None) -> int:
    return run_node(WindowedPlantNode, args)


if __name__ == "__main__":
    sys.exit(main())
