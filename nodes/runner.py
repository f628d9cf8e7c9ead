"""Headless runner: starts a scenario's node graph, shows progress, finishes the bag, summarises.

Layouts:

* ``single`` (default): every node in this process, one executor -- the fastest.
* ``multi``: every node in a process of its own (``python -m spacecraft_sim_nodes.node NAME
  --ros-args --params-file ...``), as a launch file would start them; children die with the runner
  (``PR_SET_PDEATHSIG``) and are stopped with SIGINT, then SIGKILL, when the run ends.  Each child
  writes a JSON status file as it stops (``SPACECRAFT_SIM_STATUS``: what it sent, its error, the
  plant's stepping time and final state; ``main.write_status``); the runner reads those, never the
  children's log lines.

Either way the run takes a ROS domain of its own (``domain.acquire``), discovers on localhost
only, and never waits without a timeout.
"""

from __future__ import annotations

import ctypes
import json
import os
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import yaml

from spacecraft_sim import contract
from spacecraft_sim.scenario import Scenario

from . import domain
from .graph import add_foxglove_bridge, derived_topics, graph
from .main import STATUS_ENV, make_executor
from .node import node_class
from .node_spec import NodeSpec
from .run_report import RunResult, physics_report, progress_bar

DRAIN_TIMEOUT = 15.0
STARTUP_TIMEOUT = 30.0
"""The plant's start-up wait (``startup_timeout``)."""
REPLACEMENT_TIMEOUT = 120.0
"""``--without NODE``: the plant's start-up wait for a replacement started by hand."""
WATCHDOG_MARGIN = 15.0


class _Stop:
    def __init__(self) -> None:
        self.signal: int | None = None
        self._old: dict[int, Any] = {}

    def __enter__(self) -> _Stop:
        for s in (signal.SIGINT, signal.SIGTERM):
            self._old[s] = signal.signal(s, self._handle)
        return self

    def _handle(self, signum: int, _frame: Any) -> None:
        self.signal = signum

    def __exit__(self, *exc: Any) -> None:
        for s, h in self._old.items():
            signal.signal(s, h)


def run(
    scenario: Scenario,
    bag: str | os.PathLike[str] | None,
    *,
    layout: str = "single",
    progress: bool = True,
    domain_id: int | None = None,
    without: Sequence[str] = (),
    replacement_timeout: float = REPLACEMENT_TIMEOUT,
    foxglove: int | None = None,
    foxglove_period: float = 1.0,
) -> RunResult:
    """Run ``scenario``'s graph.  ``without``: node names left out, each to be replaced by a node
    started by someone else (the plant waits up to ``replacement_timeout`` at start-up for it to
    match; its params file is written and the command to start it printed on stderr)."""
    bag_s = str(bag) if bag is not None else None
    if bag_s is not None and Path(bag_s).exists() and (not Path(bag_s).is_dir() or any(Path(bag_s).iterdir())):
        raise FileExistsError(f"bag folder {bag_s} exists already; choose another --bag")
    specs = graph(scenario, bag_s)
    if foxglove is not None:  # the live view: one more node, best-effort (nodes/foxglove_bridge.py)
        specs = add_foxglove_bridge(specs, scenario, foxglove, foxglove_period)
    removed = _leave_out(specs, without)
    specs = [s for s in specs if s not in removed]
    lease = domain.acquire(domain_id)
    print(f"spacecraft-sim: ROS domain {lease.domain_id}, localhost only", file=sys.stderr, flush=True)
    print(joining_environment(lease), file=sys.stderr, flush=True)  # machine-readable: how to join
    replacements = None
    try:
        if layout not in ("single", "multi"):
            raise ValueError(f"layout must be single or multi, got {layout!r}")
        external = getattr(scenario, "controller", None) is not None and scenario.controller.type == "external"
        if removed or (external and getattr(scenario, "kind", "") != "tether"):
            replacements = Path(tempfile.mkdtemp(prefix="spacecraft_sim-replace-"))
        if removed:
            _await_replacements(removed, specs, replacements, replacement_timeout)
        if external and replacements is not None:
            from .launch_files import EXTERNAL_CONTROLLER, external_controller_params, params_file

            path = params_file(replacements / f"{EXTERNAL_CONTROLLER}.yaml", EXTERNAL_CONTROLLER,
                               external_controller_params(scenario))
            print(f"the external controller's parameters (msgs_doc/README.md, configuration): --ros-args "
                  f"--params-file {path}", file=sys.stderr, flush=True)
        runner = _run_single if layout == "single" else _run_multi
        result = runner(scenario, specs, bag_s, lease, progress)
        result.domain_id = lease.domain_id
        result.derived = set(derived_topics(scenario))
        result.physics = physics_report(scenario, result.physics)
        return result
    finally:
        lease.release()
        if replacements is not None:
            shutil.rmtree(replacements, ignore_errors=True)


