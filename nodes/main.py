"""Running one node (or several) until it finishes, fails, or is told to stop.

Signals: SIGINT and SIGTERM set a flag that the spin loop checks, so a node (the recorder above
all) closes cleanly and its bag is finished.  The first such signal also arms a kernel alarm
(``SIGALRM``, whose default action ends the process without any Python code running), as does
the end of the spin loop for any other reason: a node whose clean-up hangs, inside DDS or
anywhere else, is gone ``STOP_DEADLINE_S`` later all the same.
Exit codes: 0 finished, 1 failed (the message names the cause), 130/143 stopped by SIGINT/SIGTERM,
142 (SIGALRM) clean-up overran the deadline.

Status: a node started with ``SPACECRAFT_SIM_STATUS`` set (the runner sets it for each child of a
``multi`` run) writes its status there as it stops -- a small JSON object (:func:`node_status`),
written atomically (a temporary file renamed over it), so a reader sees the whole of it or none.
The runner reads these files; the ``sent:``/``stepping:``/``physics:`` lines a node prints as it
stops are for people and are not parsed.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

_stop_signal: list[int] = []
STATUS_ENV = "SPACECRAFT_SIM_STATUS"
"""The environment variable naming the file a node writes its status to as it stops."""
STOP_DEADLINE_S = 8  # below the runner's 10 s grace before SIGKILL


def install_signal_handlers() -> None:
    signal.signal(signal.SIGALRM, signal.SIG_DFL)

    def handler(signum: int, _frame: Any) -> None:
        if not _stop_signal:  # Ctrl-C reaches the runner's children twice (terminal, then runner)
            signal.alarm(STOP_DEADLINE_S)
        _stop_signal.append(signum)

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)


def stop_requested() -> int | None:
    return _stop_signal[0] if _stop_signal else None


def spin_until(
    executor: SingleThreadedExecutor,
    nodes: Sequence[Any],
    done: Callable[[], bool],
    tick: Callable[[], None] | None = None,
) -> str | None:
    """Spin until ``done()``; returns a failure message, ``"signal N"``, or None."""
    while True:
        for node in nodes:
            if getattr(node, "failure", None):
                return f"{node.get_name()}: {node.failure}"
        if done():
            return None
        sig = stop_requested()
        if sig is not None:
            return f"signal {sig}"
        executor.spin_once(timeout_sec=0.05)
        if tick is not None:
            tick()


def make_executor(context: Any) -> Any:
    """rclpy's C++ EventsExecutor (Jazzy, experimental; several times faster than the Python
    SingleThreadedExecutor) unless ``SPACECRAFT_SIM_EXECUTOR=single`` asks for the classic one."""
    from rclpy.executors import SingleThreadedExecutor

    if os.environ.get("SPACECRAFT_SIM_EXECUTOR", "events") == "events":
        try:
            from rclpy.experimental import EventsExecutor

            return EventsExecutor(context=context)
        except ImportError:
            pass
    return SingleThreadedExecutor(context=context)


def node_status(node: Any, outcome: str | None) -> dict[str, Any]:
    """What a stopping node reports: ``outcome`` (finished, failed or stopped), ``error`` (the
    failure, or None), ``sent`` (topic -> messages published, for the runner's recorded-vs-sent
    comparison) and, from the plant, ``stepping_s`` (its stepping time, start-up excluded) and
    ``physics`` (the final state the run's summary shows)."""
    status: dict[str, Any] = {
        "node": node.get_name(),
        "outcome": "finished" if outcome is None else "stopped" if outcome.startswith("signal") else "failed",
        "error": None if outcome is None or outcome.startswith("signal") else outcome,
        "sent": dict(sorted(getattr(node, "sent", {}).items())),
    }
    if getattr(node, "wall_end", 0.0):
        status["stepping_s"] = float(node.wall_end - node.wall_start)
    physics = getattr(node, "physics", None)
    if physics is not None and physics():
        status["physics"] = physics()
    return status


def write_status(status: dict[str, Any], path: str | None = None) -> None:
    """Write ``status`` as JSON to ``path`` (default: ``$SPACECRAFT_SIM_STATUS``; neither: nothing)
    atomically: into a temporary file beside it, then renamed over it."""
    path = path or os.environ.get(STATUS_ENV)
    if not path:
        return
    tmp = f"{path}.{os.getpid()}.tmp"
    try:
        with open(tmp, "w") as f:
            json.dump(status, f, sort_keys=True)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as exc:  # the run goes on; its summary then lacks this node's counts
        print(f"warning: cannot write the node's status to {path}: {exc}", file=sys.stderr, flush=True)


def run_node(factory: Callable[..., Any], args: list[str] | None = None) -> int:
    """``main()`` of a node module: init rclpy (``--ros-args`` honoured), spin, report, exit code.

    It is a process's main, not a library call: the clean-up deadline stays armed through the
    interpreter's exit (which can hang in DDS destructors too), so do not call it from a process
    that means to go on for more than ``STOP_DEADLINE_S`` afterwards."""
    install_signal_handlers()
    rclpy.init(args=args if args is not None else sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    node = executor = None
    try:
        try:
            node = factory()
        except Exception as exc:  # a node that cannot start says why in its status too
            write_status({"node": None, "outcome": "failed", "error": f"{type(exc).__name__}: {exc}", "sent": {}})
            raise
        executor = make_executor(None)
        executor.add_node(node)
        outcome = spin_until(executor, [node], lambda: bool(node.finished))
        if not _stop_signal:
            signal.alarm(STOP_DEADLINE_S)  # clean-up, however the spin ended, gets the same deadline
        close = getattr(node, "close", None)
        if close is not None:
            close()
        status = node_status(node, outcome)
        write_status(status)
        # The same for people reading the log (the runner reads the status file, not these lines).
        print("sent: " + json.dumps(status["sent"], sort_keys=True), flush=True)
        if "stepping_s" in status:
            print(f"stepping: {status['stepping_s']:.6f}", flush=True)
        if "physics" in status:
            print("physics: " + json.dumps(status["physics"], sort_keys=True), flush=True)
        if outcome is None:
            return 0
        if outcome.startswith("signal"):
            return 128 + (stop_requested() or 2)
        print(f"error: {outcome}", file=sys.stderr, flush=True)
        return 1
    finally:
        # The executor lets go of the node's callbacks before the node (and its DDS participant)
        # is destroyed: destroying a participant whose listeners an executor still serves can
        # spin forever inside Fast DDS with the GIL held (seen with the EventsExecutor).
        if executor is not None:
            if node is not None:
                executor.remove_node(node)
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
        time.sleep(0)