def joining_environment(lease: domain.DomainLease) -> str:
    """The one shell line that puts a process in a run's ROS domain with its transport settings
    (machine-readable: ``export NAME=value ...``)."""
    env: dict[str, str] = {}
    lease.apply(env)
    return "export " + " ".join(f"{k}={shlex.quote(v)}" for k, v in sorted(env.items()))


def _leave_out(specs: list[NodeSpec], without: Sequence[str]) -> list[NodeSpec]:
    names = {s.name: s for s in specs}
    allowed = sorted(n for n in names if n not in ("plant", "recorder"))
    for name in without:
        if name not in allowed:
            raise ValueError(f"--without {name}: not a node this graph can run without (allowed: {', '.join(allowed)}; "
                             "the plant and the recorder are the run itself)")
    return [names[n] for n in dict.fromkeys(without)]


def _await_replacements(removed: list[NodeSpec], specs: list[NodeSpec], folder: Path, timeout: float) -> None:
    """Write the left-out nodes' params files into ``folder``, give the plant ``timeout`` at
    start-up for their replacements to match, and tell the user how to start them."""
    plant = next(s for s in specs if s.name == "plant")
    plant.params["startup_timeout"] = max(float(plant.params.get("startup_timeout", STARTUP_TIMEOUT)), timeout)
    for spec in removed:
        params = folder / f"{spec.name}.yaml"
        params.write_text(yaml.safe_dump({spec.name: {"ros__parameters": spec.params}}, sort_keys=False))
        print(f"waiting up to {timeout:g} s for a replacement of node '{spec.name}', e.g.: "
              f"spacecraft-sim node {spec.module} --ros-args --params-file {params}", file=sys.stderr, flush=True)


# --- one process -----------------------------------------------------------------------------


def _run_single(
    scenario: Scenario, specs: list[NodeSpec], bag: str | None, lease: domain.DomainLease, progress: bool
) -> RunResult:
    import rclpy
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions

    from .common import overrides

    lease.apply(os.environ)
    context = Context()
    rclpy.init(args=[], context=context, domain_id=lease.domain_id, signal_handler_options=SignalHandlerOptions.NO)
    nodes: dict[str, Any] = {}
    executor = make_executor(context)
    bar = progress_bar(scenario.end_ns * 1e-9, progress)
    message, ok, code = "", True, 0
    t0 = time.monotonic()
    try:
        for spec in specs:
            cls = node_class(spec.module)
            nodes[spec.name] = cls(context=context, parameter_overrides=overrides(spec.params))
            executor.add_node(nodes[spec.name])
        plant, recorder = nodes["plant"], nodes.get("recorder")
        shown = 0.0
        drain_start: float | None = None
        with _Stop() as stop:
            while True:
                failed = next((n for n in nodes.values() if n.failure), None)
                if failed is not None:
                    ok, code, message = False, 1, f"{failed.get_name()}: {failed.failure}"
                    break
                if stop.signal is not None:
                    ok, code = False, 128 + stop.signal
                    message = f"stopped by {signal.Signals(stop.signal).name} at t = {plant.t_ns * 1e-9:.1f} s"
                    break
                if plant.finished:
                    if recorder is None or recorder.finished:
                        break
                    drain_start = drain_start or time.monotonic()
                    if time.monotonic() - drain_start > DRAIN_TIMEOUT:
                        message = f"recorder drain timed out; behind: {recorder.behind()}"
                        ok, code = False, 1
                        break
                executor.spin_once(timeout_sec=0.05)
                if bar is not None and plant.t_ns * 1e-9 - shown >= 1.0:
                    bar.update(round(plant.t_ns * 1e-9 - shown, 1))
                    shown = plant.t_ns * 1e-9
        wall = (plant.wall_end or time.monotonic()) - (plant.wall_start or t0)
        counts: dict[str, int] = {}
        if recorder is not None:
            recorder.close()
            counts = dict(recorder.counts)
        sent = {t: c for n in nodes.values() if n is not recorder for t, c in n.sent.items()}
        return RunResult(ok, message, "single", plant.t_ns * 1e-9, plant.k, wall, bag, counts, sent, code,
                         physics=plant.physics())
    finally:
        if bar is not None:
            bar.close()
        for n in nodes.values():
            if hasattr(n, "close"):
                n.close()
            executor.remove_node(n)
        executor.shutdown()  # before the nodes go: see spacecraft_sim_nodes.main.run_node
        for n in nodes.values():
            n.destroy_node()
        context.try_shutdown()


# --- one process per node ----------------------------------------------------------------------


def _die_with_parent(parent: int) -> Callable[[], None]:
    """``preexec_fn``: the child gets SIGTERM when the runner dies (SIGKILL included), and exits at
    once if the runner died before the request was in place."""

    def arm() -> None:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
        if os.getppid() != parent:
            os._exit(1)

    return arm


def _run_multi(
    scenario: Scenario, specs: list[NodeSpec], bag: str | None, lease: domain.DomainLease, progress: bool
) -> RunResult:
    workdir = Path(tempfile.mkdtemp(prefix="spacecraft_sim-run-"))
    lease.apply(os.environ)  # the children and the runner's own /clock monitor alike
    env = dict(os.environ)
    env.setdefault("AMENT_PREFIX_PATH", sys.prefix)
    procs: dict[str, subprocess.Popen[bytes]] = {}
    logs: dict[str, Path] = {}
    statuses = workdir / "status"  # each child writes <name>.json there as it stops (main.write_status)
    statuses.mkdir()
    monitor = _ClockMonitor(lease.domain_id)
    bar = progress_bar(scenario.end_ns * 1e-9, progress)
    t0 = time.monotonic()
    ok, message, code = True, "", 0
    try:
        for spec in specs:
            params_file = workdir / f"{spec.name}.yaml"
            params_file.write_text(yaml.safe_dump({spec.name: {"ros__parameters": spec.params}}))
            logs[spec.name] = workdir / f"{spec.name}.log"
            with open(logs[spec.name], "wb") as log:
                procs[spec.name] = subprocess.Popen(
                    spec.command(sys.executable, str(params_file)),
                    env={**env, STATUS_ENV: str(statuses / f"{spec.name}.json")},
                    stdout=log,
                    stderr=subprocess.STDOUT,
                    preexec_fn=_die_with_parent(os.getpid()),
                    pass_fds=(lease.fileno(),),  # the domain stays leased while this child lives
                )
        shown = 0.0
        plant_done_at: float | None = None
        recorder_done_at: float | None = None
        # The plant owns every input timeout; who watches the plant?  The runner: no /clock progress
        # for longer than the plant's own timeouts (plus a margin) is a stalled or stopped plant.
        progress_t, progress_at = 0.0, time.monotonic()
        with _Stop() as stop:
            while True:
                monitor.spin()
                # Until the first step is done the plant's start-up waits apply (matching, then t = 0).
                watchdog = ((scenario.plant.input_timeout if progress_t > 0.0 else 2 * STARTUP_TIMEOUT)
                            + WATCHDOG_MARGIN)
                if monitor.t_s > progress_t:
                    progress_t, progress_at = monitor.t_s, time.monotonic()
                elif procs["plant"].poll() is None and time.monotonic() - progress_at > watchdog:
                    ok, code, message = False, 1, _stall_message(procs, monitor.t_s, time.monotonic() - progress_at)
                    break
                if bar is not None and monitor.t_s - shown >= 1.0:
                    bar.update(round(monitor.t_s - shown, 1))
                    shown = monitor.t_s
                if stop.signal is not None:
                    ok, code = False, 128 + stop.signal
                    message = f"stopped by {signal.Signals(stop.signal).name} at t = {monitor.t_s:.1f} s"
                    break
                plant_rc = procs["plant"].poll()
                if plant_rc is not None and plant_rc != 0:
                    ok, code = False, 1
                    message = _error(statuses, "plant") or f"plant exited with code {plant_rc}"
                    break
                # A torque or environment process that dies is named by the plant's input timeout.
                if plant_rc == 0:
                    rec = procs.get("recorder")
                    if rec is None or rec.poll() is not None:
                        if rec is not None and rec.returncode != 0:
                            ok, code = False, 1
                            message = _error(statuses, "recorder") or "recorder failed"
                        break
                    plant_done_at = plant_done_at or time.monotonic()
                    if time.monotonic() - plant_done_at > DRAIN_TIMEOUT:
                        ok, code, message = False, 1, "recorder did not finish draining in time"
                        break
                    continue
                rec = procs.get("recorder")
                if rec is not None and rec.poll() is not None:
                    if rec.returncode == 0:
                        # The recorder finished the bag (it exits 0 only then) while the plant's
                        # process is still on its way out: wait for it, as for a draining recorder.
                        recorder_done_at = recorder_done_at or time.monotonic()
                        if time.monotonic() - recorder_done_at > DRAIN_TIMEOUT:
                            ok, code, message = False, 1, "the recorder finished the bag but the plant did not exit"
                            break
                        continue
                    ok, code = False, 1
                    message = _error(statuses, "recorder") or f"recorder exited with code {rec.returncode}"
                    if monitor.recorded_s >= 0.0:
                        message += (f"; it had acknowledged t = {monitor.recorded_s:.3f} s (every step up to there "
                                    "is in the bag's finished chunks)")
                    if bag and "--recover" not in message:
                        message += f" (the bag may be unfinished: spacecraft-sim bag check {bag} --recover)"
                    break
        wall = time.monotonic() - t0
    finally:
        if bar is not None:
            bar.close()
        _stop_all(procs)
        monitor.close()
    counts = _bag_counts(bag) if bag else {}
    steps = scenario.steps if ok else round(monitor.t_s * 1e9 / scenario.step_ns)
    sim_time = steps * scenario.step
    if not ok:
        for name, path in logs.items():
            text = path.read_text(errors="replace").strip()
            if text and name != "plant":
                message += f"\n--- {name} log (last lines) ---\n" + "\n".join(text.splitlines()[-5:])
    sent, stepping, physics = _child_reports(statuses, list(logs))
    shutil.rmtree(workdir, ignore_errors=True)  # params files, logs and statuses: read above
    if ok and stepping is not None:
        wall = stepping  # as in one process: from the start of the first step to the last, start-up excluded
    return RunResult(ok, message, "multi", sim_time, steps, wall, bag, counts, sent, code, physics=physics)


def _stall_message(procs: dict[str, subprocess.Popen[bytes]], t_s: float, idle: float) -> str:
    """Why the run made no progress: a stopped (SIGSTOP) child is named, else the plant."""
    import psutil

    stopped = []
    for name, p in procs.items():
        try:
            if p.poll() is None and psutil.Process(p.pid).status() == psutil.STATUS_STOPPED:
                stopped.append(f"'{name}' (pid {p.pid})")
        except psutil.Error:
            pass
    if stopped:
        return (f"no progress for {idle:.0f} s at t = {t_s:.1f} s: node(s) {', '.join(stopped)} stopped "
                "(SIGSTOP, or a debugger); the run was ended")
    return f"no progress for {idle:.0f} s at t = {t_s:.1f} s: node 'plant' is alive but silent (hung)"


def _stop_all(procs: dict[str, subprocess.Popen[bytes]], grace: float = 10.0) -> None:
    """SIGCONT every child (a stopped one would never see what follows), SIGINT each (the recorder
    finishes its bag), then SIGKILL what is left."""
    order = sorted(procs, key=lambda n: n == "recorder")  # the recorder last
    for name in order:
        p = procs[name]
        if p.poll() is None:
            p.send_signal(signal.SIGCONT)
            p.send_signal(signal.SIGINT)
    deadline = time.monotonic() + grace
    for p in procs.values():
        try:
            p.wait(timeout=max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(timeout=5)


def _status(statuses: Path, name: str) -> dict[str, Any]:
    """The status child ``name`` wrote as it stopped (:func:`main.write_status`; written
    atomically, so it is whole or absent): {} if it wrote none (killed, or never started)."""
    try:
        status = json.loads((statuses / f"{name}.json").read_text())
    except (OSError, ValueError):
        return {}
    return status if isinstance(status, dict) else {}


def _error(statuses: Path, name: str) -> str:
    return str(_status(statuses, name).get("error") or "")


def _child_reports(statuses: Path, names: Sequence[str]) -> tuple[dict[str, int], float | None, dict[str, Any]]:
    """From the children's status files: topic -> messages sent (every node but the recorder), the
    plant's stepping time (s; None if it reported none) and its final physics."""
    sent: dict[str, int] = {}
    for name in names:
        if name != "recorder":
            sent.update({str(k): int(v) for k, v in (_status(statuses, name).get("sent") or {}).items()})
    plant = _status(statuses, "plant")
    stepping = plant.get("stepping_s")
    return sent, None if stepping is None else float(stepping), dict(plant.get("physics") or {})


def _bag_counts(bag: str) -> dict[str, int]:
    meta = Path(bag) / "metadata.yaml"
    if not meta.exists():
        return {}
    info = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]
    return {t["topic_metadata"]["name"]: int(t["message_count"]) for t in info["topics_with_message_count"]}


class _ClockMonitor:
    """Watches ``/clock`` from the runner process, for the progress bar of the multi layout."""

    def __init__(self, domain_id: int):
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        from rclpy.qos import QoSProfile, QoSReliabilityPolicy
        from rclpy.signals import SignalHandlerOptions
        from rosgraph_msgs.msg import Clock

        self.context = Context()
        rclpy.init(args=[], context=self.context, domain_id=domain_id, signal_handler_options=SignalHandlerOptions.NO)
        self.node = Node("runner_monitor", context=self.context, start_parameter_services=False, enable_rosout=False)
        self.t_s = 0.0
        qos = QoSProfile(depth=1, reliability=QoSReliabilityPolicy.BEST_EFFORT)
        self.node.create_subscription(Clock, contract.CLOCK, self._on_clock, qos)
        self.recorded_s = -1.0  # the recorder's last acknowledgement: every step up to it is on disk
        self.node.create_subscription(Clock, contract.RECORDER_PROGRESS, self._on_progress, qos)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def _on_clock(self, msg: Any) -> None:
        self.t_s = max(self.t_s, msg.clock.sec + msg.clock.nanosec * 1e-9)

    def _on_progress(self, msg: Any) -> None:
        self.recorded_s = max(self.recorded_s, msg.clock.sec + msg.clock.nanosec * 1e-9)

    def spin(self) -> None:
        self.executor.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        self.executor.remove_node(self.node)
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()
